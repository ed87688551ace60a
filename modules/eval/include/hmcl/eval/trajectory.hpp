// Time-stamped 6D trajectories: interpolation (linear position, slerp rotation), rigid
// transformation and TUM-format files.
#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hmcl::eval {

// Any problem with trajectory data or files; the message names the file or what is wrong.
class EvalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A pose of a body (here: the torso) in a parent frame at a time.
struct StampedPose {
  int64_t utime = 0;                                                // [us]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // body origin in the parent frame [m]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // rotation body -> parent, unit

  Eigen::Isometry3d isometry() const;
  static StampedPose fromIsometry(int64_t utime, const Eigen::Isometry3d& parent_from_body);
};

// Poses sorted by utime, one per utime.
class Trajectory {
 public:
  static constexpr int64_t kNoGapLimit = std::numeric_limits<int64_t>::max();

  Trajectory() = default;
  // Sorts by utime (stable) and keeps the last pose of equal utimes; normalizes quaternions.
  // Throws EvalError for non-finite values or a zero quaternion.
  explicit Trajectory(std::vector<StampedPose> poses);

  size_t size() const { return poses_.size(); }
  bool empty() const { return poses_.empty(); }
  const StampedPose& operator[](size_t i) const { return poses_[i]; }
  const StampedPose& front() const { return poses_.front(); }
  const StampedPose& back() const { return poses_.back(); }
  std::vector<StampedPose>::const_iterator begin() const { return poses_.begin(); }
  std::vector<StampedPose>::const_iterator end() const { return poses_.end(); }
  // Poses dropped by the constructor because another pose had the same utime.
  size_t duplicatesDropped() const { return duplicates_dropped_; }

  // The pose at `utime`: position linear and rotation slerped between the two samples around
  // it. nullopt outside [front, back] or when those samples are more than `max_gap_us` apart
  // (e.g. a motion-capture dropout).
  std::optional<StampedPose> interpolate(int64_t utime, int64_t max_gap_us = kNoGapLimit) const;

  // Every pose mapped by T: p -> T·p (e.g. T_map_odom to bring odometry into the map frame).
  Trajectory transformed(const Eigen::Isometry3d& transform) const;

 private:
  std::vector<StampedPose> poses_;
  size_t duplicates_dropped_ = 0;
};

// TUM RGB-D format, one pose per line: `timestamp tx ty tz qx qy qz qw` (timestamp in seconds,
// written with 6 decimals so utime round-trips exactly; positions and quaternions with 9).
// Lines starting with '#' are comments; `header` lines are written as such.
void writeTum(const std::string& path, const Trajectory& trajectory, const std::vector<std::string>& header = {});
// Throws EvalError naming the file and line for unreadable files or malformed lines.
Trajectory readTum(const std::string& path);

}  // namespace hmcl::eval
