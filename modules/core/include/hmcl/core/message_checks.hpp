// Decoding untrusted LCM bytes without letting them crash or exhaust a process (value checks on
// the decoded fields: value_checks.hpp).
#pragma once

#include <hmcl/joint_state_t.hpp>
#include <hmcl/particle_cloud_t.hpp>
#include <hmcl/planar_lidar_t.hpp>
#include <hmcl/point_cloud_t.hpp>

#include "hmcl/core/value_checks.hpp"

#include <exception>

namespace hmcl {
namespace detail {
// lcm-gen's decoders resize arrays to the count field before checking that the bytes are there,
// so a 24-byte packet claiming 10^9 ranges would allocate 4 GB (and a negative count throws).
// These read the counts of the variable-length types and check them against the buffer size.
// Strings too: lcm-gen computes `length - 1` of an int32 read from the bytes, which overflows for
// INT32_MIN (undefined behaviour, found by fuzz_joint_state under UBSan).
inline bool countsFit(const void*, int, const void*) { return true; }
bool countsFit(const void* data, int size, const joint_state_t*);
bool countsFit(const void* data, int size, const planar_lidar_t*);
bool countsFit(const void* data, int size, const point_cloud_t*);
bool countsFit(const void* data, int size, const particle_cloud_t*);
}  // namespace detail

// Decodes `size` bytes into `msg`; false (never an exception, never an allocation beyond what the
// bytes can hold) for anything that is not a complete message of type Msg.
template <class Msg>
bool decodeChecked(Msg& msg, const void* data, int size) {
  if (size < 0 || !detail::countsFit(data, size, static_cast<const Msg*>(nullptr))) return false;
  try {
    return msg.decode(data, 0, size) >= 0;
  } catch (const std::exception&) {  // std::length_error from a negative count or string length
    return false;
  }
}

}  // namespace hmcl
