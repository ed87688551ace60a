#include "hmcl/calibration/increments.hpp"

#include "hmcl/geometry/geometry.hpp"

#include <mrpt/math/wrap2pi.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hmcl::calibration {

std::optional<mrpt::poses::CPose3D> interpolate(const Trajectory& trajectory, int64_t utime, int64_t max_gap_us) {
  if (trajectory.empty() || utime < trajectory.front().utime || utime > trajectory.back().utime) return std::nullopt;
  const auto after = std::lower_bound(trajectory.begin(), trajectory.end(), utime,
                                      [](const StampedPose& s, int64_t t) { return s.utime < t; });
  if (after->utime == utime) return after->pose;
  const auto before = after - 1;
  if (after->utime - before->utime > max_gap_us) return std::nullopt;
  return geometry::interpolate(before->pose, after->pose, geometry::timeFraction(before->utime, after->utime, utime));
}

SegmentationParams SegmentationParams::fromConfig(const Config& c) {
  SegmentationParams p;
  const std::string mode = c.getChoice("mode", {"distance", "step", "time"}, "distance");
  p.mode = mode == "step" ? Mode::Step : mode == "time" ? Mode::Time : Mode::Distance;
  p.min_distance = c.getInRange<double>("min_distance", 1e-3, 10.0, p.min_distance);
  p.min_rotation = c.getInRange<double>("min_rotation", 1e-3, 10.0, p.min_rotation);
  p.window_s = c.getInRange<double>("window_s", 1e-3, 1000.0, p.window_s);
  p.max_truth_gap_s = c.getInRange<double>("max_truth_gap_s", 1e-4, 10.0, p.max_truth_gap_s);
  p.max_error_translation = c.getInRange<double>("max_error_translation", 1e-4, 100.0, p.max_error_translation);
  p.max_error_rotation = c.getInRange<double>("max_error_rotation", 1e-4, 10.0, p.max_error_rotation);
  return p;
}

const char* modeName(SegmentationParams::Mode mode) {
  switch (mode) {
    case SegmentationParams::Mode::Step:
      return "step";
    case SegmentationParams::Mode::Time:
      return "time";
    default:
      return "distance";
  }
}

RunIncrements cutIncrements(const Trajectory& odometry, const Trajectory& truth, const SegmentationParams& params,
                            const std::string& name) {
  RunIncrements run;
  run.name = name;
  if (odometry.size() < 2) return run;
  const auto max_gap_us = static_cast<int64_t>(params.max_truth_gap_s * 1e6);
  const auto window_us = static_cast<int64_t>(params.window_s * 1e6);
  size_t anchor = 0;
  for (size_t b = 1; b < odometry.size(); ++b) {
    const StampedPose& a_sample = odometry[anchor];
    const StampedPose& b_sample = odometry[b];
    const mrpt::poses::CPose3D u = b_sample.pose - a_sample.pose;  // a⁻¹ ⊕ b
    bool cut = false;
    switch (params.mode) {
      case SegmentationParams::Mode::Distance:
        cut = std::hypot(u.x(), u.y()) >= params.min_distance || std::abs(u.yaw()) >= params.min_rotation;
        break;
      case SegmentationParams::Mode::Step:
        cut = b_sample.step_count != a_sample.step_count;
        break;
      case SegmentationParams::Mode::Time:
        cut = b_sample.utime - a_sample.utime >= window_us;
        break;
    }
    if (!cut) continue;
    const auto truth_a = interpolate(truth, a_sample.utime, max_gap_us);
    const auto truth_b = interpolate(truth, b_sample.utime, max_gap_us);
    anchor = b;
    if (!truth_a || !truth_b) {
      ++run.without_truth;
      continue;
    }
    Increment inc;
    inc.begin_utime = a_sample.utime;
    inc.end_utime = b_sample.utime;
    inc.odometry = u;
    inc.truth = *truth_b - *truth_a;
    const Eigen::Vector3d error = inc.truthPlanar() - inc.odometryPlanar();
    const double translation_error = std::hypot(error.x(), error.y());
    const double rotation_error = std::abs(mrpt::math::wrapToPi(error.z()));
    if (!std::isfinite(translation_error) || !std::isfinite(rotation_error) ||
        translation_error > params.max_error_translation || rotation_error > params.max_error_rotation) {
      ++run.jumps;
      if (run.jump_examples.size() < 5) {
        std::ostringstream s;
        s << "utime " << inc.begin_utime << ".." << inc.end_utime << ": truth differs from odometry by "
          << translation_error << " m, " << rotation_error << " rad";
        run.jump_examples.push_back(s.str());
      }
      continue;
    }
    if (run.increments.empty()) run.truth_start = {truth_a->x(), truth_a->y(), truth_a->yaw()};
    run.increments.push_back(inc);
  }
  return run;
}

}  // namespace hmcl::calibration
