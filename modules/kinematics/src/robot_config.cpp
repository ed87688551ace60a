#include "hmcl/kinematics/robot_config.hpp"

#include <sstream>

namespace hmcl::kinematics {
namespace {

std::vector<std::string> splitNames(const std::string& text) {
  std::string spaced = text;
  for (char& c : spaced) {
    if (c == ',') c = ' ';
  }
  std::istringstream stream(spaced);
  std::vector<std::string> names;
  for (std::string name; stream >> name;) names.push_back(name);
  return names;
}

}  // namespace

RobotConfig RobotConfig::fromConfig(const hmcl::Config& config) {
  const hmcl::Config section = config.has("robot") ? config.section("robot") : config;
  RobotConfig robot;
  robot.urdf_path = section.getPath("urdf");
  robot.torso_link = section.get<std::string>("torso_link");
  // Legged odometry and the simulator need the soles; localization does not (any robot that
  // publishes ODOMETRY): requireSoles() says so where they are needed.
  robot.left_sole_link = section.get<std::string>("left_sole_link", "");
  robot.right_sole_link = section.get<std::string>("right_sole_link", "");
  robot.imu_frame = section.get<std::string>("imu_frame", "");
  robot.laser_frame = section.get<std::string>("laser_frame", "");
  robot.depth_frame = section.get<std::string>("depth_frame", "");
  robot.lidar_frame = section.get<std::string>("lidar_frame", "");
  robot.head_joints = splitNames(section.get<std::string>("head_joints", ""));
  robot.mass_kg = section.getInRange<double>("mass_kg", 0.0, 1e4, 0.0);
  for (const std::string* link : {&robot.torso_link, &robot.left_sole_link, &robot.right_sole_link, &robot.imu_frame,
                                  &robot.laser_frame, &robot.depth_frame, &robot.lidar_frame}) {
    const std::string key = "frames." + *link;
    if (link->empty() || !section.has(key)) continue;
    FixedFrame frame;
    frame.name = *link;
    frame.parent = section.get<std::string>(key + ".parent");
    if (section.has(key + ".xyz")) frame.xyz = Eigen::Map<const Eigen::Vector3d>(section.getVector(key + ".xyz", 3).data());
    if (section.has(key + ".rpy")) frame.rpy = Eigen::Map<const Eigen::Vector3d>(section.getVector(key + ".rpy", 3).data());
    robot.frames.push_back(frame);
  }
  return robot;
}

void RobotConfig::requireSoles(const std::string& who) const {
  if (left_sole_link.empty() || right_sole_link.empty())
    throw KinematicsError(who + " needs robot.left_sole_link and robot.right_sole_link (the feet's sole frames)");
}

RobotModel RobotConfig::loadModel() const {
  RobotModel model = RobotModel::fromUrdfFile(urdf_path, frames);
  check(model);
  return model;
}

void RobotConfig::check(const RobotModel& model) const {
  const std::pair<const char*, const std::string*> links[] = {
      {"torso_link", &torso_link}, {"left_sole_link", &left_sole_link}, {"right_sole_link", &right_sole_link},
      {"imu_frame", &imu_frame},   {"laser_frame", &laser_frame},       {"depth_frame", &depth_frame},
      {"lidar_frame", &lidar_frame}};
  for (const auto& [key, link] : links) {
    if (!link->empty() && !model.hasLink(*link)) {
      throw KinematicsError("URDF '" + model.source() + "' has no link '" + *link + "' (robot." + key + ")");
    }
  }
  for (const std::string& joint : head_joints) {
    if (!model.hasJoint(joint)) {
      throw KinematicsError("URDF '" + model.source() + "' has no joint '" + joint + "' (robot.head_joints)");
    }
  }
}

double RobotConfig::massKg(const RobotModel& model) const {
  if (mass_kg > 0) return mass_kg;
  const double mass = model.totalMass();
  if (!(mass > 0)) {
    throw KinematicsError("URDF '" + model.source() +
                          "' has no link masses: set robot.mass_kg (needed for weight-relative force thresholds)");
  }
  return mass;
}

}  // namespace hmcl::kinematics
