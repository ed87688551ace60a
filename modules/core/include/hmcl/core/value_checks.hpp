// Plausibility checks on decoded message fields, shared by the apps and the algorithm libraries
// (plain C++, part of hmcl::config's headers).
#pragma once

#include <cmath>

namespace hmcl {

template <class T>
bool allFinite(const T* values, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(values[i])) return false;
  return true;
}

// A quaternion (w, x, y, z) that is finite and of norm within `tolerance` of 1.
inline bool nearUnitQuaternion(const double q[4], double tolerance = 0.1) {
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return std::isfinite(norm) && std::abs(norm - 1.0) <= tolerance;
}

}  // namespace hmcl
