// Reading a calibration log: ODOMETRY (or JOINT_STATE + IMU + FOOT_CONTACT through the walking
// odometry) and GROUND_TRUTH, as plain trajectories.
#pragma once

#include "hmcl/calibration/increments.hpp"
#include "hmcl/core/channels.hpp"
#include "hmcl/core/exit_codes.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace hmcl::calibration {

// A log the calibration cannot use; the message names the file and the channel (exit code 3).
class InputError : public hmcl::UnusableInputError {
 public:
  using hmcl::UnusableInputError::UnusableInputError;
};

struct LogInput {
  Trajectory odometry, truth;
  bool odometry_computed = false;  // from JOINT_STATE, the log had no ODOMETRY
  std::vector<std::string> notes;  // skipped samples, decode errors
};

// Throws InputError for a log without ground truth, or without odometry and joint states.
// `odometry_config` (robot + odometry sections) is loaded only when the log has no ODOMETRY.
LogInput readCalibrationLog(const std::string& path, const Channels& channels, const std::string& odometry_config);

}  // namespace hmcl::calibration
