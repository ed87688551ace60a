#include "hmcl/sim/sim_log.hpp"

#include <yaml-cpp/yaml.h>

#include <hmcl/foot_contact_t.hpp>
#include <hmcl/ins_t.hpp>
#include <hmcl/joint_state_t.hpp>
#include <hmcl/planar_lidar_t.hpp>
#include <hmcl/point_cloud_t.hpp>
#include <hmcl/pose_t.hpp>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace hmcl::sim {

SimLogWriter::SimLogWriter(const std::string& path, Channels channels) : log_(path), channels_(std::move(channels)) {}

template <class Msg>
void SimLogWriter::write(const std::string& channel, int64_t utime, const Msg& msg) {
  log_.write(channel, utime, msg);
  ++counts_[channel];
}

void SimLogWriter::groundTruth(int64_t utime, const TruthSample& truth) {
  hmcl::pose_t m{};
  m.utime = utime;
  const Eigen::Quaterniond q(truth.torso.linear());
  for (int i = 0; i < 3; ++i) {
    m.pos[i] = truth.torso.translation()[i];
    m.vel[i] = truth.velocity[i];
    m.rotation_rate[i] = truth.rotation_rate[i];
    m.accel[i] = truth.accel[i];
  }
  m.orientation[0] = q.w();
  m.orientation[1] = q.x();
  m.orientation[2] = q.y();
  m.orientation[3] = q.z();
  write(channels_.ground_truth, utime, m);
}

void SimLogWriter::jointState(int64_t utime, const JointSample& joints) {
  hmcl::joint_state_t m;
  m.utime = utime;
  m.num_joints = static_cast<int16_t>(joints.names.size());
  m.joint_name = joints.names;
  m.joint_position.assign(joints.positions.begin(), joints.positions.end());
  m.joint_velocity.assign(joints.velocities.begin(), joints.velocities.end());
  m.joint_effort.assign(joints.names.size(), 0.0f);
  write(channels_.joint_state, utime, m);
}

void SimLogWriter::imu(int64_t utime, const ImuSample& imu) {
  hmcl::ins_t m{};
  m.utime = utime;
  m.device_time = utime;
  for (int i = 0; i < 3; ++i) {
    m.gyro[i] = imu.gyro[i];
    m.accel[i] = imu.accel[i];
    m.mag[i] = 0.0;
  }
  m.quat[0] = imu.orientation.w();
  m.quat[1] = imu.orientation.x();
  m.quat[2] = imu.orientation.y();
  m.quat[3] = imu.orientation.z();
  m.pressure = 0.0;
  m.rel_alt = 0.0;
  write(channels_.imu, utime, m);
}

void SimLogWriter::footContact(int64_t utime, const ContactSample& contact) {
  hmcl::foot_contact_t m{};
  m.utime = utime;
  m.left_force = static_cast<float>(contact.left_force);
  m.right_force = static_cast<float>(contact.right_force);
  m.left_contact = contact.left_contact;
  m.right_contact = contact.right_contact;
  write(channels_.foot_contact, utime, m);
}

void SimLogWriter::laserScan(int64_t utime, const LaserScan& scan) {
  hmcl::planar_lidar_t m;
  m.utime = utime;
  m.nranges = static_cast<int32_t>(scan.ranges.size());
  m.ranges = scan.ranges;
  m.nintensities = 0;
  m.rad0 = static_cast<float>(scan.angle0);
  m.radstep = static_cast<float>(scan.angle_step);
  write(channels_.scan, utime, m);
}

namespace {
hmcl::point_cloud_t cloudMessage(int64_t utime, const std::vector<Eigen::Vector3f>& points) {
  hmcl::point_cloud_t m;
  m.utime = utime;
  m.num_points = static_cast<int32_t>(points.size());
  m.points.resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) m.points[i] = {points[i].x(), points[i].y(), points[i].z()};
  return m;
}
}  // namespace

void SimLogWriter::depthPoints(int64_t utime, const std::vector<Eigen::Vector3f>& points) {
  write(channels_.depth_points, utime, cloudMessage(utime, points));
}

void SimLogWriter::lidarPoints(int64_t utime, const std::vector<Eigen::Vector3f>& points) {
  write(channels_.lidar_points, utime, cloudMessage(utime, points));
}

std::string manifestPathFor(const std::string& log_path) {
  std::filesystem::path p(log_path);
  p.replace_extension(".yaml");
  return p.string();
}

namespace {
// Every number with a fraction or exponent below `node` as its shortestDecimal: yaml-cpp stores a
// double as 17 significant digits (0.050000000000000003).
void shortenDecimals(YAML::Node node) {
  if (node.IsMap()) {
    for (auto item : node) shortenDecimals(item.second);
  } else if (node.IsSequence()) {
    for (auto item : node) shortenDecimals(item);
  } else if (node.IsScalar()) {
    const std::string& text = node.Scalar();
    if (text.find_first_of(".eE") == std::string::npos) return;  // integers, words
    double value = 0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (error == std::errc() && end == text.data() + text.size() && std::isfinite(value)) node = shortestDecimal(value);
  }
}
}  // namespace

void writeManifest(const std::string& manifest_path, const RunRecord& run, const SimParams& params) {
  YAML::Node n;
  n["log"] = run.log_path;
  n["seed"] = run.seed;
  n["world"]["file"] = run.world_file;
  n["world"]["name"] = run.world_name;
  n["world"]["geometry"] = run.world_description;
  n["path"]["file"] = run.path_file;
  n["path"]["name"] = run.path_name;
  n["path"]["steps"] = run.summary.steps;
  n["path"]["planned_length_m"] = run.summary.path_length;
  n["path"]["true_torso_distance_m"] = run.summary.true_distance;
  n["sim_config"] = run.sim_config_file;
  n["duration_s"] = run.summary.duration_s;
  n["start_utime"] = params.start_utime;
  n["max_leg_ik_error_m"] = run.summary.max_ik_error;
  for (const auto& [channel, count] : run.channel_counts) n["channels"][channel]["messages"] = count;
  for (const auto& [channel, frame] : run.frames) n["channels"][channel]["frame"] = frame;
  if (!run.map_path.empty()) n["map"]["octomap"] = run.map_path;
  if (!run.cloud_path.empty()) n["map"]["cloud"] = run.cloud_path;
  n["parameters"] = YAML::Load(params.toYamlText());
  shortenDecimals(n);
  std::ofstream out(manifest_path);
  if (!out) throw std::runtime_error(manifest_path + ": cannot write the run manifest");
  out << "# hmcl-sim run manifest: everything needed to reproduce " << run.log_path << "\n" << n << "\n";
}

}  // namespace hmcl::sim
