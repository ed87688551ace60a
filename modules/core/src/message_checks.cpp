#include "hmcl/core/message_checks.hpp"

#include <cstdint>

namespace hmcl::detail {
namespace {

constexpr int64_t kHeader = 8 + 8;  // type hash, utime: every count below follows them

// The big-endian int32 at `offset`, or nullopt-like false when the buffer ends before it.
bool readInt32(const void* data, int size, int64_t offset, int64_t& value) {
  if (offset < 0 || offset + 4 > size) return false;
  const auto* b = static_cast<const uint8_t*>(data) + offset;
  value = static_cast<int32_t>((uint32_t(b[0]) << 24) | (uint32_t(b[1]) << 16) | (uint32_t(b[2]) << 8) | b[3]);
  return true;
}

// A count at `offset` of elements of `element_bytes` each: false when negative or more than the
// rest of the buffer holds. A buffer too short to hold the count is left to the decoder to reject.
bool countFits(const void* data, int size, int64_t offset, int64_t element_bytes, int64_t* end = nullptr) {
  int64_t count = 0;
  if (!readInt32(data, size, offset, count)) return true;
  if (count < 0 || count * element_bytes > size - (offset + 4)) return false;
  if (end) *end = offset + 4 + count * element_bytes;
  return true;
}

}  // namespace

bool countsFit(const void* data, int size, const planar_lidar_t*) {
  int64_t intensities_at = -1;
  if (!countFits(data, size, kHeader, 4, &intensities_at)) return false;
  return intensities_at < 0 || countFits(data, size, intensities_at, 4);
}

bool countsFit(const void* data, int size, const joint_state_t*) {
  if (size < kHeader + 2) return true;  // too short for num_joints: the decoder rejects it
  const auto* b = static_cast<const uint8_t*>(data);
  const int joints = static_cast<int16_t>((uint16_t(b[kHeader]) << 8) | b[kHeader + 1]);
  if (joints < 0) return false;
  int64_t at = kHeader + 2;
  for (int j = 0; j < joints; ++j) {  // joint_name[j]: int32 length (with the NUL), then the bytes
    int64_t length = 0;
    if (!readInt32(data, size, at, length)) return false;
    if (length < 1 || length > size - (at + 4)) return false;
    at += 4 + length;
  }
  return int64_t{3} * 4 * joints <= size - at;  // positions, velocities, efforts
}

bool countsFit(const void* data, int size, const point_cloud_t*) { return countFits(data, size, kHeader, 3 * 4); }

bool countsFit(const void* data, int size, const particle_cloud_t*) {
  return countFits(data, size, kHeader, (3 + 4 + 1) * 4);
}

}  // namespace hmcl::detail
