#include "hmcl/eval/evaluation.hpp"

#include "hmcl/geometry/geometry.hpp"
#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numeric>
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

namespace {
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}
}  // namespace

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
  r.tracking.threshold_xy = params.tracking_xy;
  std::vector<double> xy;
  for (const PoseError& e : errors) xy.push_back(e.xy);
  r.tracking.within_fraction =
      double(std::count_if(xy.begin(), xy.end(), [&](double v) { return v < params.tracking_xy; })) / double(xy.size());
  r.tracking.median_xy = median(xy);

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

EstimateConsistency estimateConsistency(const Eigen::Vector3d& e, const Covariance6& covariance) {
  EstimateConsistency c;
  const int index[3] = {0, 1, 5};  // x, y, yaw
  Eigen::Matrix3d s;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) s(r, k) = covariance(index[r], index[k]);
  const Eigen::LLT<Eigen::Matrix3d> llt(s);
  const Eigen::LLT<Eigen::Matrix2d> llt_xy(s.topLeftCorner<2, 2>());
  if (!s.allFinite() || llt.info() != Eigen::Success || llt_xy.info() != Eigen::Success || !(s(2, 2) > 0)) {
    c.degenerate = true;
    c.xy_mahalanobis2 = c.yaw_sigmas = c.nees = std::numeric_limits<double>::infinity();
    return c;
  }
  c.xy_mahalanobis2 = e.head<2>().dot(llt_xy.solve(e.head<2>()));
  c.yaw_sigmas = std::abs(e[2]) / std::sqrt(s(2, 2));
  c.nees = e.dot(llt.solve(e));
  return c;
}

void annotate(EvaluationResult& result, const EstimateAnnotations& annotations) {
  Consistency& c = result.consistency;
  c = Consistency{};
  c.truth_sigma_xy = annotations.truth_sigma_xy, c.truth_sigma_yaw = annotations.truth_sigma_yaw;
  size_t in_xy = 0, in_yaw = 0;
  std::vector<double> nees;
  result.tracking.with_mode = result.tracking.lost_while_within = 0;
  Covariance6 truth_covariance = Covariance6::Zero();
  truth_covariance(0, 0) = truth_covariance(1, 1) = annotations.truth_sigma_xy * annotations.truth_sigma_xy;
  truth_covariance(5, 5) = annotations.truth_sigma_yaw * annotations.truth_sigma_yaw;
  for (ErrorRow& row : result.rows) {
    const int64_t t = row.estimate.utime;
    if (const auto it = annotations.covariance.find(t); it != annotations.covariance.end()) {
      const Eigen::Vector3d e(row.estimate.position.x() - row.truth.position.x(),
                              row.estimate.position.y() - row.truth.position.y(), row.error.yaw);
      row.consistency = estimateConsistency(e, it->second + truth_covariance);
      ++c.count;
      if (row.consistency->degenerate) {
        ++c.degenerate;
      } else {
        in_xy += row.consistency->xy_mahalanobis2 <= Consistency::kXy95;
        in_yaw += row.consistency->yaw_sigmas <= Consistency::kYaw95;
        nees.push_back(row.consistency->nees);
      }
    }
    if (auto it = annotations.mode.upper_bound(t); it != annotations.mode.begin()) {
      row.mode = std::prev(it)->second;
      ++result.tracking.with_mode;
      if (row.mode == "LOST" && row.error.xy < result.tracking.threshold_xy) ++result.tracking.lost_while_within;
    }
  }
  if (c.count > 0) {
    c.in_xy95 = double(in_xy) / double(c.count);
    c.in_yaw95 = double(in_yaw) / double(c.count);
  }
  if (!nees.empty()) {
    c.mean_nees = std::accumulate(nees.begin(), nees.end(), 0.0) / double(nees.size());
    c.median_nees = median(nees);
  }
}

}  // namespace hmcl::eval
