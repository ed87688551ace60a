#include "hmcl/eval/evaluation.hpp"

#include "hmcl/geometry/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hmcl::eval {

double wrapAngle(double angle) {
  double r = std::remainder(angle, 2.0 * M_PI);  // [−π, π]
  if (r <= -M_PI) r += 2.0 * M_PI;
  return r;
}

PoseError poseError(const StampedPose& estimate, const StampedPose& truth) {
  PoseError e;
  const Eigen::Vector3d d = estimate.position - truth.position;
  e.xy = d.head<2>().norm();
  e.z = d.z();
  const Eigen::Vector3d rpy_est = geometry::rollPitchYaw(estimate.orientation.toRotationMatrix());
  const Eigen::Vector3d rpy_true = geometry::rollPitchYaw(truth.orientation.toRotationMatrix());
  e.roll = wrapAngle(rpy_est[0] - rpy_true[0]);
  e.pitch = wrapAngle(rpy_est[1] - rpy_true[1]);
  e.yaw = wrapAngle(rpy_est[2] - rpy_true[2]);
  e.angle = Eigen::AngleAxisd(truth.orientation.conjugate() * estimate.orientation).angle();
  if (e.angle > M_PI) e.angle = 2.0 * M_PI - e.angle;
  return e;
}

ErrorStats computeStats(const std::vector<double>& values) {
  ErrorStats s;
  s.count = values.size();
  if (values.empty()) return s;
  double sum = 0, sum_sq = 0, max = 0;
  for (double v : values) {
    const double a = std::abs(v);
    sum += a;
    sum_sq += a * a;
    max = std::max(max, a);
  }
  const double n = static_cast<double>(values.size());
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  double var = 0;
  for (double v : values) var += (std::abs(v) - s.mean) * (std::abs(v) - s.mean);
  s.stddev = std::sqrt(var / n);
  s.max = max;
  return s;
}

PoseErrorStats computeStats(const std::vector<PoseError>& errors) {
  auto column = [&](double PoseError::*member) {
    std::vector<double> v;
    v.reserve(errors.size());
    for (const PoseError& e : errors) v.push_back(e.*member);
    return computeStats(v);
  };
  return {column(&PoseError::xy),    column(&PoseError::z),   column(&PoseError::roll),
          column(&PoseError::pitch), column(&PoseError::yaw), column(&PoseError::angle)};
}

std::optional<std::pair<int64_t, Eigen::Isometry3d>> alignOdometry(const Trajectory& odometry, const Trajectory& truth,
                                                                   int64_t max_gap_us) {
  if (odometry.empty() || truth.empty()) return std::nullopt;
  auto tryAt = [&](int64_t t) -> std::optional<std::pair<int64_t, Eigen::Isometry3d>> {
    const auto gt = truth.interpolate(t, max_gap_us);
    const auto odo = odometry.interpolate(t, max_gap_us);
    if (!gt || !odo) return std::nullopt;
    return std::make_pair(t, Eigen::Isometry3d(gt->isometry() * odo->isometry().inverse()));
  };
  // Odometry starting after the ground truth: its first sample; otherwise the truth's start.
  if (truth.front().utime > odometry.front().utime)
    if (auto a = tryAt(truth.front().utime)) return a;
  for (const StampedPose& p : odometry) {
    if (p.utime < truth.front().utime) continue;
    if (p.utime > truth.back().utime) break;
    if (auto a = tryAt(p.utime)) return a;
  }
  return std::nullopt;
}

EvaluationResult evaluate(const Trajectory& estimate, const Trajectory& truth, const Trajectory& odometry,
                          const EvaluationParams& params) {
  EvaluationResult r;
  r.estimates_total = estimate.size();
  if (truth.empty()) throw EvalError("no ground-truth poses to evaluate against");

  if (auto alignment = alignOdometry(odometry, truth, params.max_gap_us)) {
    r.has_odometry = true;
    r.alignment_utime = alignment->first;
    r.map_from_odom = alignment->second;
    r.odometry_in_map = odometry.transformed(r.map_from_odom);
  }

  std::vector<PoseError> errors, odometry_errors;
  for (const StampedPose& est : estimate) {
    const auto gt = truth.interpolate(est.utime, params.max_gap_us);
    if (!gt) {
      ++r.estimates_unmatched;
      continue;
    }
    ErrorRow row;
    row.estimate = est;
    row.truth = *gt;
    row.error = poseError(est, *gt);
    if (!r.rows.empty()) {
      const ErrorRow& prev = r.rows.back();
      row.time_s = static_cast<double>(est.utime - r.rows.front().estimate.utime) * 1e-6;
      row.distance_m = prev.distance_m + (row.truth.position - prev.truth.position).head<2>().norm();
    }
    if (r.has_odometry) {
      row.odometry = r.odometry_in_map.interpolate(est.utime, params.max_gap_us);
      if (row.odometry) {
        row.odometry_error = poseError(*row.odometry, *gt);
        odometry_errors.push_back(*row.odometry_error);
      }
    }
    errors.push_back(row.error);
    r.rows.push_back(std::move(row));
  }
  if (r.rows.empty()) {
    std::ostringstream msg;
    msg << "none of the " << estimate.size() << " estimates lies within the ground truth's time span ["
        << truth.front().utime << ", " << truth.back().utime << "] us";
    if (!estimate.empty())
      msg << " (estimates span [" << estimate.front().utime << ", " << estimate.back().utime << "])";
    throw EvalError(msg.str());
  }
  r.duration_s = r.rows.back().time_s;
  r.distance_m = r.rows.back().distance_m;
  r.estimate = computeStats(errors);
  r.odometry = computeStats(odometry_errors);

  // Converged from the row after the last one at or above the threshold.
  size_t first_good = 0;
  for (size_t i = 0; i < r.rows.size(); ++i)
    if (!(r.rows[i].error.xy < params.convergence_xy)) first_good = i + 1;
  if (first_good < r.rows.size()) {
    Convergence& c = r.convergence;
    c.converged = true;
    c.row = first_good;
    c.utime = r.rows[first_good].estimate.utime;
    c.time_s = r.rows[first_good].time_s;
    c.distance_m = r.rows[first_good].distance_m;
    r.after_convergence =
        computeStats(std::vector<PoseError>(errors.begin() + static_cast<long>(first_good), errors.end()));
  } else {
    r.after_convergence = computeStats(std::vector<PoseError>{});
  }
  return r;
}

}  // namespace hmcl::eval
