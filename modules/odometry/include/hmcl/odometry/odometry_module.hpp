// The hmcl-odometry process's module: JOINT_STATE (+ IMU, FOOT_CONTACT) -> ODOMETRY on a Bus.
// In its own library (hmcl::odometry_module) so that WalkingOdometry stays free of LCM and the
// fuzz harnesses and tests run exactly the handling the app runs.
#pragma once

#include "hmcl/core/process.hpp"

#include <memory>

namespace hmcl::odometry {

// Subscribes on ctx.bus; its summary() counts every skipped sample by reason.
std::unique_ptr<hmcl::Module> makeOdometryModule(const hmcl::ModuleContext& ctx);

}  // namespace hmcl::odometry
