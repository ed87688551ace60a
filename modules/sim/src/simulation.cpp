#include "hmcl/sim/simulation.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <sstream>

namespace hmcl::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;

uint64_t splitmix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// Independent random streams per noise source: changing one sensor's settings leaves the others'
// noise (and the slip) unchanged for a given seed.
enum Stream : uint64_t { kSlip = 1, kLaser, kDepth, kImu, kEncoders, kContact, kMocap, kLidar };
Rng stream(uint64_t seed, Stream s) {
  return Rng(splitmix(splitmix(seed) ^ (static_cast<uint64_t>(s) * 0x632BE59BD9B4E019ULL)));
}

int ticksPer(double base_rate, double rate, const char* key) {
  const double ratio = base_rate / rate;
  const int n = static_cast<int>(std::lround(ratio));
  if (n < 1 || std::abs(ratio - n) > 1e-9) {
    std::ostringstream m;
    m << "sim." << key << " (" << rate << " Hz) must divide sim.rate_hz (" << base_rate << " Hz)";
    throw ConfigError(m.str());
  }
  return n;
}

Eigen::Vector3d rotationVector(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd a(r);
  return a.axis() * a.angle();
}
}  // namespace

SimParams SimParams::fromConfig(const Config& config) {
  const Config sim = config.section("sim");
  SimParams p;
  p.rate_hz = sim.getInRange<double>("rate_hz", 1.0, 10000.0, p.rate_hz);
  p.start_utime = sim.get<int64_t>("start_utime", p.start_utime);
  p.robot_config_path = sim.getPath("robot_config");
  // Space-separated JOINT=VALUE words of a key.
  auto assignments = [&](const std::string& key) {
    std::vector<std::pair<std::string, std::string>> pairs;
    std::istringstream words(sim.get<std::string>(key, ""));
    for (std::string word; words >> word;) {
      const size_t eq = word.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == word.size()) {
        throw ConfigError(config.file() + ": key 'sim." + key + "': expected space-separated JOINT=" +
                          (key == "mimic_joints" ? "SOURCE" : "VALUE") + ", got '" + word + "'");
      }
      pairs.emplace_back(word.substr(0, eq), word.substr(eq + 1));
    }
    return pairs;
  };
  p.mimic_joints = assignments("mimic_joints");
  for (const auto& [joint, value] : assignments("ik_seed")) {
    try {
      p.ik_seed[joint] = std::stod(value);
    } catch (const std::exception&) {
      throw ConfigError(config.file() + ": key 'sim.ik_seed': '" + value + "' is not a number (joint " + joint + ")");
    }
  }
  p.map_resolution = sim.getInRange<double>("map.resolution", 0.005, 1.0, p.map_resolution);
  p.cloud_spacing = sim.getInRange<double>("map.cloud_spacing", 0.005, 1.0, p.cloud_spacing);
  p.gait.read(sim.sectionOrEmpty("gait"));
  p.slip.read(sim.sectionOrEmpty("slip"));
  p.head.read(sim.sectionOrEmpty("head"));
  p.laser.read(sim.sectionOrEmpty("laser"));
  p.depth.read(sim.sectionOrEmpty("depth"));
  p.lidar.read(sim.sectionOrEmpty("lidar"));
  p.imu.read(sim.sectionOrEmpty("imu"));
  p.encoders.read(sim.sectionOrEmpty("encoders"));
  p.contact.read(sim.sectionOrEmpty("contact"));
  p.mocap.read(sim.sectionOrEmpty("mocap"));
  return p;
}

std::string shortestDecimal(double value) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, value);  // no precision: shortest round trip
  return std::string(text, result.ptr);
}

