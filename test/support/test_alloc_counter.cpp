// The counter itself must be shown to work before anything relies on "zero allocations".
#include "alloc_counter.hpp"

#include <CppUTest/TestHarness.h>

#include <Eigen/Dense>
#include <vector>

using locopush::testing::HeapCounts;
using locopush::testing::HeapWindow;

TEST_GROUP(HeapCounter){};

TEST(HeapCounter, IsWiredIntoTheLink) { CHECK_TRUE(locopush::testing::heap_counter_is_live()); }

TEST(HeapCounter, SeesOneVectorAllocation) {
  HeapCounts counts;
  {
    HeapWindow window;
    std::vector<double> v(64, 1.0);
    v[3] = 2.0;
    counts = window.counts();
  }
  UNSIGNED_LONGS_EQUAL(1, counts.allocations());
}

TEST(HeapCounter, SeesTheFreeOfThatVector) {
  HeapCounts counts;
  {
    HeapWindow window;
    { std::vector<int> v(8, 0); }
    counts = window.counts();
  }
  UNSIGNED_LONGS_EQUAL(1, counts.allocations());
  UNSIGNED_LONGS_EQUAL(1, counts.frees);
}

TEST(HeapCounter, SeesNothingForAFixedSizeEigenSolve) {
  Eigen::Matrix<double, 6, 6> a;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) a(i, j) = (i == j) ? 10.0 : 1.0 / (1.0 + i + j);
  const Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::LinSpaced(1.0, 6.0);
  Eigen::Matrix<double, 6, 1> x;
  HeapCounts counts;
  {
    HeapWindow window;
    x = a.ldlt().solve(b);
    counts = window.counts();
  }
  UNSIGNED_LONGS_EQUAL(0, counts.allocations());
  DOUBLES_EQUAL(0.0, (a * x - b).norm(), 1e-12);
}

TEST(HeapCounter, SeesADynamicEigenSolve) {
  // The same solve with dynamic sizes does allocate: the counter is not blind to Eigen.
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(6, 6) * 3.0;
  Eigen::VectorXd b = Eigen::VectorXd::Ones(6);
  HeapCounts counts;
  {
    HeapWindow window;
    Eigen::VectorXd x = a.ldlt().solve(b);
    counts = window.counts();
  }
  CHECK_TRUE(counts.allocations() >= 1);
}
