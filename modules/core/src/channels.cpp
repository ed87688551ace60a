#include "hmcl/core/channels.hpp"

namespace hmcl {

Channels Channels::fromConfig(const Config& config) {
  Channels c;
  const Config section = config.sectionOrEmpty("channels");
  c.joint_state = section.get<std::string>("joint_state", c.joint_state);
  c.imu = section.get<std::string>("imu", c.imu);
  c.foot_contact = section.get<std::string>("foot_contact", c.foot_contact);
  c.scan = section.get<std::string>("scan", c.scan);
  c.depth_points = section.get<std::string>("depth_points", c.depth_points);
  c.lidar_points = section.get<std::string>("lidar_points", c.lidar_points);
  c.odometry = section.get<std::string>("odometry", c.odometry);
  c.pose_estimate = section.get<std::string>("pose_estimate", c.pose_estimate);
  c.particles = section.get<std::string>("particles", c.particles);
  c.localization_status = section.get<std::string>("localization_status", c.localization_status);
  c.initial_pose = section.get<std::string>("initial_pose", c.initial_pose);
  c.ground_truth = section.get<std::string>("ground_truth", c.ground_truth);
  return c;
}

}  // namespace hmcl
