// Aligns scans (of any number of sensors, each on its own) with odometry, IMU and joint angles by
// message time. A scan is complete once
// odometry (and joints/IMU where they are used) at or after its utime have arrived; the values at
// the scan's utime are interpolated. So live traffic arriving in any order and a batch replay
// assemble the same measurements.
#pragma once

#include "hmcl/core/stream_clock.hpp"
#include "hmcl/observation/observation.hpp"

#include <mrpt/poses/CPose3D.h>

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hmcl::localization {

struct SyncedScan {
  int64_t utime = 0;
  std::string sensor;                         // which sensor's scan
  observation::Beams beams;
  mrpt::poses::CPose3D odometry;              // torso in odom at utime
  double torso_height = 0;                    // [m]
  std::optional<Eigen::Vector2d> roll_pitch;  // [rad], when an IMU is used
  std::vector<double> joints;                 // joint positions at utime (as added; may be empty)
};

struct SyncStats {
  int64_t scans_in = 0;
  int64_t scans_superseded = 0;     // a newer scan of its sensor arrived before this one could be completed
  int64_t scans_before_odometry = 0;  // older than the first odometry: can never be completed
  int64_t scans_future = 0;         // more than the history ahead of every other stream: dropped
  // Samples dropped, per reason (all streams): NaN/inf values, a utime not after the stream's newest
  // (duplicate or out of order), a utime jump beyond the history not (yet) confirmed by the samples after it.
  int64_t non_finite = 0;
  int64_t time_backwards = 0;
  int64_t time_jumps = 0;
  int64_t timeline_changes = 0;     // confirmed jumps: the stream's clock really changed (log restart)
  int64_t rejected() const { return scans_future + non_finite + time_backwards + time_jumps; }
};

class MeasurementSync {
 public:
  // `use_joints` / `use_imu`: wait for those streams too.
  MeasurementSync(bool use_joints, bool use_imu, double history_s = 5.0);

  // Each returns false when the sample is dropped (counted in stats(), by reason).
  bool addOdometry(int64_t utime, const mrpt::poses::CPose3D& torso_in_odom, double torso_height);
  bool addImu(int64_t utime, double roll, double pitch);
  bool addJoints(int64_t utime, const std::vector<double>& positions);
  bool addScan(const std::string& sensor, int64_t utime, observation::Beams beams);

  // The oldest pending scan with its interpolated companions, once complete.
  std::optional<SyncedScan> takeReady();
  const SyncStats& stats() const { return stats_; }

 private:
  struct OdometrySample {
    mrpt::poses::CPose3D pose;
    double torso_height;
  };
  template <class T>
  void prune(std::map<int64_t, T>& series);
  // The clock's verdict on `utime`, counted; clears `series` when the stream starts a new timeline.
  template <class T>
  bool admit(StreamClock& clock, int64_t utime, std::map<int64_t, T>& series);

  bool use_joints_, use_imu_;
  int64_t history_us_;
  int64_t newest_us_ = 0;
  int64_t last_used_odometry_us_ = -1;
  std::map<int64_t, OdometrySample> odometry_;
  std::map<int64_t, Eigen::Vector2d> imu_;
  std::map<int64_t, std::vector<double>> joints_;
  std::map<std::string, std::pair<int64_t, observation::Beams>> pending_;  // per sensor
  int64_t oldestPending() const;
  StreamClock odometry_clock_, imu_clock_, joints_clock_;
  SyncStats stats_;
};

}  // namespace hmcl::localization
