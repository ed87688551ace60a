// Odometry alone against ground truth (a log with ODOMETRY + GROUND_TRUTH, no localization):
// the odometry aligned to the map at its start, its error over time and its drift per metre.
#pragma once

#include "hmcl/eval/evaluation.hpp"

#include <string>

namespace hmcl::eval {

struct OdometryDrift {
  EvaluationResult errors;  // the aligned odometry as the "estimate": stats, final error
  double distance_m = 0;    // ground-truth xy path length over the matched stretch
  double xy_per_m = 0;      // final xy error / distance [m/m]
  double yaw_per_m = 0;     // |final yaw error| / distance [rad/m]
};

// Throws EvalError when odometry and truth never overlap.
OdometryDrift odometryDrift(const Trajectory& odometry, const Trajectory& truth, const EvaluationParams& params);

// The terminal summary of an odometry-only evaluation.
std::string formatOdometrySummary(const OdometryDrift& drift, const std::string& log_path);

}  // namespace hmcl::eval
