// The hmcl-odometry process's module: JOINT_STATE (+ IMU, FOOT_CONTACT) -> ODOMETRY on a Bus.
// In its own library (hmcl::odometry_module) so that WalkingOdometry stays free of LCM and the
// fuzz harnesses and tests run exactly the handling the app runs.
#pragma once

#include "hmcl/core/process.hpp"
#include "hmcl/kinematics/robot_model.hpp"

#include <memory>

namespace hmcl::odometry {

// Subscribes on ctx.bus; its summary() counts every skipped sample by reason.
std::unique_ptr<hmcl::Module> makeOdometryModule(const hmcl::ModuleContext& ctx);
// The same with the robot model of ctx.config already loaded (the fuzz harnesses build a module per
// input; parsing the URDF each time would dominate).
std::unique_ptr<hmcl::Module> makeOdometryModuleWithModel(const hmcl::ModuleContext& ctx, const kinematics::RobotModel& model);

}  // namespace hmcl::odometry
