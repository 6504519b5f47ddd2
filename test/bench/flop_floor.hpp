// The flop floor of an interior-point iteration, for mpc_bench (host benchmark code).
//
// iteration_flops() counts the floating-point operations (a multiply-add is two) that one
// iteration of core::RiccatiIpm needs on a stage's declared structure: A_k's pattern, B_k's
// per-column rows, the free inputs m_k of each step. It counts what the algorithm must do,
// not what the code happens to do:
//   factorisation, per step:  P rdyn, P A, A'(P A) (lower), P B, B'P B (lower), A'(P B),
//                             Cholesky of m x m, Y L^-T, P - Y Y' (lower)
//   two solves (predictor, corrector), per step: B'h, A'h, L^-1 v, Y v backwards;
//                             Y'dx, L^-T, A dx, B du forwards
//   residuals once:           A x, B u, A'lam, B'lam, the diagonal costs
// The inequality rows' products, the step length and the updates (O(n) per step, no matrix
// products) are left out, so the floor is a little low and the ratio to it a little high.
//
// small_kernel_throughput() measures this core's floating-point throughput on the products
// of a horizon step at the stage's own sizes (nx x nx times nx x nu, the rank-nu update of
// an nx x nx lower triangle, nx x nx times a vector), with the same kernels the solver uses,
// in flops per microsecond. floor = flops / throughput.
//
// For a stage solved by core::CondensedIpm (mpc/condensed_ipm.hpp) an iteration is a dense
// one on the N nu inputs: condensed_iteration_flops() and condensed_kernel_throughput() are
// the same two figures for it (the condensing itself, once per solve, is the fit's fixed
// part).
#pragma once

#include "mpc/small_blas.hpp"

#include <Eigen/Core>

#include <chrono>
#include <cstdint>

