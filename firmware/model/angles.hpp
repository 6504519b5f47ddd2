#pragma once
// Planar angles: wrapping to (-pi, pi] neighbourhoods and unwrapping next to a previous value.
#include <cmath>

#include "firmware/model/a1_params.hpp"

namespace locopush::model {

/// `angle` moved by a multiple of 2 pi into [near - pi, near + pi): the value a continuous
/// signal that was at `near` takes when its measurement reads `angle`.
inline double unwrap_near(double angle, double near) {
  return angle - 2.0 * kPi * std::floor((angle - near + kPi) / (2.0 * kPi));
}

/// `angle` moved by a multiple of 2 pi into [-pi, pi).
inline double wrap_pi(double angle) { return unwrap_near(angle, 0.0); }

}  // namespace locopush::model
