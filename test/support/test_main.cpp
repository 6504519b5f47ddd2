// Shared main of every CppUTest executable: fails a test that raises a floating-point
// divide-by-zero, overflow or invalid-operation flag (a NaN made anywhere).
//
// CppUTest's own leak detector is off (it reports the lazily built static tables of the
// standard library as leaks, and its `new` macro breaks placement new in system headers):
// leaks are LeakSanitizer's job in the asan suite. With the overloads off, CppUTest's
// operator new forwards to malloc, which the allocation counter's --wrap sees.
#include <CppUTest/CommandLineTestRunner.h>
#include <CppUTest/MemoryLeakWarningPlugin.h>
#include <CppUTest/TestRegistry.h>
#include <CppUTestExt/IEEE754ExceptionsPlugin.h>

int main(int argc, char** argv) {
  MemoryLeakWarningPlugin::turnOffNewDeleteOverloads();
  IEEE754ExceptionsPlugin ieee754;
  TestRegistry::getCurrentRegistry()->installPlugin(&ieee754);
  return CommandLineTestRunner::RunAllTests(argc, argv);
}