namespace locopush::bench {

template <class St>
constexpr int a_nonzeros() {
  if constexpr (St::kSparseA) {
    int n = 0;
    for (int i = 0; i < St::nx * St::nx; ++i) n += St::kAOutside[i] == 0 ? 1 : 0;
    return n;
  } else {
    return St::nx * St::nx;
  }
}

/// 2 (nx - j) summed over A's nonzeros (r, j): the lower triangle of A'M.
template <class St>
constexpr long at_m_lower_flops() {
  long f = 0;
  for (int j = 0; j < St::nx; ++j) {
    for (int r = 0; r < St::nx; ++r) {
      const bool nz = St::kSparseA ? St::kAOutside[j * St::nx + r] == 0 : true;  // column-major
      if (nz) f += 2L * (St::nx - j);
    }
  }
  return f;
}

template <class St>
constexpr int b_column_rows(int i) {
  if constexpr (St::kSparseB) {
    return St::kBColStart[i + 1] - St::kBColStart[i];
  } else {
    static_cast<void>(i);
    return St::nx;
  }
}

/// Flops of one iteration when step k has m[k] free inputs, `free_col_rows[k]` of B_k's
/// declared entries in the free columns.
template <class St>
long iteration_flops(const int* m, const int* free_col_rows) {
  constexpr long n = St::nx;
  constexpr long a = a_nonzeros<St>();
  long b_all = 0;
  for (int i = 0; i < St::nu; ++i) b_all += b_column_rows<St>(i);
  long f = 0;
  for (int k = 0; k < St::N; ++k) {
    const long mk = m[k];
    const long bf = free_col_rows[k];
    // Factorisation.
    f += 2 * n * n;                          // P rdyn
    if (k > 0) f += 2 * n * a + at_m_lower_flops<St>();  // P A, A'P A (lower)
    f += 2 * n * bf;                          // P B
    f += (mk + 1) * bf;                       // B'P B, lower
    f += 2 * a * mk;                          // A'(P B)
    f += mk * mk * mk / 3 + mk * mk;          // Cholesky
    f += n * mk * mk;                         // Y L^-T
    if (k > 0) f += mk * n * (n + 1);         // P - Y Y', lower
    // Two solves.
    f += 2 * (2 * bf + mk * mk + (k > 0 ? 2 * a + 2 * n * mk : 0) + n);  // backward
    f += 2 * (2 * n * mk + mk * mk + 2 * a + 2 * bf);                       // forward
    // Residuals.
    f += 2 * a + 2 * b_all + 2 * a + 2 * b_all + 4 * n + 4 * St::nu;
  }
  return f;
}

/// Flops of one iteration of core::CondensedIpm with `nv` free inputs: the Cholesky factor
/// of H + D (nv^3 / 3), H w (2 nv^2), and two directions, each a forward and a backward
/// solve with the factor (2 nv^2). The O(nv) work on the bounds is left out.
constexpr long condensed_iteration_flops(long nv) { return nv * nv * nv / 3 + 2 * nv * nv + 2 * 2 * nv * nv; }

/// Flops per microsecond of this core on CondensedIpm's kernels at the stage's sizes: the
/// factorisation's nu x nu block updates over an (N nu)^2 matrix and its product with a
/// vector.
template <class St>
double condensed_kernel_throughput() {
  constexpr int kNu = St::nu;
  constexpr int kNv = St::N * St::nu;
  using MatVV = Eigen::Matrix<double, kNv, kNv>;
  using VecV = Eigen::Matrix<double, kNv, 1>;
  using MatUU = Eigen::Matrix<double, kNu, kNu>;
  MatVV L = MatVV::Identity();
  for (int j = 0; j < kNv; ++j) {
    for (int i = 0; i < kNv; ++i) L(i, j) += 1e-3 * (i + 2 * j);
  }
  VecV w = VecV::Constant(1.0);
  VecV y = VecV::Zero();
  constexpr int kBlocks = (St::N - 1) * St::N / 2;  // the trailing lower blocks after column 0
  constexpr long kFlopsPerRound = 2L * kNu * kNu * kNu * kBlocks + 2L * kNv * kNv;
  constexpr int kRounds = 20000;
  double best_us = 1e300;
  for (int pass = 0; pass < 5; ++pass) {
    const auto start = std::chrono::steady_clock::now();
    for (int r = 0; r < kRounds; ++r) {
      for (int c = 1; c < St::N; ++c) {
        const MatUU Lca_t = L.template block<kNu, kNu>(c * kNu, 0).transpose();
        for (int b = c; b < St::N; ++b) {
          L.template block<kNu, kNu>(b * kNu, c * kNu).noalias() -=
              1e-9 * L.template block<kNu, kNu>(b * kNu, 0).lazyProduct(Lca_t);
        }
      }
      y.noalias() = L * w;
      // Feed the results back so that no round can be hoisted or dropped.
      w(r % kNv) = 1e-6 * y(0) + 1.0;
      asm volatile("" : : "r"(L.data()), "r"(y.data()) : "memory");
    }
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    if (us < best_us) best_us = us;
  }
  return static_cast<double>(kFlopsPerRound) * kRounds / best_us;
}

/// Flops per microsecond of this core on the solver's own kernels at the stage's sizes.
template <class St>
double small_kernel_throughput() {
  using MatXX = Eigen::Matrix<double, St::nx, St::nx>;
  using MatXU = Eigen::Matrix<double, St::nx, St::nu>;
  using VecX = Eigen::Matrix<double, St::nx, 1>;
  MatXX P = MatXX::Identity();
  for (int j = 0; j < St::nx; ++j) {
    for (int i = 0; i < St::nx; ++i) P(i, j) += 1e-3 * (i + 2 * j);
  }
  MatXU B = MatXU::Constant(0.01);
  MatXU PB;
  MatXX C = MatXX::Zero();
  VecX x = VecX::Constant(1.0);
  VecX y = VecX::Zero();
  constexpr long kFlopsPerRound = 2L * St::nx * St::nx * St::nu          // P B
                                  + 1L * St::nu * St::nx * (St::nx + 1)  // C -= PB PB' (lower)
                                  + 2L * St::nx * St::nx;                // y += P x
  constexpr int kRounds = 20000;
  double best_us = 1e300;
  for (int pass = 0; pass < 5; ++pass) {
    const auto start = std::chrono::steady_clock::now();
    for (int r = 0; r < kRounds; ++r) {
      mpc::core::mul_nn(P, B, PB);
      mpc::core::sub_outer_lower(PB, C);
      mpc::core::mul_add_n(P, x, y);
      // Feed the results back so that no round can be hoisted or dropped.
      B(r % St::nx, r % St::nu) = 1e-6 * PB(0, 0);
      x(r % St::nx) = 1e-6 * y(0) + 1.0;
      asm volatile("" : : "r"(C.data()), "r"(y.data()) : "memory");
    }
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    if (us < best_us) best_us = us;
  }
  return static_cast<double>(kFlopsPerRound) * kRounds / best_us;
}

}  // namespace locopush::bench
