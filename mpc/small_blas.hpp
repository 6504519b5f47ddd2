// Small fixed-size matrix kernels for the Riccati recursion.
//
// Eigen's general product paths are tuned for large matrices; at the sizes of a horizon step
// (7..13 states, up to 12 inputs) plain column loops that the compiler unrolls and vectorises
// are about twice as fast, and they let the recursion compute only the lower triangle of its
// symmetric products. Every loop bound is a compile-time size. Column-major operands.
#pragma once

#include <Eigen/Core>

namespace locopush::mpc::core {

/// C = A B, as a sum of scaled columns of A (axpy form: contiguous, vectorised).
template <class MA, class MB, class MC>
inline void mul_nn(const MA& A, const MB& B, MC& C) {
  constexpr int kRows = MA::RowsAtCompileTime;
  constexpr int kInner = MA::ColsAtCompileTime;
  constexpr int kCols = MB::ColsAtCompileTime;
  static_assert(kInner == MB::RowsAtCompileTime, "inner dimensions differ");
  for (int j = 0; j < kCols; ++j) {
    Eigen::Matrix<double, kRows, 1> c = A.col(0) * B(0, j);
    for (int k = 1; k < kInner; ++k) c += A.col(k) * B(k, j);
    C.col(j) = c;
  }
}

/// y += A x (axpy form).
template <class MA, class VX, class VY>
inline void mul_add_n(const MA& A, const VX& x, VY& y) {
  constexpr int kInner = MA::ColsAtCompileTime;
  for (int k = 0; k < kInner; ++k) y += A.col(k) * x(k);
}

/// C(i, j) += A.col(i) . B.col(j) for i >= j only: the lower triangle of C + A'B, for a
/// product known to be symmetric (A'PA with P symmetric, B'PB).
template <class MA, class MB, class MC>
inline void mul_tn_add_lower(const MA& A, const MB& B, MC& C) {
  constexpr int kCols = MB::ColsAtCompileTime;
  for (int j = 0; j < kCols; ++j) {
    for (int i = j; i < kCols; ++i) C(i, j) += A.col(i).dot(B.col(j));
  }
}

/// C(i, j) = A.col(i) . B.col(j): C = A'B.
template <class MA, class MB, class MC>
inline void mul_tn(const MA& A, const MB& B, MC& C) {
  constexpr int kRows = MA::ColsAtCompileTime;
  constexpr int kCols = MB::ColsAtCompileTime;
  for (int j = 0; j < kCols; ++j) {
    for (int i = 0; i < kRows; ++i) C(i, j) = A.col(i).dot(B.col(j));
  }
}

/// C -= Y Y' on the lower triangle (rank-M update by columns of Y).
template <class MY, class MC>
inline void sub_outer_lower(const MY& Y, MC& C) {
  constexpr int kRows = MY::RowsAtCompileTime;
  constexpr int kRank = MY::ColsAtCompileTime;
  for (int j = 0; j < kRows; ++j) {
    Eigen::Matrix<double, kRows, 1> c = C.col(j);
    for (int a = 0; a < kRank; ++a) c -= Y.col(a) * Y(j, a);
    C.col(j).tail(kRows - j) = c.tail(kRows - j);
  }
}

/// Copies the lower triangle of a square matrix onto its upper triangle.
template <class MC>
inline void mirror_lower(MC& C) {
  constexpr int kN = MC::RowsAtCompileTime;
  for (int j = 1; j < kN; ++j) {
    for (int i = 0; i < j; ++i) C(i, j) = C(j, i);
  }
}

}  // namespace locopush::mpc::core
