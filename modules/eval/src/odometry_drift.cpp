#include "hmcl/eval/odometry_drift.hpp"

#include <cmath>
#include <cstdio>

namespace hmcl::eval {

OdometryDrift odometryDrift(const Trajectory& odometry, const Trajectory& truth, const EvaluationParams& params) {
  const auto alignment = alignOdometry(odometry, truth, params.max_gap_us);
  if (!alignment) throw EvalError("the odometry and the ground truth never overlap in time");
  OdometryDrift d;
  d.errors = evaluate(odometry.transformed(alignment->second), truth, {}, params);
  d.distance_m = d.errors.distance_m;
  const PoseError& last = d.errors.rows.back().error;
  if (d.distance_m > 0) {
    d.xy_per_m = last.xy / d.distance_m;
    d.yaw_per_m = std::abs(last.yaw) / d.distance_m;
  }
  return d;
}

std::string formatOdometrySummary(const OdometryDrift& d, const std::string& log_path) {
  constexpr double kDeg = 180.0 / M_PI;
  const EvaluationResult& r = d.errors;
  const PoseError& last = r.rows.back().error;
  char text[1024];
  std::snprintf(text, sizeof text,
                "hmcl-eval: %s (odometry only: no POSE_ESTIMATE)\n"
                "  odometry aligned to ground truth at its start; %zu samples, %.1f s, %.2f m walked\n"
                "  drift per metre walked: xy %.1f cm/m, yaw %.2f deg/m\n"
                "  final error: xy %.1f cm, z %.1f cm, yaw %.2f deg\n"
                "  xy error: mean %.1f cm, max %.1f cm; yaw error: mean %.2f deg, max %.2f deg\n",
                log_path.c_str(), r.rows.size(), r.duration_s, d.distance_m, d.xy_per_m * 100,
                d.yaw_per_m * kDeg, last.xy * 100, last.z * 100, last.yaw * kDeg, r.estimate.xy.mean * 100,
                r.estimate.xy.max * 100, r.estimate.yaw.mean * kDeg, r.estimate.yaw.max * kDeg);
  return text;
}

}  // namespace hmcl::eval
