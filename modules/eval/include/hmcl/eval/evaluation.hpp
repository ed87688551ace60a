// Errors of an estimated trajectory against ground truth over time, their statistics, odometry
// aligned to the map for comparison, and convergence (for global localization).
#pragma once

#include "hmcl/eval/trajectory.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace hmcl::eval {

// Wraps an angle to (−π, π].
double wrapAngle(double angle);

// Estimate minus truth. z, roll, pitch, yaw are signed (angles wrapped to (−π, π]); xy is the
// horizontal distance and `angle` the angle of the relative rotation truth⁻¹·estimate, in [0, π].
struct PoseError {
  double xy = 0, z = 0, roll = 0, pitch = 0, yaw = 0, angle = 0;  // [m], [m], [rad] ...
};
PoseError poseError(const StampedPose& estimate, const StampedPose& truth);

// Statistics of the absolute values of one error quantity. stddev is the population standard
// deviation (divides by count). All NaN when count is 0.
struct ErrorStats {
  size_t count = 0;
  double mean = kNaN, stddev = kNaN, rmse = kNaN, max = kNaN;
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
};
ErrorStats computeStats(const std::vector<double>& values);

// ErrorStats for each PoseError quantity.
struct PoseErrorStats {
  ErrorStats xy, z, roll, pitch, yaw, angle;
};
PoseErrorStats computeStats(const std::vector<PoseError>& errors);

struct EvaluationParams {
  // Ground-truth (and odometry) samples further apart than this are not interpolated between.
  int64_t max_gap_us = 500000;
  // Converged: the xy error stays below this from some estimate to the end [m].
  double convergence_xy = 0.10;
};

// One estimate with the ground truth interpolated at its utime.
struct ErrorRow {
  StampedPose estimate, truth;
  PoseError error;
  double time_s = 0;                    // since the first matched estimate
  double distance_m = 0;                // ground-truth xy path length since the first matched estimate
  std::optional<StampedPose> odometry;  // odometry in the map frame at utime (when available)
  std::optional<PoseError> odometry_error;
};

struct Convergence {
  bool converged = false;
  size_t row = 0;  // first row of the final stretch below the threshold
  int64_t utime = 0;
  double time_s = 0;      // since the first matched estimate
  double distance_m = 0;  // walked until then
};

struct EvaluationResult {
  std::vector<ErrorRow> rows;             // matched estimates, in time order
  size_t estimates_total = 0;             // estimates given
  size_t estimates_unmatched = 0;         // no ground truth at their utime (outside its span or in a gap)
  double duration_s = 0, distance_m = 0;  // of the matched stretch (ground truth)

  PoseErrorStats estimate;
  // Odometry: aligned to the map with T_map_odom = GT(t0)·odo(t0)⁻¹ at the first time t0 where
  // both exist; errors at the estimates' utimes (rows where odometry interpolates).
  bool has_odometry = false;
  int64_t alignment_utime = 0;
  Eigen::Isometry3d map_from_odom = Eigen::Isometry3d::Identity();
  Trajectory odometry_in_map;
  PoseErrorStats odometry;

  Convergence convergence;
  // Estimate errors from convergence on (count 0 when not converged).
  PoseErrorStats after_convergence;
};

// T_map_odom = GT(t0)·odo(t0)⁻¹ at the first t0 (an odometry sample time, or the ground truth's
// start) where both interpolate; nullopt when they never overlap.
std::optional<std::pair<int64_t, Eigen::Isometry3d>> alignOdometry(const Trajectory& odometry, const Trajectory& truth,
                                                                   int64_t max_gap_us);

// Associates each estimate with the interpolated ground truth, computes the errors, the
// statistics, the odometry comparison (when `odometry` is not empty) and convergence.
// Throws EvalError when no estimate falls within the ground truth.
EvaluationResult evaluate(const Trajectory& estimate, const Trajectory& truth, const Trajectory& odometry,
                          const EvaluationParams& params = {});

}  // namespace hmcl::eval
