// Sensor models: ray-cast 2D laser and depth camera, IMU, joint encoders, foot force sensors and
// motion capture, each with its noise model. Plain Eigen types; no LCM here.
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/sim/world.hpp"

#include <Eigen/Geometry>

#include <random>
#include <string>
#include <unordered_map>
#include <vector>

namespace hmcl::sim {

using Rng = std::mt19937_64;

// URG-04LX-like planar laser. No return: max_range (no hit) or 0 (dropout / closer than min_range).
struct LaserParams {
  bool enabled = true;
  double rate_hz = 10.0;
  int beams = 683;
  double fov_deg = 240.0;
  double min_range = 0.02, max_range = 5.6;
  double range_sigma = 0.01;         // [m]
  double range_sigma_per_m = 0.005;  // added per metre of range [m/m]
  double dropout_probability = 0.01;
  double max_range_probability = 0.005;  // spurious max-range returns
  void read(const Config& c);
};

struct LaserScan {
  std::vector<float> ranges;
  double angle0 = 0, angle_step = 0;  // beam i at angle0 + i * angle_step about the laser z axis
};

LaserScan simulateLaser(const World& world, const Eigen::Isometry3d& laser_in_map, const LaserParams& p, Rng& rng);

// Depth camera (x forward, y left, z up body frame); invalid pixels are left out.
struct DepthParams {
  bool enabled = true;
  double rate_hz = 5.0;
  int width = 160, height = 120;
  double hfov_deg = 58.0, vfov_deg = 45.0;
  double min_depth = 0.5, max_depth = 4.5;
  double depth_sigma_per_m2 = 0.0028;  // depth noise sigma = k * depth^2 [1/m]
  double dropout_probability = 0.01;
  void read(const Config& c);
};

std::vector<Eigen::Vector3f> simulateDepth(const World& world, const Eigen::Isometry3d& camera_in_map,
                                           const DepthParams& p, Rng& rng);

struct ImuParams {
  double roll_pitch_sigma_deg = 0.2;       // white noise on roll and pitch
  double roll_pitch_bias_sigma_deg = 0.3;  // constant bias per run, drawn once
  double yaw_random_walk_deg = 0.05;       // yaw drift [deg / sqrt(s)]
  double gyro_sigma = 0.005;               // [rad/s]
  double gyro_bias_sigma = 0.002;          // constant per run [rad/s]
  double accel_sigma = 0.05;               // [m/s^2]
  void read(const Config& c);
};

struct ImuSample {
  Eigen::Quaterniond orientation;  // IMU frame in a gravity-aligned frame (roll, pitch true + noise; yaw drifts)
  Eigen::Vector3d gyro, accel;     // IMU frame
};

// Stateful: holds the run's biases and the yaw drift.
class ImuModel {
 public:
  ImuModel(const ImuParams& p, Rng& rng);
  // imu_in_map at t, with the poses one and two ticks before for rates (dt apart).
  ImuSample sample(const Eigen::Isometry3d& now, const Eigen::Isometry3d& previous, const Eigen::Isometry3d& before,
                   double dt, Rng& rng);

 private:
  ImuParams p_;
  double roll_bias_, pitch_bias_, yaw_drift_ = 0.0;
  Eigen::Vector3d gyro_bias_;
};

// Joint encoders: backlash (dead band: the reading follows the joint only once it has moved
// through the play), quantization and white noise.
struct EncoderParams {
  double sigma_deg = 0.05;
  double backlash_deg = 0.05;              // width of the dead band
  double resolution_deg = 360.0 / 4096.0;  // 12-bit magnetic rotary encoders; 0 = none
  void read(const Config& c);
};

class EncoderModel {
 public:
  explicit EncoderModel(const EncoderParams& p) : p_(p) {}
  double read(const std::string& joint, double true_position, Rng& rng);

 private:
  EncoderParams p_;
  std::unordered_map<std::string, double> played_;  // position seen through the dead band
};

struct ContactParams {
  double mass_kg = 5.2;
  double force_sigma = 1.0;  // [N]
  double threshold = 10.0;   // the sensor's own contact flag [N]
  void read(const Config& c);
};

struct MocapParams {
  double position_sigma = 0.001;  // [m]
  double rotation_sigma_deg = 0.1;
  void read(const Config& c);
};

// Applies small Gaussian noise to a pose (position, and rotation about a random axis).
Eigen::Isometry3d noisyPose(const Eigen::Isometry3d& pose, double position_sigma, double rotation_sigma, Rng& rng);

}  // namespace hmcl::sim
