// Untrusted bytes on the bus: checked decoding and what the Bus does with what fails it.
#include "hmcl/core/bus.hpp"
#include "hmcl/core/message_checks.hpp"

#include <hmcl/joint_state_t.hpp>
#include <hmcl/particle_cloud_t.hpp>
#include <hmcl/planar_lidar_t.hpp>
#include <hmcl/point_cloud_t.hpp>

#include <gtest/gtest.h>

#include <climits>

#include <vector>

namespace {

template <class Msg>
std::vector<uint8_t> encode(const Msg& m) {
  std::vector<uint8_t> out(static_cast<size_t>(m.getEncodedSize()));
  m.encode(out.data(), 0, static_cast<int>(out.size()));
  return out;
}

void putInt32(std::vector<uint8_t>& bytes, size_t offset, int32_t value) {
  for (int k = 0; k < 4; ++k) bytes[offset + k] = static_cast<uint8_t>(uint32_t(value) >> (24 - 8 * k));
}

hmcl::planar_lidar_t scan(int n) {
  hmcl::planar_lidar_t m{};
  m.utime = 1;
  m.nranges = n;
  m.ranges.assign(n, 1.f);
  m.nintensities = 0;
  return m;
}

TEST(DecodeChecked, ValidMessagesDecode) {
  hmcl::planar_lidar_t out;
  const auto bytes = encode(scan(10));
  ASSERT_TRUE(hmcl::decodeChecked(out, bytes.data(), static_cast<int>(bytes.size())));
  EXPECT_EQ(out.ranges.size(), 10u);
}

// A packet claiming 10^9 ranges must fail before lcm-gen's decoder resizes to 4 GB.
TEST(DecodeChecked, HugeCountsAreRejectedBeforeAllocating) {
  auto bytes = encode(scan(2));
  putInt32(bytes, 16, 1000000000);
  hmcl::planar_lidar_t out;
  EXPECT_FALSE(hmcl::decodeChecked(out, bytes.data(), static_cast<int>(bytes.size())));
  EXPECT_TRUE(out.ranges.empty());
  // The second count (intensities) too.
  bytes = encode(scan(2));
  putInt32(bytes, 16 + 4 + 2 * 4, 1 << 30);
  EXPECT_FALSE(hmcl::decodeChecked(out, bytes.data(), static_cast<int>(bytes.size())));

  hmcl::point_cloud_t cloud{};
  cloud.num_points = 1;
  cloud.points = {{1.f, 2.f, 3.f}};
  auto cloud_bytes = encode(cloud);
  putInt32(cloud_bytes, 16, 2);  // 2 points claimed, 1 present
  hmcl::point_cloud_t cloud_out;
  EXPECT_FALSE(hmcl::decodeChecked(cloud_out, cloud_bytes.data(), static_cast<int>(cloud_bytes.size())));

  hmcl::particle_cloud_t particles{};
  auto particle_bytes = encode(particles);
  putInt32(particle_bytes, 16, 500000000);
  hmcl::particle_cloud_t particles_out;
  EXPECT_FALSE(hmcl::decodeChecked(particles_out, particle_bytes.data(), static_cast<int>(particle_bytes.size())));
}

// lcm-gen's decoder throws std::length_error for a negative count or string length; that must not
// escape (it would end a live module).
TEST(DecodeChecked, NegativeCountsAndStringLengthsFailWithoutThrowing) {
  hmcl::joint_state_t joints{};
  joints.num_joints = 1;
  joints.joint_name = {"HeadYaw"};
  joints.joint_position = {0.1f};
  joints.joint_velocity = {0.f};
  joints.joint_effort = {0.f};
  const auto good = encode(joints);
  auto negative = good;
  negative[16] = 0xff, negative[17] = 0xfe;  // num_joints = -2
  hmcl::joint_state_t out;
  bool ok = true;
  EXPECT_NO_THROW(ok = hmcl::decodeChecked(out, negative.data(), static_cast<int>(negative.size())));
  EXPECT_FALSE(ok);
  auto empty_string = good;
  putInt32(empty_string, 18, 0);  // string length 0 (lcm strings include their NUL)
  EXPECT_NO_THROW(ok = hmcl::decodeChecked(out, empty_string.data(), static_cast<int>(empty_string.size())));
  EXPECT_FALSE(ok);

  auto scan_bytes = encode(scan(2));
  putInt32(scan_bytes, 16, -5);
  hmcl::planar_lidar_t scan_out;
  EXPECT_NO_THROW(ok = hmcl::decodeChecked(scan_out, scan_bytes.data(), static_cast<int>(scan_bytes.size())));
  EXPECT_FALSE(ok);
}

// A joint-name length of INT32_MIN made lcm-gen's decoder compute INT32_MIN - 1 (signed overflow,
// undefined behaviour; fuzz_joint_state under UBSan). Rejected before decoding, as are lengths
// past the buffer and arrays the rest cannot hold; a good message still decodes.
TEST(DecodeChecked, StringLengthsAreCheckedBeforeTheDecoderUsesThem) {
  hmcl::joint_state_t joints{};
  joints.num_joints = 2;
  joints.joint_name = {"HeadYaw", "HeadPitch"};
  joints.joint_position = {0.1f, 0.2f};
  joints.joint_velocity = {0.f, 0.f};
  joints.joint_effort = {0.f, 0.f};
  const auto good = encode(joints);
  hmcl::joint_state_t out;
  ASSERT_TRUE(hmcl::decodeChecked(out, good.data(), static_cast<int>(good.size())));
  EXPECT_EQ(out.joint_name[1], "HeadPitch");
  for (const int32_t length : {INT32_MIN, -1, 0, 1 << 30}) {
    auto bad = good;
    putInt32(bad, 18, length);
    EXPECT_FALSE(hmcl::decodeChecked(out, bad.data(), static_cast<int>(bad.size()))) << length;
  }
  auto cut = good;
  cut.resize(cut.size() - 4);  // the efforts cut short
  EXPECT_FALSE(hmcl::decodeChecked(out, cut.data(), static_cast<int>(cut.size())));
}

TEST(DecodeChecked, BusCountsWhatFailsAndKeepsDelivering) {
  hmcl::Bus bus;
  int delivered = 0;
  bus.subscribe<hmcl::planar_lidar_t>("SCAN", [&](const hmcl::planar_lidar_t&) { ++delivered; });
  auto bad = encode(scan(2));
  putInt32(bad, 16, -1);
  EXPECT_NO_THROW(bus.dispatch("SCAN", bad.data(), static_cast<int>(bad.size())));
  const auto good = encode(scan(3));
  bus.dispatch("SCAN", good.data(), static_cast<int>(good.size()));
  EXPECT_EQ(delivered, 1);
  EXPECT_EQ(bus.decodeErrors(), 1);
}

TEST(MessageChecks, UnitQuaternions) {
  const double unit[4] = {1, 0, 0, 0}, zero[4] = {0, 0, 0, 0}, nan[4] = {NAN, 0, 0, 0}, big[4] = {1e9, 0, 0, 0};
  EXPECT_TRUE(hmcl::nearUnitQuaternion(unit));
  EXPECT_FALSE(hmcl::nearUnitQuaternion(zero));
  EXPECT_FALSE(hmcl::nearUnitQuaternion(nan));
  EXPECT_FALSE(hmcl::nearUnitQuaternion(big));
}

}  // namespace