std::string SimParams::toYamlText() const {
  YAML::Node n;
  n["rate_hz"] = rate_hz;
  n["start_utime"] = start_utime;
  n["robot_config"] = robot_config_path;
  std::string mimic;
  for (const auto& [j, s] : mimic_joints) mimic += (mimic.empty() ? "" : " ") + j + "=" + s;
  n["mimic_joints"] = mimic;
  std::vector<std::string> seeds;
  for (const auto& [joint, value] : ik_seed) seeds.push_back(joint + "=" + shortestDecimal(value));
  std::sort(seeds.begin(), seeds.end());
  std::string seed_text;
  for (const auto& word : seeds) seed_text += (seed_text.empty() ? "" : " ") + word;
  n["ik_seed"] = seed_text;
  n["map"]["resolution"] = map_resolution;
  n["map"]["cloud_spacing"] = cloud_spacing;
  YAML::Node g = n["gait"];
  g["step_length"] = gait.step_length;
  g["step_width"] = gait.step_width;
  g["turn_step_deg"] = gait.turn_step_deg;
  g["side_step"] = gait.side_step;
  g["step_duration"] = gait.step_duration;
  g["double_support_fraction"] = gait.double_support_fraction;
  g["swing_height"] = gait.swing_height;
  g["torso_height"] = gait.torso_height;
  g["sway"] = gait.sway;
  g["bob"] = gait.bob;
  g["torso_roll_deg"] = gait.torso_roll_deg;
  g["torso_pitch_deg"] = gait.torso_pitch_deg;
  g["stand_time"] = gait.stand_time;
  g["max_step_height"] = gait.max_step_height;
  g["body_radius"] = gait.body_radius;
  g["sole_back"] = gait.sole_back;
  g["sole_front"] = gait.sole_front;
  g["sole_half_width"] = gait.sole_half_width;
  YAML::Node s = n["slip"];
  s["enabled"] = slip.enabled;
  for (int r = 0; r < 3; ++r) {
    YAML::Node row;
    for (int c = 0; c < 3; ++c) row.push_back(slip.systematic(r, c));
    row.SetStyle(YAML::EmitterStyle::Flow);
    s["systematic"].push_back(row);
  }
  s["translation_sigma"] = slip.translation_sigma;
  s["translation_sigma_per_m"] = slip.translation_sigma_per_m;
  s["yaw_sigma_deg"] = slip.yaw_sigma_deg;
  s["yaw_sigma_per_m_deg"] = slip.yaw_sigma_per_m_deg;
  s["yaw_sigma_per_rad"] = slip.yaw_sigma_per_rad;
  YAML::Node h = n["head"];
  h["yaw_joint"] = head.yaw_joint;
  h["pitch_joint"] = head.pitch_joint;
  h["yaw_amplitude_deg"] = head.yaw_amplitude_deg;
  h["yaw_period_s"] = head.yaw_period_s;
  h["pitch_deg"] = head.pitch_deg;
  h["pitch_amplitude_deg"] = head.pitch_amplitude_deg;
  h["pitch_period_s"] = head.pitch_period_s;
  YAML::Node l = n["laser"];
  l["enabled"] = laser.enabled;
  l["rate_hz"] = laser.rate_hz;
  l["beams"] = laser.beams;
  l["fov_deg"] = laser.fov_deg;
  l["min_range"] = laser.min_range;
  l["max_range"] = laser.max_range;
  l["range_sigma"] = laser.range_sigma;
  l["range_sigma_per_m"] = laser.range_sigma_per_m;
  l["dropout_probability"] = laser.dropout_probability;
  l["max_range_probability"] = laser.max_range_probability;
  YAML::Node d = n["depth"];
  d["enabled"] = depth.enabled;
  d["rate_hz"] = depth.rate_hz;
  d["width"] = depth.width;
  d["height"] = depth.height;
  d["hfov_deg"] = depth.hfov_deg;
  d["vfov_deg"] = depth.vfov_deg;
  d["min_depth"] = depth.min_depth;
  d["max_depth"] = depth.max_depth;
  d["depth_sigma_per_m2"] = depth.depth_sigma_per_m2;
  d["dropout_probability"] = depth.dropout_probability;
  YAML::Node li = n["lidar"];
  li["enabled"] = lidar.enabled;
  li["rate_hz"] = lidar.rate_hz;
  li["points_per_second"] = lidar.points_per_second;
  li["decimation"] = lidar.decimation;
  li["min_elevation_deg"] = lidar.min_elevation_deg;
  li["max_elevation_deg"] = lidar.max_elevation_deg;
  li["min_range"] = lidar.min_range;
  li["max_range"] = lidar.max_range;
  li["range_sigma"] = lidar.range_sigma;
  li["range_sigma_per_m"] = lidar.range_sigma_per_m;
  li["dropout_probability"] = lidar.dropout_probability;
  YAML::Node i = n["imu"];
  i["roll_pitch_sigma_deg"] = imu.roll_pitch_sigma_deg;
  i["roll_pitch_bias_sigma_deg"] = imu.roll_pitch_bias_sigma_deg;
  i["yaw_random_walk_deg"] = imu.yaw_random_walk_deg;
  i["gyro_sigma"] = imu.gyro_sigma;
  i["gyro_bias_sigma"] = imu.gyro_bias_sigma;
  i["accel_sigma"] = imu.accel_sigma;
  YAML::Node e = n["encoders"];
  e["sigma_deg"] = encoders.sigma_deg;
  e["backlash_deg"] = encoders.backlash_deg;
  e["resolution_deg"] = encoders.resolution_deg;
  YAML::Node c = n["contact"];
  c["mass_kg"] = contact.mass_kg;
  c["force_sigma"] = contact.force_sigma;
  c["threshold"] = contact.threshold;
  YAML::Node m = n["mocap"];
  m["position_sigma"] = mocap.position_sigma;
  m["rotation_sigma_deg"] = mocap.rotation_sigma_deg;
  YAML::Emitter text;
  text << n;
  return text.c_str();
}

