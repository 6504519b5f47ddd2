#include "heap_scan.hpp"

#include <CppUTest/TestHarness.h>

#include <algorithm>
#include <string>

using locopush::tools::blank_comments_and_literals;
using locopush::tools::Finding;
using locopush::tools::scan_source;

namespace {

bool has_rule(const std::vector<Finding>& findings, const std::string& rule, int line = 0) {
  for (const Finding& f : findings) {
    if (f.rule == rule && (line == 0 || f.line == line)) return true;
  }
  return false;
}

}  // namespace

TEST_GROUP(HeapScan){};

TEST(HeapScan, CatchesAPlantedVector) {
  const auto f = scan_source("struct A {\n  std::vector<int> v;\n};\n");
  CHECK_TRUE(has_rule(f, "std-container", 2));
}

TEST(HeapScan, CatchesNewAndDeleteExpressions) {
  const auto f = scan_source("int* p = new int[4];\nvoid g(int* q) { delete[] q; }\n");
  CHECK_TRUE(has_rule(f, "new-expression", 1));
  CHECK_TRUE(has_rule(f, "delete-expression", 2));
}

TEST(HeapScan, AllowsDeletedFunctions) {
  const auto f = scan_source("struct A {\n  A(const A&) = delete;\n  A& operator=(A&&) =delete;\n};\n");
  CHECK_TRUE(f.empty());
}

TEST(HeapScan, CatchesCAllocationCalls) {
  const auto f = scan_source("void* p = malloc(8);\nvoid* q = std::calloc(1, 8);\nfree (p);\n");
  CHECK_TRUE(has_rule(f, "c-allocation", 1));
  CHECK_TRUE(has_rule(f, "c-allocation", 2));
  CHECK_TRUE(has_rule(f, "c-allocation", 3));
}

TEST(HeapScan, CatchesStringsFunctionsMapsAndSmartPointers) {
  const auto f = scan_source(
      "std::string s;\nstd::function<void()> cb;\nstd :: map<int, int> m;\n"
      "auto p = std::make_unique<int>(1);\nstd::shared_ptr<int> sp;\n");
  CHECK_TRUE(has_rule(f, "std-container", 1));
  CHECK_TRUE(has_rule(f, "std-container", 2));
  CHECK_TRUE(has_rule(f, "std-container", 3));
  CHECK_TRUE(has_rule(f, "smart-pointer", 4));
  CHECK_TRUE(has_rule(f, "smart-pointer", 5));
}

TEST(HeapScan, CatchesExceptionsAndRtti) {
  const auto f = scan_source(
      "void f() { throw 1; }\nvoid g() { try { f(); } catch (...) {} }\n"
      "auto* d = dynamic_cast<B*>(b);\nauto& t = typeid(b);\n");
  CHECK_TRUE(has_rule(f, "exception", 1));
  CHECK_TRUE(has_rule(f, "exception", 2));
  CHECK_TRUE(has_rule(f, "rtti", 3));
  CHECK_TRUE(has_rule(f, "rtti", 4));
}

TEST(HeapScan, CatchesDynamicEigen) {
  const auto f = scan_source(
      "Eigen::MatrixXd a;\nEigen::VectorXd b;\nEigen::Matrix<double, Eigen::Dynamic, 1> c;\n"
      "Eigen::ArrayXXf d;\nEigen::RowVectorXd e;\nEigen::Matrix3Xd g;\n");
  for (int line = 1; line <= 6; ++line) CHECK_TRUE(has_rule(f, "eigen-dynamic", line));
}

TEST(HeapScan, AllowsFixedSizeEigen) {
  const auto f = scan_source(
      "Eigen::Matrix<double, 13, 12> B;\nEigen::Matrix3d R;\nEigen::Vector3d p;\n"
      "Eigen::Matrix<double, 6, 1, 0, 6, 1> v;\n");
  CHECK_TRUE(f.empty());
}

TEST(HeapScan, CatchesAllocatingHeaders) {
  const auto f = scan_source("#include <vector>\n#include <cstdint>\n#  include <memory>\n");
  CHECK_TRUE(has_rule(f, "allocating-header", 1));
  CHECK_FALSE(has_rule(f, "allocating-header", 2));
  CHECK_TRUE(has_rule(f, "allocating-header", 3));
}

TEST(HeapScan, IgnoresCommentsAndStringLiterals) {
  const auto f = scan_source(
      "// a std::vector would allocate here, so we use an array\n"
      "/* no new, no malloc(),\n   no throw */\n"
      "const char* kMsg = \"std::string and new are banned\";\n"
      "const char* kRaw = R\"x(delete[] p; std::map<int,int>)x\";\n"
      "char c = '\\'';\n");
  CHECK_TRUE(f.empty());
}

TEST(HeapScan, DoesNotMatchInsideLongerIdentifiers) {
  const auto f = scan_source(
      "int renew = 0;\nbool newline = true;\nint free_inputs(int);\nint n = free_inputs(3);\n"
      "struct throwaway {};\nint x = 1'000'000;\n");
  CHECK_TRUE(f.empty());
}

TEST(HeapScan, StillSeesCodeAfterACommentOrLiteralEnds) {
  const auto f = scan_source("/* fine */ std::vector<int> v; // then a comment\n"
                             "const char* s = \"x\"; int* p = new int;\n");
  CHECK_TRUE(has_rule(f, "std-container", 1));
  CHECK_TRUE(has_rule(f, "new-expression", 2));
}

TEST(HeapScan, BlankingKeepsLineNumbers) {
  const std::string src = "a /* one\ntwo */ b\n\"x\ny\"\n";
  const std::string blanked = blank_comments_and_literals(src);
  LONGS_EQUAL(src.size(), blanked.size());
  LONGS_EQUAL(std::count(src.begin(), src.end(), '\n'),
              std::count(blanked.begin(), blanked.end(), '\n'));
}
