// Small fixed-size matrix kernels for the Riccati recursion.
//
// Eigen's general product paths (operator*) are tuned for large matrices; at the sizes of a
// horizon step (7..12 states, up to 12 inputs) they cost about twice as much as its
// coefficient-based lazy products on fixed sizes, which sum each packet of the result in
// registers in one pass. A loop of separate column updates is no better: each update is a
// pass through memory. The kernels below are lazy products, and the symmetric ones form the
// lower triangle only. Every size is a compile-time one. Column-major operands.
#pragma once

#include <Eigen/Core>

#include <utility>

namespace locopush::mpc::core {

/// C = A B. Eigen's coefficient-based (lazy) product on fixed sizes: each packet of rows of C
/// is summed over the inner dimension in registers, one pass, no temporaries.
template <class MA, class MB, class MC>
inline void mul_nn(const MA& A, const MB& B, MC& C) {
  static_assert(int(MA::ColsAtCompileTime) == int(MB::RowsAtCompileTime), "inner dimensions differ");
  C.noalias() = A.lazyProduct(B);
}

/// y += A x.
template <class MA, class VX, class VY>
inline void mul_add_n(const MA& A, const VX& x, VY& y) {
  y.noalias() += A.lazyProduct(x);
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

/// C -= Y Y' on the lower triangle. Column J is a fixed-size lazy product of the last
/// R - J rows of Y with row J of Y (the rank-M sum stays in registers, one pass); the columns
/// are unrolled at compile time by a fold over J, not by recursion.
template <class MY, class MC, std::size_t... Js>
inline void sub_outer_lower_columns(const MY& Y, MC& C, std::index_sequence<Js...>) {
  constexpr int kRows = MY::RowsAtCompileTime;
  ((C.col(static_cast<int>(Js)).template tail<kRows - static_cast<int>(Js)>().noalias() -=
    Y.template bottomRows<kRows - static_cast<int>(Js)>().lazyProduct(
        Y.row(static_cast<int>(Js)).transpose())),
   ...);
}

template <class MY, class MC>
inline void sub_outer_lower(const MY& Y, MC& C) {
  sub_outer_lower_columns(Y, C, std::make_index_sequence<MY::RowsAtCompileTime>{});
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
