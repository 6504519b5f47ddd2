// Pieces shared by the interior-point cores (mpc/riccati_ipm.hpp, for OCPs with polytopic
// rows; mpc/condensed_ipm.hpp, for OCPs with input bounds only): bound tests, the finite-data
// check (with the declared dynamics patterns), the cold value of an input, and the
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

// The finiteness test on a value's bits: the exponent field plus one at its lowest bit
// carries into the top bit exactly when the field is all ones (Inf or NaN). It raises no
// floating-point flag.
constexpr std::uint64_t kExponentBits = 0x7FF0000000000000u;
constexpr std::uint64_t kExponentLowBit = 0x0010000000000000u;

inline std::uint64_t bits_of(const double* v) {
  std::uint64_t bits;
  std::memcpy(&bits, v, sizeof bits);
  return bits;
}

/// True when every one of the n values is finite. Looks only at the bits, so it raises no
/// floating-point flag. Eight independent accumulators: the loop vectorises to four packets
/// an iteration, 2.4 instructions a value against 3.5 with one accumulator (callgrind on
/// 1,440 values, less the test program's own instructions).
inline bool all_finite(const double* v, int n) {
  constexpr int kLanes = 8;
  std::uint64_t bad[kLanes] = {};
  int i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    for (int j = 0; j < kLanes; ++j) bad[j] |= (bits_of(v + i + j) & kExponentBits) + kExponentLowBit;
  }
  for (; i < n; ++i) bad[0] |= (bits_of(v + i) & kExponentBits) + kExponentLowBit;
  std::uint64_t any = 0;
  for (int j = 0; j < kLanes; ++j) any |= bad[j];
  return (any >> 63) == 0;
}

template <class Derived>
bool all_finite(const Eigen::PlainObjectBase<Derived>& m) {
  return all_finite(m.data(), static_cast<int>(m.size()));
}

/// The same for an array of fixed-size matrices, in one pass: a fixed-size Eigen matrix holds
/// exactly its coefficients, so the array's values are contiguous.
template <class M, int Count>
bool all_finite(const M (&m)[Count]) {
  static_assert(sizeof(M) == sizeof(double) * M::SizeAtCompileTime, "fixed-size matrices of doubles");
  return all_finite(m[0].data(), Count * static_cast<int>(M::SizeAtCompileTime));
}

/// True when the `count` consecutive matrices of `size` values at `v` are finite and hold a
/// zero (of either sign) wherever `outside` (one mask per entry, column-major like Eigen's
/// storage) has bits: the check of a declared pattern and of finiteness in one pass over the
/// data. Looks only at the bits.
inline bool finite_in_pattern(const double* v, const std::uint64_t* outside, int size, int count) {
  // One accumulator each: GCC 12 vectorises this loop as it is (5.1 instructions a value,
  // callgrind); unrolled like all_finite it does not (7.8).
  std::uint64_t bad = 0;
  std::uint64_t stray = 0;
  for (int c = 0; c < count; ++c) {
    for (int i = 0; i < size; ++i) {
      const std::uint64_t bits = bits_of(v + c * size + i);
      bad |= (bits & kExponentBits) + kExponentLowBit;
      stray |= bits & outside[i];
    }
  }
  return (bad >> 63) == 0 && stray == 0;
}

template <class M, int Count>
bool finite_in_pattern(const M (&m)[Count], const std::uint64_t* outside) {
  static_assert(sizeof(M) == sizeof(double) * M::SizeAtCompileTime, "fixed-size matrices of doubles");
  return finite_in_pattern(m[0].data(), outside, static_cast<int>(M::SizeAtCompileTime), Count);
}

template <class Derived>
bool finite_in_pattern(const Eigen::PlainObjectBase<Derived>& m, const std::uint64_t* outside) {
  return finite_in_pattern(m.data(), outside, static_cast<int>(m.size()), 1);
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

}  // namespace locopush::mpc::core
