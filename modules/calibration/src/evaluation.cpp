#include "hmcl/calibration/evaluation.hpp"

#include <mrpt/math/wrap2pi.h>
#include <mrpt/poses/CPose2D.h>

#include <cmath>

namespace hmcl::calibration {

namespace {

mrpt::poses::CPose2D pose2(const Eigen::Vector3d& p) { return mrpt::poses::CPose2D(p.x(), p.y(), p.z()); }
Eigen::Vector3d vec(const mrpt::poses::CPose2D& p) { return {p.x(), p.y(), p.phi()}; }

}  // namespace

std::vector<Eigen::Vector3d> deadReckon(const std::vector<Increment>& increments, const Eigen::Matrix3d& m, bool truth,
                                        const Eigen::Vector3d& start) {
  std::vector<Eigen::Vector3d> poses{start};
  mrpt::poses::CPose2D pose = pose2(start);
  for (const auto& inc : increments) {
    const Eigen::Vector3d u = truth ? inc.truthPlanar() : Eigen::Vector3d(m * inc.odometryPlanar());
    pose = pose + pose2(u);
    poses.push_back(vec(pose));
  }
  return poses;
}

DriftMetrics evaluateDrift(const std::vector<Increment>& increments, const Eigen::Matrix3d& m, double segment_length) {
  DriftMetrics metrics;
  if (increments.empty()) return metrics;
  const auto odo = deadReckon(increments, m, false);
  const auto truth = deadReckon(increments, m, true);
  std::vector<double> walked{0.0};  // cumulative truth distance at each pose
  for (const auto& inc : increments) {
    walked.push_back(walked.back() + std::hypot(inc.truth.x(), inc.truth.y()));
    metrics.turned += std::abs(inc.truth.yaw());
  }
  metrics.distance = walked.back();
  const auto relative_error = [&](size_t a, size_t b) {
    const mrpt::poses::CPose2D truth_rel = pose2(truth[b]) - pose2(truth[a]);
    const mrpt::poses::CPose2D odo_rel = pose2(odo[b]) - pose2(odo[a]);
    Eigen::Vector3d e = vec(odo_rel - truth_rel);
    e.z() = mrpt::math::wrapToPi(e.z());
    return e;
  };
  metrics.final_error = relative_error(0, truth.size() - 1);
  if (metrics.distance > 0) {
    metrics.drift_per_m = metrics.final_error.cwiseAbs() / metrics.distance;
    metrics.translation_drift_per_m = std::hypot(metrics.final_error.x(), metrics.final_error.y()) / metrics.distance;
  }
  // Sub-trajectories starting at every pose, ending once `segment_length` has been walked.
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  size_t b = 0;
  for (size_t a = 0; a < truth.size(); ++a) {
    while (b < truth.size() && walked[b] - walked[a] < segment_length) ++b;
    if (b >= truth.size()) break;
    const Eigen::Vector3d e = relative_error(a, b) / (walked[b] - walked[a]);
    sum_sq += e.cwiseAbs2();
    ++metrics.segments;
  }
  if (metrics.segments > 0) {
    metrics.rms_error_per_m = (sum_sq / metrics.segments).cwiseSqrt();
  } else if (metrics.distance > 0) {  // shorter than one segment: the whole run is the segment
    metrics.rms_error_per_m = metrics.drift_per_m;
    metrics.segments = 1;
  }
  return metrics;
}

DriftMetrics combineMetrics(const std::vector<DriftMetrics>& runs) {
  DriftMetrics total;
  double weight = 0;
  Eigen::Vector3d rms_sq = Eigen::Vector3d::Zero();
  for (const auto& r : runs) {
    total.distance += r.distance;
    total.turned += r.turned;
    total.segments += r.segments;
    total.final_error += r.final_error.cwiseAbs();
    total.drift_per_m += r.drift_per_m * r.distance;
    total.translation_drift_per_m += r.translation_drift_per_m * r.distance;
    rms_sq += r.rms_error_per_m.cwiseAbs2() * r.distance;
    weight += r.distance;
  }
  if (weight > 0) {
    total.drift_per_m /= weight;
    total.translation_drift_per_m /= weight;
    total.rms_error_per_m = (rms_sq / weight).cwiseSqrt();
  }
  return total;
}

}  // namespace hmcl::calibration
