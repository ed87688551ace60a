// Motion increments for drift calibration: odometry and ground truth associated by time and cut
// into pieces the way the localization's motion model applies them, u = x̃_a⁻¹ ⊕ x̃_b.
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/localization/motion_model.hpp"

#include <mrpt/poses/CPose3D.h>

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hmcl::calibration {

struct StampedPose {
  int64_t utime = 0;  // [us]
  mrpt::poses::CPose3D pose;
  int64_t step_count = 0;  // odometry only: support-foot changes so far
};
using Trajectory = std::vector<StampedPose>;

// Pose at `utime` between the two samples around it (linear position, slerp rotation); nullopt
// outside the trajectory or when those samples are more than `max_gap_us` apart.
std::optional<mrpt::poses::CPose3D> interpolate(const Trajectory& trajectory, int64_t utime, int64_t max_gap_us);

struct Increment {
  int64_t begin_utime = 0, end_utime = 0;
  mrpt::poses::CPose3D odometry;  // x̃_a⁻¹ ⊕ x̃_b of the odometry torso poses
  mrpt::poses::CPose3D truth;     // the same for the ground-truth torso poses
  // (dx, dy, dyaw), as the motion model reads them.
  Eigen::Vector3d odometryPlanar() const { return localization::MotionModel::planarPart(odometry); }
  Eigen::Vector3d truthPlanar() const { return localization::MotionModel::planarPart(truth); }
};

struct SegmentationParams {
  enum class Mode { Distance, Step, Time };
  // Distance: a new increment once the odometry moved min_distance or turned min_rotation (as
  // the localization's filter.update_min_distance / update_min_rotation); Step: one per
  // support-foot change; Time: one per window_s.
  Mode mode = Mode::Distance;
  double min_distance = 0.05;    // [m]
  double min_rotation = 0.1;     // [rad]
  double window_s = 0.5;         // [s]
  double max_truth_gap_s = 0.1;  // ground truth is interpolated only between samples this close
  // An increment whose truth differs from the odometry by more than this is a ground-truth
  // jump (or an odometry glitch) and is left out.
  double max_error_translation = 0.1;  // [m]
  double max_error_rotation = 0.3;     // [rad]

  // Reads a `segmentation:` section (all keys optional).
  static SegmentationParams fromConfig(const Config& section);
};

const char* modeName(SegmentationParams::Mode mode);

struct RunIncrements {
  std::string name;
  std::vector<Increment> increments;
  Eigen::Vector3d truth_start = Eigen::Vector3d::Zero();  // planar truth pose (map) where the first increment begins
  int64_t without_truth = 0;                              // cut points where no ground truth could be interpolated
  int64_t jumps = 0;                                      // increments left out as ground-truth jumps
  std::vector<std::string> jump_examples;                 // a few of them, for the report
};

// Cuts the odometry into increments and pairs each with the ground truth over the same interval.
RunIncrements cutIncrements(const Trajectory& odometry, const Trajectory& truth, const SegmentationParams& params,
                            const std::string& name = "");

}  // namespace hmcl::calibration
