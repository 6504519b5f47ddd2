// Pieces shared by the interior-point cores (mpc/riccati_ipm.hpp, for OCPs with polytopic
// rows; mpc/condensed_ipm.hpp, for OCPs with input bounds only): bound tests, the finite-data
// check, the cold value of an input, the check of the declared dynamics pattern, and the
// profiling hook. Header only: no state, no heap.
#pragma once

#include "mpc/qp_types.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <cstring>

namespace locopush::mpc::core {

/// True when `v` (already known finite) bounds its side.
constexpr bool is_bound(double v) { return v < kNoBound && v > -kNoBound; }

constexpr double max_of(double a, double b) { return a > b ? a : b; }
constexpr double min_of(double a, double b) { return a < b ? a : b; }

/// True when every one of the n values is finite. Looks only at the bits (an exponent field
/// of all ones is Inf or NaN), so it raises no floating-point flag and vectorises.
inline bool all_finite(const double* v, int n) {
  std::uint64_t bad = 0;
  for (int i = 0; i < n; ++i) {
    std::uint64_t bits;
    std::memcpy(&bits, v + i, sizeof bits);
    // The exponent field plus one at its lowest bit carries into the top bit exactly when
    // the field is all ones.
    bad |= (bits & 0x7FF0000000000000u) + 0x0010000000000000u;
  }
  return (bad >> 63) == 0;
}

template <class Derived>
bool all_finite(const Eigen::PlainObjectBase<Derived>& m) {
  return all_finite(m.data(), static_cast<int>(m.size()));
}

/// Phases of a solve, for the benchmark's optional time breakdown. A program built with
/// LOCOPUSH_QP_PROFILE defined provides profile_phase() and is told when each phase starts;
/// in every other build the calls compile to nothing.
enum class Phase : std::uint8_t { Setup, Residuals, Factorisation, BackSubstitution, StepLength };
constexpr int kPhaseCount = 5;

#ifdef LOCOPUSH_QP_PROFILE
void profile_phase(Phase phase);
#else
inline void profile_phase(Phase) {}
#endif

/// The cold value of one input: its fixed value, the middle of two bounds, or 1 inside a
/// single bound (0 when unbounded).
inline double cold_input(double lo, double hi, bool fixed) {
  if (fixed) return lo;
  if (is_bound(lo) && is_bound(hi)) return 0.5 * (lo + hi);
  if (is_bound(lo) && lo >= 0.0) return lo + 1.0;
  if (is_bound(hi) && hi <= 0.0) return hi - 1.0;
  return 0.0;
}

/// True when A_k and B_k of `p` have no nonzero outside the patterns structure `St` declares
/// (always for dense ones). Works on the bits (all but the sign: -0.0 is a zero too) with the
/// generated masks, which are laid out like Eigen's column-major storage, so the loop
/// vectorises.
template <class St>
bool dynamics_follow_pattern(const typename St::Problem& p) {
  std::uint64_t outside = 0;
  for (int k = 0; k < St::N; ++k) {
    if constexpr (St::kSparseA) {
      const double* a = St::A(p, k).data();
      for (int i = 0; i < St::nx * St::nx; ++i) {
        std::uint64_t bits;
        std::memcpy(&bits, a + i, sizeof bits);
        outside |= bits & St::kAOutside[i];
      }
    }
    if constexpr (St::kSparseB) {
      const double* b = St::B(p, k).data();
      for (int i = 0; i < St::nx * St::nu; ++i) {
        std::uint64_t bits;
        std::memcpy(&bits, b + i, sizeof bits);
        outside |= bits & St::kBOutside[i];
      }
    }
  }
  return outside == 0;
}

}  // namespace locopush::mpc::core