Simulation::Simulation(const World& world, const kinematics::RobotModel& model, const kinematics::RobotConfig& robot,
                       FootstepPlan plan, const SimParams& params, uint64_t seed)
    : world_(world),
      has_imu_frame_(!robot.imu_frame.empty()),
      params_(params),
      seed_(seed),
      walker_(model, robot, std::move(plan), params.slip, params.head, splitmix(seed ^ kSlip), params.ik_seed) {
  if (params_.laser.enabled) {
    if (robot.laser_frame.empty())
      throw ConfigError(params.robot_config_path + ": robot.laser_frame is not set but sim.laser is enabled");
    laser_chain_ = model.chain(robot.torso_link, robot.laser_frame);
  }
  if (params_.depth.enabled) {
    if (robot.depth_frame.empty())
      throw ConfigError(params.robot_config_path + ": robot.depth_frame is not set but sim.depth is enabled");
    depth_chain_ = model.chain(robot.torso_link, robot.depth_frame);
  }
  if (params_.lidar.enabled) {
    if (robot.lidar_frame.empty())
      throw ConfigError(params.robot_config_path + ": robot.lidar_frame is not set but sim.lidar is enabled");
    lidar_chain_ = model.chain(robot.torso_link, robot.lidar_frame);
  }
  imu_chain_ = model.chain(robot.torso_link, has_imu_frame_ ? robot.imu_frame : robot.torso_link);
  // Joints between the torso and a sensor frame that neither the leg IK nor the head motion drives
  // (the G1's waist roll, say) are published and held at 0.
  for (const std::string* frame : {&robot.laser_frame, &robot.depth_frame, &robot.lidar_frame, &robot.imu_frame}) {
    if (frame->empty()) continue;
    const kinematics::KinematicChain chain = model.chain(robot.torso_link, *frame);
    for (const std::string& joint : chain.jointNames()) {
      if (joint != params_.head.yaw_joint && joint != params_.head.pitch_joint &&
          std::find(held_joints_.begin(), held_joints_.end(), joint) == held_joints_.end()) {
        held_joints_.push_back(joint);
      }
    }
  }
}

