#include "hmcl/localization/measurement_sync.hpp"

#include "hmcl/localization/pose_conversions.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hmcl::localization {
namespace {

// Bracketing samples of `series` around t: (before-or-equal, after-or-equal); nullopt if t is
// not covered yet.
template <class T>
std::optional<std::pair<typename std::map<int64_t, T>::const_iterator, typename std::map<int64_t, T>::const_iterator>>
bracket(const std::map<int64_t, T>& series, int64_t t) {
  auto after = series.lower_bound(t);
  if (after == series.end()) return std::nullopt;
  if (after->first == t || after == series.begin()) return std::make_pair(after, after);
  return std::make_pair(std::prev(after), after);
}

double fraction(int64_t t0, int64_t t1, int64_t t) {
  // long double: the differences of arbitrary int64 utimes may overflow int64.
  return t1 == t0 ? 0.0
                  : static_cast<double>((static_cast<long double>(t) - t0) / (static_cast<long double>(t1) - t0));
}

mrpt::poses::CPose3D interpolate(const mrpt::poses::CPose3D& a, const mrpt::poses::CPose3D& b, double s) {
  const Eigen::Quaterniond qa(a.getRotationMatrix().asEigen()), qb(b.getRotationMatrix().asEigen());
  const Eigen::Vector3d ta(a.x(), a.y(), a.z()), tb(b.x(), b.y(), b.z());
  return toPose(qa.slerp(s, qb).toRotationMatrix(), ta + s * (tb - ta));
}

bool finitePose(const mrpt::poses::CPose3D& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()) &&
         p.getRotationMatrix().asEigen().allFinite();
}

}  // namespace

MeasurementSync::MeasurementSync(bool use_joints, bool use_imu, double history_s)
    : use_joints_(use_joints),
      use_imu_(use_imu),
      history_us_(static_cast<int64_t>(history_s * 1e6)),
      odometry_clock_(history_us_),
      imu_clock_(history_us_),
      joints_clock_(history_us_) {}

template <class T>
bool MeasurementSync::admit(StreamClock& clock, int64_t utime, std::map<int64_t, T>& series) {
  switch (clock.check(utime)) {
    case StreamClock::Verdict::Accept:
      return true;
    case StreamClock::Verdict::Backwards:
      ++stats_.time_backwards;
      return false;
    case StreamClock::Verdict::Jump:
      ++stats_.time_jumps;
      return false;
    case StreamClock::Verdict::NewTimeline:
      ++stats_.timeline_changes;
      series.clear();
      pending_.clear();
      newest_us_ = utime;
      last_used_odometry_us_ = -1;
      return true;
  }
  return false;
}

int64_t MeasurementSync::oldestPending() const {
  int64_t oldest = std::numeric_limits<int64_t>::max();
  for (const auto& [sensor, scan] : pending_) oldest = std::min(oldest, scan.first);
  return oldest;
}

template <class T>
void MeasurementSync::prune(std::map<int64_t, T>& series) {
  // Keep at least one sample older than the pending scans so they can still be interpolated.
  const int64_t horizon = newest_us_ < std::numeric_limits<int64_t>::min() + history_us_ ? newest_us_
                                                                                          : newest_us_ - history_us_;
  const int64_t keep_from = std::min(horizon, pending_.empty() ? newest_us_ : oldestPending());
  while (series.size() > 2 && std::next(series.begin())->first <= keep_from) series.erase(series.begin());
}

bool MeasurementSync::addOdometry(int64_t utime, const mrpt::poses::CPose3D& pose, double torso_height) {
  if (!finitePose(pose) || !std::isfinite(torso_height)) {
    ++stats_.non_finite;
    return false;
  }
  if (!admit(odometry_clock_, utime, odometry_)) return false;
  newest_us_ = std::max(newest_us_, utime);
  odometry_[utime] = {pose, torso_height};
  prune(odometry_);
  return true;
}

bool MeasurementSync::addImu(int64_t utime, double roll, double pitch) {
  if (!std::isfinite(roll) || !std::isfinite(pitch)) {
    ++stats_.non_finite;
    return false;
  }
  if (!admit(imu_clock_, utime, imu_)) return false;
  newest_us_ = std::max(newest_us_, utime);
  imu_[utime] = Eigen::Vector2d(roll, pitch);
  prune(imu_);
  return true;
}

bool MeasurementSync::addJoints(int64_t utime, const std::vector<double>& positions) {
  for (double q : positions)
    if (!std::isfinite(q)) {
      ++stats_.non_finite;
      return false;
    }
  if (!admit(joints_clock_, utime, joints_)) return false;
  newest_us_ = std::max(newest_us_, utime);
  joints_[utime] = positions;
  prune(joints_);
  return true;
}

bool MeasurementSync::addScan(const std::string& sensor, int64_t utime, observation::Beams beams) {
  ++stats_.scans_in;
  if (!odometry_.empty() && utime < odometry_.begin()->first) {
    ++stats_.scans_before_odometry;
    return false;
  }
  // A scan far ahead of every other stream would wait forever and make every true scan "older".
  if (odometry_clock_.started() &&
      static_cast<long double>(utime) - static_cast<long double>(newest_us_) > static_cast<long double>(history_us_)) {
    ++stats_.scans_future;
    return false;
  }
  const auto pending = pending_.find(sensor);
  if (pending != pending_.end()) {
    ++stats_.scans_superseded;
    if (utime <= pending->second.first) return false;  // older than the one waiting: out of order, drop it
  }
  pending_[sensor] = std::make_pair(utime, std::move(beams));
  return true;
}

std::optional<SyncedScan> MeasurementSync::takeReady() {
  // Oldest first, so that scans of several sensors reach the filter in time order.
  std::vector<std::pair<int64_t, std::string>> order;
  for (const auto& [sensor, scan] : pending_) order.emplace_back(scan.first, sensor);
  std::sort(order.begin(), order.end());
  for (const auto& [t, sensor] : order) {
    if (!odometry_.empty() && t < odometry_.begin()->first) {
      ++stats_.scans_before_odometry;
      pending_.erase(sensor);
      continue;
    }
    const auto odo = bracket(odometry_, t);
    if (!odo) return std::nullopt;  // later scans are not complete either
    decltype(bracket(imu_, t)) imu;
    if (use_imu_ && !(imu = bracket(imu_, t))) return std::nullopt;
    decltype(bracket(joints_, t)) joints;
    if (use_joints_ && !(joints = bracket(joints_, t))) return std::nullopt;

    SyncedScan out;
    out.utime = t;
    out.sensor = sensor;
    out.beams = std::move(pending_[sensor].second);
    pending_.erase(sensor);
    const auto [o0, o1] = *odo;
    const double s = fraction(o0->first, o1->first, t);
    out.odometry = interpolate(o0->second.pose, o1->second.pose, s);
    out.torso_height = o0->second.torso_height + s * (o1->second.torso_height - o0->second.torso_height);
    last_used_odometry_us_ = o1->first;
    if (imu) {
      const auto [i0, i1] = *imu;
      out.roll_pitch = i0->second + fraction(i0->first, i1->first, t) * (i1->second - i0->second);
    }
    if (joints) {
      const auto [j0, j1] = *joints;
      const double sj = fraction(j0->first, j1->first, t);
      out.joints = j0->second;
      for (size_t k = 0; k < out.joints.size() && k < j1->second.size(); ++k)
        out.joints[k] += sj * (j1->second[k] - j0->second[k]);
    }
    return out;
  }
  return std::nullopt;
}

}  // namespace hmcl::localization
