#include "hmcl/localization/odometry_restart.hpp"

#include <algorithm>
#include <cmath>

namespace hmcl::localization {
namespace {

using mrpt::poses::CPose3D;

// Walking odometry moves millimetres between two messages (100 Hz); consecutive poses of a
// would-be new frame that are farther apart are noise, not a frame.
constexpr double kMaxMoveBetweenMessages = 0.5;  // [m]
// The velocity that bridges a gap is the mean over this much of the old frame's last messages.
constexpr int64_t kVelocityWindowUs = 1'000'000;
constexpr int64_t kMinVelocityWindowUs = 200'000;
// Longer gaps are bridged for this long only: the robot may have stopped, and the observations
// have to find the rest (an extrapolation over minutes would walk through walls).
constexpr int64_t kMaxBridgeUs = 5'000'000;

}  // namespace

OdometryRestarts::OdometryRestarts(int confirm, int64_t max_jump_us)
    : confirm_(std::max(1, confirm)), clock_(max_jump_us, confirm_) {}

std::vector<OdometryInput> OdometryRestarts::pass(OdometryInput message) {
  last_raw_ = message;
  message.pose = anchor_ + message.pose;
  recent_.push_back(message);
  while (recent_.size() > 2 && recent_.front().utime < message.utime - kVelocityWindowUs) recent_.pop_front();
  return {message};
}

CPose3D OdometryRestarts::gapMotion(int64_t until_utime) const {
  if (recent_.size() < 2) return CPose3D();
  const OdometryInput &from = recent_.front(), &to = recent_.back();
  const int64_t window = to.utime - from.utime;
  if (window < kMinVelocityWindowUs) return CPose3D();
  const CPose3D walked = to.pose - from.pose;  // from⁻¹ ⊕ to: the planar velocity in the torso frame
  const double s = static_cast<double>(std::min(until_utime - to.utime, kMaxBridgeUs)) / static_cast<double>(window);
  return CPose3D(walked.x() * s, walked.y() * s, 0, walked.yaw() * s, 0, 0);
}

std::vector<OdometryInput> OdometryRestarts::add(const OdometryInput& message) {
  just_restarted_.reset();
  const StreamClock::Verdict verdict = clock_.check(message.utime);
  if (!last_raw_) return pass(message);
  if (verdict == StreamClock::Verdict::Backwards || verdict == StreamClock::Verdict::Jump) {
    // Out of order or an unconfirmed time jump: passed on for MeasurementSync to drop and count;
    // neither can start or end a frame.
    OdometryInput out = message;
    out.pose = anchor_ + message.pose;
    return {out};
  }
  if (verdict == StreamClock::Verdict::NewTimeline && message.utime < last_raw_->utime) {
    // A log played again from its start: the recorded frame, followed as it is.
    candidate_.clear();
    recent_.clear();
    anchor_ = CPose3D();
    return pass(message);
  }
  // Time went forwards (a confirmed forward jump too: a restart after a long gap).

  if (message.step_count >= last_raw_->step_count) {
    // The frame goes on: a would-be new frame that it outlived was noise.
    dropped_ += static_cast<int64_t>(candidate_.size());
    candidate_.clear();
    return pass(message);
  }

  // step_count went backwards while time went forwards: a new hmcl-odometry, or a stray packet.
  if (!candidate_.empty()) {
    const OdometryInput& prev = candidate_.back();
    const CPose3D step = message.pose - prev.pose;
    if (message.utime <= prev.utime || message.step_count < prev.step_count ||
        std::hypot(step.x(), step.y()) > kMaxMoveBetweenMessages) {
      dropped_ += static_cast<int64_t>(candidate_.size());
      candidate_.clear();
    }
  }
  candidate_.push_back(message);
  if (static_cast<int>(candidate_.size()) < confirm_) return {};

  // Confirmed: the first message of the new frame is where the old frame's last pose, moved on by
  // the velocity before the gap, has got to.
  const OdometryInput& first = candidate_.front();
  OdometryRestart restart;
  restart.utime = first.utime;
  restart.step_count_before = last_raw_->step_count;
  restart.step_count_after = first.step_count;
  restart.gap_s = static_cast<double>(first.utime - last_raw_->utime) * 1e-6;
  restart.bridged = gapMotion(first.utime);
  const CPose3D followed_last = anchor_ + last_raw_->pose;
  anchor_ = (followed_last + restart.bridged) + (CPose3D() - first.pose);
  ++restarts_;
  just_restarted_ = restart;
  std::vector<OdometryInput> held;
  held.swap(candidate_);
  std::vector<OdometryInput> out;
  for (const OdometryInput& m : held) out.push_back(pass(m).front());
  return out;
}

CPose3D OdometryRestarts::toCurrentFrame(const CPose3D& followed) const { return followed - anchor_; }

}  // namespace hmcl::localization