SimSummary Simulation::run(SimSink& sink, const std::function<void(double)>& progress) {
  const SimParams& p = params_;
  Rng lidar_rng = stream(seed_, kLidar);
  Rng laser_rng = stream(seed_, kLaser), depth_rng = stream(seed_, kDepth), imu_rng = stream(seed_, kImu),
      encoder_rng = stream(seed_, kEncoders), contact_rng = stream(seed_, kContact), mocap_rng = stream(seed_, kMocap);
  ImuModel imu(p.imu, imu_rng);
  EncoderModel encoders(p.encoders);
  const double dt = 1.0 / p.rate_hz;
  const int laser_every = p.laser.enabled ? ticksPer(p.rate_hz, p.laser.rate_hz, "laser.rate_hz") : 0;
  const int depth_every = p.depth.enabled ? ticksPer(p.rate_hz, p.depth.rate_hz, "depth.rate_hz") : 0;
  const int lidar_every = p.lidar.enabled ? ticksPer(p.rate_hz, p.lidar.rate_hz, "lidar.rate_hz") : 0;
  Lidar3dScanner lidar(p.lidar);
  const int64_t ticks = static_cast<int64_t>(std::floor(walker_.duration() / dt + 1e-9)) + 1;

  SimSummary summary;
  summary.ticks = ticks;
  summary.duration_s = static_cast<double>(ticks - 1) / p.rate_hz;  // not × dt: 48.35, not 48.350000000000001
  summary.steps = static_cast<int>(walker_.plan().steps.size());
  summary.path_length = walker_.plan().length;

  std::vector<std::string> names;
  std::map<std::string, double> previous_joints;
  Eigen::Isometry3d torso_hist[2], imu_hist[2];
  Eigen::Vector2d last_step_torso = Eigen::Vector2d::Zero();
  int last_step = -2;
  const double weight = p.contact.mass_kg * 9.81;
  std::normal_distribution<double> gauss(0.0, 1.0);

  for (int64_t i = 0; i < ticks; ++i) {
    const double t = static_cast<double>(i) * dt;
    const int64_t utime = p.start_utime + std::llround(t * 1e6);
    RobotState s = walker_.state(t);
    for (const std::string& joint : held_joints_) s.joints.emplace(joint, 0.0);
    if (i == 0) {
      torso_hist[0] = torso_hist[1] = s.torso;
      for (const auto& [name, value] : s.joints) names.push_back(name);
      for (const auto& m : p.mimic_joints) names.push_back(m.first);
      std::sort(names.begin(), names.end());
      names.erase(std::unique(names.begin(), names.end()), names.end());
    }
    if (s.step != last_step) {
      if (last_step != -2) summary.true_distance += (s.torso.translation().head<2>() - last_step_torso).norm();
      last_step_torso = s.torso.translation().head<2>();
      last_step = s.step;
    }

    // Within a tick: IMU and foot contact first, so that a consumer of the joint state has them.
    // IMU on the torso.
    const Eigen::Isometry3d imu_pose = s.torso * imu_chain_.pose(s.joints);
    if (i == 0) imu_hist[0] = imu_hist[1] = imu_pose;
    sink.imu(utime, imu.sample(imu_pose, imu_hist[0], imu_hist[1], dt, imu_rng));
    imu_hist[1] = imu_hist[0];
    imu_hist[0] = imu_pose;

    // Foot force sensors.
    ContactSample contact;
    contact.left_force = std::max(0.0, s.left_load * weight + p.contact.force_sigma * gauss(contact_rng));
    contact.right_force = std::max(0.0, s.right_load * weight + p.contact.force_sigma * gauss(contact_rng));
    contact.left_contact = contact.left_force > p.contact.threshold;
    contact.right_contact = contact.right_force > p.contact.threshold;
    sink.footContact(utime, contact);

    // Joint encoders.
    JointSample joints;
    joints.names = names;
    for (const std::string& name : names) {
      std::string source = name;
      for (const auto& m : p.mimic_joints)
        if (m.first == name) source = m.second;
      const double value = s.joints.at(source);
      const auto prev = previous_joints.find(name);
      joints.velocities.push_back(prev == previous_joints.end() ? 0.0 : (value - prev->second) / dt);
      previous_joints[name] = value;
      joints.positions.push_back(encoders.read(name, value, encoder_rng));
    }
    sink.jointState(utime, joints);

    // Motion capture of the torso.
    TruthSample truth;
    truth.torso = noisyPose(s.torso, p.mocap.position_sigma, p.mocap.rotation_sigma_deg * kDeg, mocap_rng);
    truth.velocity =
        i == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d((s.torso.translation() - torso_hist[0].translation()) / dt);
    truth.rotation_rate =
        i == 0 ? Eigen::Vector3d::Zero()
               : Eigen::Vector3d(rotationVector(torso_hist[0].linear().transpose() * s.torso.linear()) / dt);
    truth.accel = i < 2
                      ? Eigen::Vector3d::Zero()
                      : Eigen::Vector3d(
                            s.torso.linear().transpose() *
                            ((s.torso.translation() - 2.0 * torso_hist[0].translation() + torso_hist[1].translation()) /
                             (dt * dt)));
    sink.groundTruth(utime, truth);

    if (laser_every > 0 && i % laser_every == 0) {
      sink.laserScan(utime, simulateLaser(WorldAt(world_, t), s.torso * laser_chain_.pose(s.joints), p.laser, laser_rng));
      ++summary.scans;
    }
    if (depth_every > 0 && i % depth_every == 0) {
      sink.depthPoints(utime, simulateDepth(WorldAt(world_, t), s.torso * depth_chain_.pose(s.joints), p.depth, depth_rng));
      ++summary.depth_frames;
    }
    if (lidar_every > 0 && i % lidar_every == 0) {
      sink.lidarPoints(utime, lidar.scan(WorldAt(world_, t), s.torso * lidar_chain_.pose(s.joints), lidar_rng));
      ++summary.lidar_frames;
    }
    torso_hist[1] = torso_hist[0];
    torso_hist[0] = s.torso;
    if (progress && i % 100 == 0) progress(static_cast<double>(i) / static_cast<double>(ticks));
  }
  summary.max_ik_error = walker_.maxIkError();
  if (progress) progress(1.0);
  return summary;
}

}  // namespace hmcl::sim
