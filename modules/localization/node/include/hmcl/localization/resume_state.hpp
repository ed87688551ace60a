// hmcl-localize's warm start: the last published estimate, its covariance and the odometry pose it
// was computed with, kept in a small text file (config `localization.state_file`) that is replaced
// atomically after every update, so a localizer killed at any instant (kill -9, a crash, a power
// cut of the process) finds its last estimate again when it is restarted.
#pragma once

#include <mrpt/poses/CPose3D.h>

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>

namespace hmcl::localization {

struct ResumeState {
  int64_t utime = 0;                  // [µs] message time of the estimate
  mrpt::poses::CPose3D pose;          // estimate, torso in the map frame
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();  // x, y, z, roll, pitch, yaw
  mrpt::poses::CPose3D odometry;      // torso in the odometry frame at that update
  // The odometry drift learned so far (DriftLearner; identity and 0 m when none): a restarted
  // localizer goes on with it instead of learning it again. Optional in the file (older states).
  Eigen::Matrix3d drift_correction = Eigen::Matrix3d::Identity();
  double drift_metres = 0;            // [m] of motion it was learned from
};

// Writes `state` to `path` through a temporary file in the same directory and rename(2): a reader
// sees the previous state or this one, never a partial file. Returns an error message ("" = ok).
std::string writeResumeState(const std::string& path, const ResumeState& state);

// Reads a state written by writeResumeState. nullopt with `*why` empty when there is no file (a first
// start); nullopt with `*why` saying what is wrong for a file that is not a valid state (NaN, a
// covariance that is not positive definite, a truncated or foreign file).
std::optional<ResumeState> readResumeState(const std::string& path, std::string* why);

// The estimate at the first scan after a restart: the saved pose moved by the odometry increment
// from the saved update to `odometry_now` (the robot walked on while the localizer was down).
mrpt::poses::CPose3D resumedPose(const ResumeState& state, const mrpt::poses::CPose3D& odometry_now);

}  // namespace hmcl::localization
