// hmcl-odometry restarted (crashed and relaunched by hmcl-launch, or restarted by hand) starts a
// new odometry frame: its first pose is the identity at the support foot and its step_count starts
// again from 0. Fed on as it is, the change of frame would reach the filter as one enormous step.
// OdometryRestarts tells a restart from the message contents (step_count going backwards while the
// message time goes forwards, confirmed by consecutive messages) and maps every later pose into the
// frame the filter has been following (re-anchoring), bridging the gap by the walking velocity seen
// before it.
#pragma once

#include "hmcl/core/stream_clock.hpp"

#include <mrpt/poses/CPose3D.h>

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

namespace hmcl::localization {

struct OdometryInput {
  int64_t utime = 0;            // [µs]
  mrpt::poses::CPose3D pose;    // torso in the odometry frame
  double torso_height = 0;      // [m]
  int64_t step_count = 0;       // support-foot changes since hmcl-odometry started
};

struct OdometryRestart {
  int64_t utime = 0;              // [µs] first message of the new frame
  int64_t step_count_before = 0;  // of the last message of the old frame
  int64_t step_count_after = 0;   // of the first message of the new frame
  double gap_s = 0;               // message time between the two [s]
  mrpt::poses::CPose3D bridged;   // motion assumed over the gap (torso frame)
};

class OdometryRestarts {
 public:
  // `confirm`: consecutive messages of a new frame needed to believe it (one packet with a small
  // step_count is noise, not a restart). `max_jump_us`: time steps beyond it are only believed once
  // `confirm` messages continue from them (StreamClock, as MeasurementSync checks the stream).
  explicit OdometryRestarts(int confirm = 3, int64_t max_jump_us = 5'000'000);

  // One odometry message in; the messages to pass on, with their poses in the followed frame. Empty
  // while a restart is being confirmed; the held messages come out together once it is.
  std::vector<OdometryInput> add(const OdometryInput& message);

  // The followed frame's pose → the pose as the current hmcl-odometry reports it (for the state file:
  // a restarted hmcl-localize sees hmcl-odometry's frame, not this one's).
  mrpt::poses::CPose3D toCurrentFrame(const mrpt::poses::CPose3D& followed) const;

  int64_t restarts() const { return restarts_; }
  // Messages that claimed a new frame the old one then outlived (stray packets), dropped.
  int64_t dropped() const { return dropped_; }
  // Set by the add() that confirmed a restart, cleared by the next add().
  const std::optional<OdometryRestart>& justRestarted() const { return just_restarted_; }

 private:
  std::vector<OdometryInput> pass(OdometryInput message);  // in the current frame → followed frame
  mrpt::poses::CPose3D gapMotion(int64_t until_utime) const;

  int confirm_;
  mrpt::poses::CPose3D anchor_;            // current frame → followed frame
  std::optional<OdometryInput> last_raw_;  // last message passed on, as received
  std::deque<OdometryInput> recent_;       // passed on in the last second, followed frame (for the velocity)
  std::vector<OdometryInput> candidate_;   // messages of a new frame not yet confirmed
  StreamClock clock_;
  int64_t restarts_ = 0, dropped_ = 0;
  std::optional<OdometryRestart> just_restarted_;
};

}  // namespace hmcl::localization
