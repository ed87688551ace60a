// Encode/decode round trips of every hmcl type, and decoding bytes laid out as bot_core's types.
#include <hmcl/foot_contact_t.hpp>
#include <hmcl/ins_t.hpp>
#include <hmcl/joint_state_t.hpp>
#include <hmcl/localization_status_t.hpp>
#include <hmcl/odometry_t.hpp>
#include <hmcl/particle_cloud_t.hpp>
#include <hmcl/planar_lidar_t.hpp>
#include <hmcl/point_cloud_t.hpp>
#include <hmcl/pose_cov_t.hpp>
#include <hmcl/pose_t.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace {

template <class Msg>
Msg roundTrip(const Msg& in) {
  std::vector<uint8_t> buf(static_cast<size_t>(in.getEncodedSize()));
  EXPECT_EQ(in.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  Msg out;
  EXPECT_EQ(out.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return out;
}

TEST(Messages, JointStateRoundTrip) {
  hmcl::joint_state_t m;
  m.utime = 1234567890123;
  m.num_joints = 3;
  m.joint_name = {"LHipYawPitch", "LKneePitch", "HeadYaw"};
  m.joint_position = {-0.25f, 1.5f, 0.125f};
  m.joint_velocity = {0.5f, -0.75f, 2.0f};
  m.joint_effort = {1.0f, 2.5f, -3.0f};
  const auto r = roundTrip(m);
  EXPECT_EQ(r.utime, 1234567890123);
  ASSERT_EQ(r.num_joints, 3);
  EXPECT_EQ(r.joint_name[1], "LKneePitch");
  EXPECT_FLOAT_EQ(r.joint_position[0], -0.25f);
  EXPECT_FLOAT_EQ(r.joint_velocity[1], -0.75f);
  EXPECT_FLOAT_EQ(r.joint_effort[2], -3.0f);
}

TEST(Messages, InsRoundTrip) {
  hmcl::ins_t m{};
  m.utime = 42;
  m.device_time = 43;
  for (int i = 0; i < 3; ++i) {
    m.gyro[i] = 0.1 * (i + 1);
    m.mag[i] = -1e-5 * (i + 1);
    m.accel[i] = 9.81 - i;
  }
  const double q[4] = {0.9238795, 0.0, 0.3826834, 0.0};
  std::memcpy(m.quat, q, sizeof q);
  m.pressure = 101325.0;
  m.rel_alt = -0.5;
  const auto r = roundTrip(m);
  EXPECT_EQ(r.device_time, 43);
  EXPECT_DOUBLE_EQ(r.gyro[2], 0.3);
  EXPECT_DOUBLE_EQ(r.mag[0], -1e-5);
  EXPECT_DOUBLE_EQ(r.accel[1], 8.81);
  EXPECT_DOUBLE_EQ(r.quat[2], 0.3826834);
  EXPECT_DOUBLE_EQ(r.pressure, 101325.0);
  EXPECT_DOUBLE_EQ(r.rel_alt, -0.5);
}

TEST(Messages, PlanarLidarRoundTrip) {
  hmcl::planar_lidar_t m;
  m.utime = 100;
  m.nranges = 4;
  m.ranges = {0.5f, 5.6f, NAN, 1.25f};
  m.nintensities = 2;
  m.intensities = {100.f, 200.f};
  m.rad0 = -2.094f;
  m.radstep = 0.00614f;
  const auto r = roundTrip(m);
  ASSERT_EQ(r.nranges, 4);
  EXPECT_FLOAT_EQ(r.ranges[3], 1.25f);
  EXPECT_TRUE(std::isnan(r.ranges[2]));
  EXPECT_FLOAT_EQ(r.intensities[1], 200.f);
  EXPECT_FLOAT_EQ(r.rad0, -2.094f);
  EXPECT_FLOAT_EQ(r.radstep, 0.00614f);
}

TEST(Messages, PoseRoundTrip) {
  hmcl::pose_t m{};
  m.utime = 7;
  for (int i = 0; i < 3; ++i) {
    m.pos[i] = 1.5 * i - 2;
    m.vel[i] = 0.01 * i;
    m.rotation_rate[i] = -0.2 * i;
    m.accel[i] = 0.3 * i;
  }
  m.orientation[0] = 0.5;
  m.orientation[1] = -0.5;
  m.orientation[2] = 0.5;
  m.orientation[3] = -0.5;
  const auto r = roundTrip(m);
  EXPECT_DOUBLE_EQ(r.pos[0], -2.0);
  EXPECT_DOUBLE_EQ(r.vel[2], 0.02);
  EXPECT_DOUBLE_EQ(r.orientation[3], -0.5);
  EXPECT_DOUBLE_EQ(r.rotation_rate[1], -0.2);
  EXPECT_DOUBLE_EQ(r.accel[2], 0.6);
}

TEST(Messages, PointCloudRoundTrip) {
  hmcl::point_cloud_t m;
  m.utime = 9;
  m.num_points = 2;
  m.points = {{1.f, 2.f, 3.f}, {-0.5f, 0.25f, 4.5f}};
  const auto r = roundTrip(m);
  ASSERT_EQ(r.num_points, 2);
  EXPECT_FLOAT_EQ(r.points[1][0], -0.5f);
  EXPECT_FLOAT_EQ(r.points[1][2], 4.5f);
}

TEST(Messages, FootContactRoundTrip) {
  hmcl::foot_contact_t m;
  m.utime = 11;
  m.left_force = 25.5f;
  m.right_force = 0.25f;
  m.left_contact = true;
  m.right_contact = false;
  const auto r = roundTrip(m);
  EXPECT_FLOAT_EQ(r.left_force, 25.5f);
  EXPECT_FLOAT_EQ(r.right_force, 0.25f);
  EXPECT_TRUE(r.left_contact);
  EXPECT_FALSE(r.right_contact);
}

TEST(Messages, OdometryRoundTripAndConstants) {
  EXPECT_EQ(hmcl::odometry_t::DOUBLE, 0);
  EXPECT_EQ(hmcl::odometry_t::LEFT, 1);
  EXPECT_EQ(hmcl::odometry_t::RIGHT, 2);
  hmcl::odometry_t m{};
  m.utime = 13;
  m.pos[0] = 1.0;
  m.pos[1] = -2.0;
  m.pos[2] = 0.31;
  m.orientation[0] = 0.70710678;
  m.orientation[3] = 0.70710678;
  m.support = hmcl::odometry_t::RIGHT;
  m.torso_height = 0.3125;
  m.step_count = 17;
  const auto r = roundTrip(m);
  EXPECT_DOUBLE_EQ(r.pos[1], -2.0);
  EXPECT_DOUBLE_EQ(r.orientation[3], 0.70710678);
  EXPECT_EQ(r.support, hmcl::odometry_t::RIGHT);
  EXPECT_DOUBLE_EQ(r.torso_height, 0.3125);
  EXPECT_EQ(r.step_count, 17);
}

TEST(Messages, PoseCovRoundTrip) {
  hmcl::pose_cov_t m{};
  m.utime = 15;
  m.pos[2] = 0.3;
  m.orientation[0] = 1.0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) m.covariance[i][j] = (i == j ? 0.01 * (i + 1) : 1e-4 * (i + j));
  const auto r = roundTrip(m);
  EXPECT_DOUBLE_EQ(r.pos[2], 0.3);
  EXPECT_DOUBLE_EQ(r.covariance[5][5], 0.06);
  EXPECT_DOUBLE_EQ(r.covariance[1][4], 5e-4);
}

TEST(Messages, ParticleCloudRoundTrip) {
  hmcl::particle_cloud_t m;
  m.utime = 17;
  m.num_particles = 2;
  m.pos = {{1.f, 2.f, 0.3f}, {1.5f, 2.5f, 0.31f}};
  m.orientation = {{1.f, 0.f, 0.f, 0.f}, {0.f, 0.f, 0.f, 1.f}};
  m.log_weight = {-0.5f, -0.9f};
  const auto r = roundTrip(m);
  ASSERT_EQ(r.num_particles, 2);
  EXPECT_FLOAT_EQ(r.pos[1][2], 0.31f);
  EXPECT_FLOAT_EQ(r.orientation[1][3], 1.f);
  EXPECT_FLOAT_EQ(r.log_weight[1], -0.9f);
}

TEST(Messages, LocalizationStatusRoundTrip) {
  hmcl::localization_status_t m;
  m.utime = 19;
  m.num_particles = 1000;
  m.effective_sample_size = 612.5f;
  m.update_ms = 0.75f;
  m.mode = hmcl::localization_status_t::LOST;
  m.num_updates = 321;
  const auto r = roundTrip(m);
  EXPECT_EQ(r.num_particles, 1000);
  EXPECT_FLOAT_EQ(r.effective_sample_size, 612.5f);
  EXPECT_FLOAT_EQ(r.update_ms, 0.75f);
  EXPECT_EQ(r.mode, hmcl::localization_status_t::LOST);
  EXPECT_EQ(r.num_updates, 321);
}

// ---- bot_core compatibility ---------------------------------------------------------------
// An independent implementation of LCM's type fingerprint (lcm-gen: hash of member names,
// primitive type names and array dimensions; the package and type names are not included),
// applied to bot_core's published definitions. If hmcl's types kept bot_core's layout, the
// generated fingerprints equal these, and bytes encoded by hand in that layout decode.
struct Member {
  std::string name, type;
  std::vector<std::string> dims;  // "3" for fixed, a member name for variable length
};

int64_t hashUpdate(int64_t v, char c) {
  return static_cast<int64_t>((static_cast<uint64_t>(v) << 8) ^ static_cast<uint64_t>(v >> 55)) + c;
}
int64_t hashString(int64_t v, const std::string& s) {
  v = hashUpdate(v, static_cast<char>(s.size()));
  for (char c : s) v = hashUpdate(v, c);
  return v;
}
int64_t lcmFingerprint(const std::vector<Member>& members) {
  int64_t v = 0x12345678;
  for (const auto& m : members) {
    v = hashString(v, m.name);
    v = hashString(v, m.type);  // all members here are primitive
    v = hashUpdate(v, static_cast<char>(m.dims.size()));
    for (const auto& d : m.dims) {
      const bool variable = !std::isdigit(static_cast<unsigned char>(d[0]));
      v = hashUpdate(v, variable ? 1 : 0);
      v = hashString(v, d);
    }
  }
  const uint64_t h = static_cast<uint64_t>(v);
  return static_cast<int64_t>((h << 1) + ((h >> 63) & 1));
}

// Big-endian writer, as LCM's wire format.
struct Bytes {
  std::vector<uint8_t> data;
  template <class T>
  void put(T value) {
    uint8_t raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    for (size_t i = 0; i < sizeof(T); ++i) data.push_back(raw[sizeof(T) - 1 - i]);
  }
  void putString(const std::string& s) {
    put<int32_t>(static_cast<int32_t>(s.size() + 1));
    data.insert(data.end(), s.begin(), s.end());
    data.push_back(0);
  }
};

const std::vector<Member> kBotCorePose = {{"utime", "int64_t", {}},        {"pos", "double", {"3"}},
                                          {"vel", "double", {"3"}},         {"orientation", "double", {"4"}},
                                          {"rotation_rate", "double", {"3"}}, {"accel", "double", {"3"}}};
const std::vector<Member> kBotCoreJointState = {{"utime", "int64_t", {}},
                                                {"num_joints", "int16_t", {}},
                                                {"joint_name", "string", {"num_joints"}},
                                                {"joint_position", "float", {"num_joints"}},
                                                {"joint_velocity", "float", {"num_joints"}},
                                                {"joint_effort", "float", {"num_joints"}}};
const std::vector<Member> kBotCorePlanarLidar = {{"utime", "int64_t", {}},         {"nranges", "int32_t", {}},
                                                 {"ranges", "float", {"nranges"}}, {"nintensities", "int32_t", {}},
                                                 {"intensities", "float", {"nintensities"}},
                                                 {"rad0", "float", {}},            {"radstep", "float", {}}};
const std::vector<Member> kBotCoreIns = {{"utime", "int64_t", {}},  {"device_time", "int64_t", {}},
                                         {"gyro", "double", {"3"}}, {"mag", "double", {"3"}},
                                         {"accel", "double", {"3"}}, {"quat", "double", {"4"}},
                                         {"pressure", "double", {}}, {"rel_alt", "double", {}}};

TEST(BotCoreCompatibility, FingerprintsEqualBotCoreDefinitions) {
  EXPECT_EQ(hmcl::pose_t::getHash(), lcmFingerprint(kBotCorePose));
  EXPECT_EQ(hmcl::joint_state_t::getHash(), lcmFingerprint(kBotCoreJointState));
  EXPECT_EQ(hmcl::planar_lidar_t::getHash(), lcmFingerprint(kBotCorePlanarLidar));
  EXPECT_EQ(hmcl::ins_t::getHash(), lcmFingerprint(kBotCoreIns));
  // A layout change is caught: swapping two members changes the fingerprint.
  auto swapped = kBotCorePose;
  std::swap(swapped[1], swapped[2]);
  EXPECT_NE(hmcl::pose_t::getHash(), lcmFingerprint(swapped));
}

TEST(BotCoreCompatibility, DecodesHandEncodedPose) {
  Bytes b;
  b.put<int64_t>(lcmFingerprint(kBotCorePose));
  b.put<int64_t>(1700000000123456);
  for (double v : {1.0, 2.0, 0.33}) b.put(v);          // pos
  for (double v : {0.1, 0.0, -0.1}) b.put(v);          // vel
  for (double v : {0.5, 0.5, -0.5, 0.5}) b.put(v);     // orientation
  for (double v : {0.01, 0.02, 0.03}) b.put(v);        // rotation_rate
  for (double v : {0.0, 0.0, 9.81}) b.put(v);          // accel
  hmcl::pose_t m;
  ASSERT_EQ(m.decode(b.data.data(), 0, static_cast<int>(b.data.size())), static_cast<int>(b.data.size()));
  EXPECT_EQ(m.utime, 1700000000123456);
  EXPECT_DOUBLE_EQ(m.pos[2], 0.33);
  EXPECT_DOUBLE_EQ(m.vel[2], -0.1);
  EXPECT_DOUBLE_EQ(m.orientation[2], -0.5);
  EXPECT_DOUBLE_EQ(m.rotation_rate[1], 0.02);
  EXPECT_DOUBLE_EQ(m.accel[2], 9.81);
}

TEST(BotCoreCompatibility, DecodesHandEncodedJointState) {
  Bytes b;
  b.put<int64_t>(lcmFingerprint(kBotCoreJointState));
  b.put<int64_t>(5000);
  b.put<int16_t>(2);
  b.putString("HeadYaw");
  b.putString("HeadPitch");
  for (float v : {0.5f, -0.25f}) b.put(v);
  for (float v : {0.0f, 1.0f}) b.put(v);
  for (float v : {0.1f, 0.2f}) b.put(v);
  hmcl::joint_state_t m;
  ASSERT_EQ(m.decode(b.data.data(), 0, static_cast<int>(b.data.size())), static_cast<int>(b.data.size()));
  EXPECT_EQ(m.utime, 5000);
  ASSERT_EQ(m.num_joints, 2);
  EXPECT_EQ(m.joint_name[1], "HeadPitch");
  EXPECT_FLOAT_EQ(m.joint_position[1], -0.25f);
  EXPECT_FLOAT_EQ(m.joint_velocity[1], 1.0f);
  EXPECT_FLOAT_EQ(m.joint_effort[0], 0.1f);
}

TEST(BotCoreCompatibility, DecodesHandEncodedPlanarLidarAndIns) {
  Bytes b;
  b.put<int64_t>(lcmFingerprint(kBotCorePlanarLidar));
  b.put<int64_t>(77);
  b.put<int32_t>(3);
  for (float v : {1.0f, 2.0f, 3.5f}) b.put(v);
  b.put<int32_t>(0);
  b.put(-1.5f);
  b.put(0.01f);
  hmcl::planar_lidar_t scan;
  ASSERT_EQ(scan.decode(b.data.data(), 0, static_cast<int>(b.data.size())), static_cast<int>(b.data.size()));
  EXPECT_EQ(scan.nranges, 3);
  EXPECT_FLOAT_EQ(scan.ranges[2], 3.5f);
  EXPECT_EQ(scan.nintensities, 0);
  EXPECT_FLOAT_EQ(scan.rad0, -1.5f);
  EXPECT_FLOAT_EQ(scan.radstep, 0.01f);

  Bytes i;
  i.put<int64_t>(lcmFingerprint(kBotCoreIns));
  i.put<int64_t>(88);
  i.put<int64_t>(99);
  for (int k = 0; k < 9; ++k) i.put(0.5 * k);   // gyro, mag, accel
  for (double v : {1.0, 0.0, 0.0, 0.0}) i.put(v);
  i.put(1000.0);
  i.put(2.0);
  hmcl::ins_t ins;
  ASSERT_EQ(ins.decode(i.data.data(), 0, static_cast<int>(i.data.size())), static_cast<int>(i.data.size()));
  EXPECT_EQ(ins.device_time, 99);
  EXPECT_DOUBLE_EQ(ins.mag[1], 2.0);
  EXPECT_DOUBLE_EQ(ins.accel[2], 4.0);
  EXPECT_DOUBLE_EQ(ins.quat[0], 1.0);
  EXPECT_DOUBLE_EQ(ins.rel_alt, 2.0);
}

TEST(BotCoreCompatibility, WrongFingerprintIsRejected) {
  Bytes b;
  b.put<int64_t>(lcmFingerprint(kBotCorePose) ^ 1);
  for (int k = 0; k < 16; ++k) b.put(0.0);
  b.put<int64_t>(0);
  hmcl::pose_t m;
  EXPECT_LT(m.decode(b.data.data(), 0, static_cast<int>(b.data.size())), 0);
}

}  // namespace
