// One simulated run: the walker in the world at the base rate, sensors at their rates, events
// handed to a sink in time order (plain types; SimLogWriter turns them into an LCM log).
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/kinematics/robot_config.hpp"
#include "hmcl/sim/footsteps.hpp"
#include "hmcl/sim/lidar3d.hpp"
#include "hmcl/sim/sensors.hpp"
#include "hmcl/sim/walker.hpp"
#include "hmcl/sim/world.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace hmcl::sim {

// The shortest decimal that reads back as exactly `value` ("0.05", not "0.050000000000000003"),
// for manifests that must reproduce a run and stay readable.
std::string shortestDecimal(double value);

// Everything of a run that is not the world, the path or the seed: config/sim/default.yaml.
struct SimParams {
  double rate_hz = 100.0;                  // joint states, IMU, contacts, ground truth
  int64_t start_utime = 1000000000000000;  // fixed epoch: logs do not depend on the wall clock
  std::string robot_config_path;           // robot.yaml with the `robot:` section
  // Joints published with the value of another (URDF mimic joints), e.g. RHipYawPitch=LHipYawPitch.
  std::vector<std::pair<std::string, std::string>> mimic_joints;
  // Leg IK start, JOINT=VALUE [rad] (bent knees), e.g. LKneePitch=0.8.
  kinematics::JointPositions ik_seed;
  double map_resolution = 0.05;  // exported OctoMap [m]
  double cloud_spacing = 0.05;   // exported point cloud [m]
  GaitParams gait;
  SlipParams slip;
  HeadMotion head;
  LaserParams laser;
  DepthParams depth;
  LidarParams lidar;
  ImuParams imu;
  EncoderParams encoders;
  ContactParams contact;
  MocapParams mocap;

  // Reads the `sim:` section (all keys optional except robot_config).
  static SimParams fromConfig(const Config& config);
  // Every value as a YAML mapping, for the run manifest.
  std::string toYamlText() const;
};

struct JointSample {
  std::vector<std::string> names;
  std::vector<double> positions, velocities;
};
struct ContactSample {
  double left_force, right_force;
  bool left_contact, right_contact;
};
struct TruthSample {
  Eigen::Isometry3d torso;                         // measured by motion capture (with its noise)
  Eigen::Vector3d velocity, rotation_rate, accel;  // map frame; body frame; body frame
};

class SimSink {
 public:
  virtual ~SimSink() = default;
  virtual void groundTruth(int64_t utime, const TruthSample& truth) = 0;
  virtual void jointState(int64_t utime, const JointSample& joints) = 0;
  virtual void imu(int64_t utime, const ImuSample& imu) = 0;
  virtual void footContact(int64_t utime, const ContactSample& contact) = 0;
  virtual void laserScan(int64_t utime, const LaserScan& scan) = 0;
  virtual void depthPoints(int64_t utime, const std::vector<Eigen::Vector3f>& points) = 0;
  // 3D lidar points in robot.lidar_frame; sinks that do not record them ignore them.
  virtual void lidarPoints(int64_t /*utime*/, const std::vector<Eigen::Vector3f>& /*points*/) {}
};

struct SimSummary {
  double duration_s = 0;
  int64_t ticks = 0, scans = 0, depth_frames = 0, lidar_frames = 0;
  double path_length = 0;    // planned walking-frame distance [m]
  double true_distance = 0;  // torso distance travelled in the plane (ground truth) [m]
  int steps = 0;
  double max_ik_error = 0;
};

class Simulation {
 public:
  Simulation(const World& world, const kinematics::RobotModel& model, const kinematics::RobotConfig& robot,
             FootstepPlan plan, const SimParams& params, uint64_t seed);
  // Runs to the end; `progress` (may be empty) gets the fraction done.
  SimSummary run(SimSink& sink, const std::function<void(double)>& progress = {});
  const Walker& walker() const { return walker_; }

 private:
  const World& world_;
  kinematics::KinematicChain laser_chain_, depth_chain_, lidar_chain_, imu_chain_;
  std::vector<std::string> held_joints_;  // on a sensor chain, driven by nothing: held at 0
  bool has_imu_frame_;
  SimParams params_;
  uint64_t seed_;
  Walker walker_;
};

}  // namespace hmcl::sim
