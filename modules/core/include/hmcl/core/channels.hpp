// LCM channel names, with the defaults of shared/design.md, overridable in config.
#pragma once

#include "hmcl/core/config.hpp"

#include <string>

namespace hmcl {

struct Channels {
  std::string joint_state = "JOINT_STATE";                  // joint_state_t
  std::string imu = "IMU";                                  // ins_t
  std::string foot_contact = "FOOT_CONTACT";                // foot_contact_t
  std::string scan = "SCAN";                                // planar_lidar_t
  std::string depth_points = "DEPTH_POINTS";                // point_cloud_t
  std::string lidar_points = "LIDAR_POINTS";                // point_cloud_t (3D lidar)
  std::string odometry = "ODOMETRY";                        // odometry_t
  std::string pose_estimate = "POSE_ESTIMATE";              // pose_cov_t
  std::string particles = "PARTICLES";                      // particle_cloud_t
  std::string localization_status = "LOCALIZATION_STATUS";  // localization_status_t
  std::string initial_pose = "INITIAL_POSE";                // pose_cov_t
  std::string ground_truth = "GROUND_TRUTH";                // pose_t

  // Reads the optional `channels:` section of a config (keys as the member names above).
  static Channels fromConfig(const Config& config);
};

}  // namespace hmcl
