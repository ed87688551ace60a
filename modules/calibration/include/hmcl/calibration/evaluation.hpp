// How well a drift matrix explains a run: planar dead reckoning with M · u' against the ground
// truth composed from the same increments.
#pragma once

#include "hmcl/calibration/increments.hpp"

#include <Eigen/Core>

#include <vector>

namespace hmcl::calibration {

struct DriftMetrics {
  double distance = 0;  // ground-truth distance walked [m]
  double turned = 0;    // ground-truth |yaw| turned [rad]
  // Error of the dead-reckoned end pose in the true end pose's frame (x forward, y left, yaw).
  Eigen::Vector3d final_error = Eigen::Vector3d::Zero();
  // |final_error| / distance: [m/m], [m/m], [rad/m]; translation = hypot(x, y) / distance.
  Eigen::Vector3d drift_per_m = Eigen::Vector3d::Zero();
  double translation_drift_per_m = 0;
  // RMS over all sub-trajectories of `segment_length` metres of their relative error per metre.
  Eigen::Vector3d rms_error_per_m = Eigen::Vector3d::Zero();
  int segments = 0;
};

// Planar poses (x, y, yaw) composed from a start pose with M · u' (truth = false) or with the
// truth increments (truth = true); one more pose than increments.
std::vector<Eigen::Vector3d> deadReckon(const std::vector<Increment>& increments, const Eigen::Matrix3d& drift_matrix,
                                        bool truth, const Eigen::Vector3d& start = Eigen::Vector3d::Zero());

DriftMetrics evaluateDrift(const std::vector<Increment>& increments, const Eigen::Matrix3d& drift_matrix,
                           double segment_length = 1.0);

// Mean of the runs' metrics, each run weighted by its distance.
DriftMetrics combineMetrics(const std::vector<DriftMetrics>& runs);

}  // namespace hmcl::calibration
