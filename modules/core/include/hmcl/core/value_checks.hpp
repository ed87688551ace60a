// Plausibility checks on decoded message fields, shared by the apps and the algorithm libraries
// (plain C++, part of hmcl::config's headers).
#pragma once

#include <cmath>

namespace hmcl {

// [m] A position farther than this from its frame's origin is corrupt: a walking robot's map or
// odometry frame spans kilometres, not thousands of them. Bounding it keeps every later conversion
// of positions to cell and bin indices in range.
constexpr double kMaxPositionMagnitude = 1e6;

template <class T>
bool allFinite(const T* values, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(values[i])) return false;
  return true;
}

// Finite and within ±kMaxPositionMagnitude.
inline bool plausiblePosition(const double p[3]) {
  for (int i = 0; i < 3; ++i)
    if (!(std::abs(p[i]) <= kMaxPositionMagnitude)) return false;
  return true;
}

// A quaternion (w, x, y, z) that is finite and of norm within `tolerance` of 1.
inline bool nearUnitQuaternion(const double q[4], double tolerance = 0.1) {
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return std::isfinite(norm) && std::abs(norm - 1.0) <= tolerance;
}

}  // namespace hmcl
