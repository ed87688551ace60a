// Errors of an estimated trajectory against ground truth over time, their statistics, odometry
// aligned to the map for comparison, and convergence (for global localization).
#pragma once

#include "hmcl/eval/trajectory.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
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
  // Tracking: an estimate is "within" when its xy error is below this [m].
  double tracking_xy = 0.30;
};

// Covariance of (x, y, z [m], roll, pitch, yaw [rad]) as in pose_cov_t.
using Covariance6 = Eigen::Matrix<double, 6, 6>;

// How well one estimate's reported covariance explains its error, on (x, y, yaw): the three
// quantities every robot, planar or not, is localized in (z, roll, pitch are often fixed or
// measured directly, with near-zero variance).
struct EstimateConsistency {
  bool degenerate = false;     // the (x, y, yaw) covariance is not positive definite: counted outside
  double xy_mahalanobis2 = 0;  // e_xy^T S_xy^-1 e_xy; inside the 95 % ellipse when <= chi2_2(0.95) = 5.991
  double yaw_sigmas = 0;       // |e_yaw| / sigma_yaw; inside the 95 % interval when <= 1.960
  double nees = 0;             // e^T S^-1 e over e = (x, y, yaw); chi2 with 3 dof: mean 3 when consistent
};
EstimateConsistency estimateConsistency(const Eigen::Vector3d& error_xy_yaw, const Covariance6& covariance);

// Over all estimates with a covariance. Fractions and the mean are NaN when count is 0.
struct Consistency {
  static constexpr double kXy95 = 5.991464547107979;  // chi2 quantile, 2 dof, p = 0.95 (= -2 ln 0.05)
  static constexpr double kYaw95 = 1.959963984540054;  // normal quantile, two-sided 95 %
  size_t count = 0;       // estimates with a covariance
  size_t degenerate = 0;  // of those, with a covariance that is not positive definite
  double in_xy95 = ErrorStats::kNaN, in_yaw95 = ErrorStats::kNaN;  // fractions of count
  // Over the non-degenerate ones. The mean is what NEES tests use; one collapsed cloud (variance
  // ~1e-12) makes it huge, so the median (2.37 for chi2 with 3 dof) is reported too.
  double mean_nees = ErrorStats::kNaN, median_nees = ErrorStats::kNaN;
  double truth_sigma_xy = 0, truth_sigma_yaw = 0;  // the ground truth's own error, added (EstimateAnnotations)
};

// The figures a tracking target is stated in: share of estimates within params.tracking_xy,
// median xy error, and estimates the filter called LOST while within tracking_xy.
struct TrackingFigures {
  double threshold_xy = 0;
  double within_fraction = ErrorStats::kNaN;
  double median_xy = ErrorStats::kNaN;
  size_t with_mode = 0;          // estimates with a known filter mode
  size_t lost_while_within = 0;  // mode LOST and xy error below threshold_xy
};

// What the filter said about each estimate besides the pose, keyed by the estimate's utime.
struct EstimateAnnotations {
  std::map<int64_t, Covariance6> covariance;
  // Filter mode (e.g. "TRACKING", "LOST") per update time; an estimate takes the latest mode at or
  // before its utime.
  std::map<int64_t, std::string> mode;
  // Standard deviations of the ground truth's own error (x and y [m], yaw [rad]), added to each
  // reported covariance before the consistency figures: a reference good to a few cm (a SLAM
  // trajectory, not motion capture) cannot show an estimate inconsistent by errors within its own.
  double truth_sigma_xy = 0, truth_sigma_yaw = 0;
};

// One estimate with the ground truth interpolated at its utime.
struct ErrorRow {
  StampedPose estimate, truth;
  PoseError error;
  double time_s = 0;                    // since the first matched estimate
  double distance_m = 0;                // ground-truth xy path length since the first matched estimate
  std::optional<StampedPose> odometry;  // odometry in the map frame at utime (when available)
  std::optional<PoseError> odometry_error;
  std::optional<EstimateConsistency> consistency;  // when the estimate came with a covariance
  std::string mode;                                // filter mode at the estimate ("" unknown)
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

  Consistency consistency;   // filled by annotate()
  TrackingFigures tracking;  // filled by evaluate(); lost_while_within by annotate()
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

// Adds the filter's covariances and modes to the rows and computes result.consistency and
// result.tracking's LOST count. Error e = estimate - truth: x, y in the map frame, yaw wrapped.
void annotate(EvaluationResult& result, const EstimateAnnotations& annotations);

}  // namespace hmcl::eval
