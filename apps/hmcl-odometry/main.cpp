// hmcl-odometry: JOINT_STATE (+ IMU, FOOT_CONTACT) -> ODOMETRY, the kinematic walking odometry.
//
//   hmcl-odometry --config config/robots/nao/odometry.yaml [--lcm-url URL] [--log IN --out OUT]
#include "hmcl/core/process.hpp"
#include "hmcl/odometry/odometry_module.hpp"

int main(int argc, char** argv) {
  hmcl::ModuleProcess process("hmcl-odometry",
                              "Kinematic walking odometry: JOINT_STATE (+ IMU, FOOT_CONTACT) -> ODOMETRY "
                              "(torso pose in odom, support foot, torso height, step count).");
  return process.run(argc, argv, hmcl::odometry::makeOdometryModule);
}
