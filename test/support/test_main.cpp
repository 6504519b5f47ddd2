// Shared main of every CppUTest executable: fails a test that raises a floating-point
// divide-by-zero, overflow or invalid-operation flag (a NaN or Inf made anywhere).
// Underflow is not a fault (tiny values flushed towards zero are normal in filters and
// solvers) and inexact never is, so unlike CppUTest's IEEE754ExceptionsPlugin this one checks
// only the three flags that mean a result is wrong.
//
// CppUTest's own leak detector is off (it reports the lazily built static tables of the
// standard library as leaks, and its `new` macro breaks placement new in system headers):
// leaks are LeakSanitizer's job in the asan suite. With the overloads off, CppUTest's
// operator new forwards to malloc, which the allocation counter's --wrap sees.
#include <CppUTest/CommandLineTestRunner.h>
#include <CppUTest/MemoryLeakWarningPlugin.h>
#include <CppUTest/TestHarness.h>
#include <CppUTest/TestRegistry.h>

#include <cfenv>

namespace {

class FloatingPointFaultPlugin : public TestPlugin {
 public:
  FloatingPointFaultPlugin() : TestPlugin("FloatingPointFault") {}

  void preTestAction(UtestShell&, TestResult&) override { std::feclearexcept(FE_ALL_EXCEPT); }

  void postTestAction(UtestShell& test, TestResult& result) override {
    check(test, result, FE_INVALID, "FE_INVALID (a NaN was made)");
    check(test, result, FE_DIVBYZERO, "FE_DIVBYZERO");
    check(test, result, FE_OVERFLOW, "FE_OVERFLOW");
    std::feclearexcept(FE_ALL_EXCEPT);
  }

 private:
  static void check(UtestShell& test, TestResult& result, int flag, const char* name) {
    if (!test.hasFailed() && std::fetestexcept(flag) != 0) {
      result.addFailure(TestFailure(&test, SimpleString("floating-point flag raised during the test: ") + name));
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  MemoryLeakWarningPlugin::turnOffNewDeleteOverloads();
  FloatingPointFaultPlugin fp_faults;
  TestRegistry::getCurrentRegistry()->installPlugin(&fp_faults);
  return CommandLineTestRunner::RunAllTests(argc, argv);
}
