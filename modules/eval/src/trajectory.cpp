#include "hmcl/eval/trajectory.hpp"

#include "hmcl/geometry/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace hmcl::eval {

Eigen::Isometry3d StampedPose::isometry() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = orientation.toRotationMatrix();
  t.translation() = position;
  return t;
}

StampedPose StampedPose::fromIsometry(int64_t utime, const Eigen::Isometry3d& parent_from_body) {
  StampedPose p;
  p.utime = utime;
  p.position = parent_from_body.translation();
  p.orientation = Eigen::Quaterniond(parent_from_body.rotation()).normalized();
  return p;
}

Trajectory::Trajectory(std::vector<StampedPose> poses) {
  for (StampedPose& p : poses) {
    const double norm = p.orientation.norm();
    if (!p.position.allFinite() || !p.orientation.coeffs().allFinite() || norm < 1e-9) {
      std::ostringstream msg;
      msg << "pose at utime " << p.utime << " has a non-finite position or a zero/non-finite quaternion";
      throw EvalError(msg.str());
    }
    p.orientation.coeffs() /= norm;
  }
  std::stable_sort(poses.begin(), poses.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.utime < b.utime; });
  poses_.reserve(poses.size());
  for (const StampedPose& p : poses) {
    if (!poses_.empty() && poses_.back().utime == p.utime) {
      poses_.back() = p;  // the later message for the same time wins
      ++duplicates_dropped_;
    } else {
      poses_.push_back(p);
    }
  }
}

std::optional<StampedPose> Trajectory::interpolate(int64_t utime, int64_t max_gap_us) const {
  if (poses_.empty() || utime < poses_.front().utime || utime > poses_.back().utime) return std::nullopt;
  const auto after = std::lower_bound(poses_.begin(), poses_.end(), utime,
                                      [](const StampedPose& p, int64_t t) { return p.utime < t; });
  if (after->utime == utime) return *after;
  const StampedPose& b = *after;
  const StampedPose& a = *(after - 1);
  // 128-bit: utimes from a damaged log can be 2^63 apart (signed overflow, found by fuzzing).
  if (static_cast<__int128>(b.utime) - a.utime > max_gap_us) return std::nullopt;
  return StampedPose::fromIsometry(utime, geometry::interpolate(a.isometry(), b.isometry(),
                                                                  geometry::timeFraction(a.utime, b.utime, utime)));
}

Trajectory Trajectory::transformed(const Eigen::Isometry3d& transform) const {
  Trajectory out;
  out.poses_.reserve(poses_.size());
  for (const StampedPose& p : poses_)
    out.poses_.push_back(StampedPose::fromIsometry(p.utime, transform * p.isometry()));
  return out;
}

void writeTum(const std::string& path, const Trajectory& trajectory, const std::vector<std::string>& header) {
  std::FILE* file = std::fopen(path.c_str(), "w");
  if (!file) throw EvalError("cannot write TUM trajectory " + path);
  for (const std::string& line : header) std::fprintf(file, "# %s\n", line.c_str());
  for (const StampedPose& p : trajectory) {
    // Seconds from the integer utime, so the text holds the microseconds exactly.
    const int64_t magnitude = p.utime < 0 ? -p.utime : p.utime;
    const Eigen::Quaterniond& q = p.orientation;
    std::fprintf(file, "%s%lld.%06lld %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", p.utime < 0 ? "-" : "",
                 static_cast<long long>(magnitude / 1000000), static_cast<long long>(magnitude % 1000000),
                 p.position.x(), p.position.y(), p.position.z(), q.x(), q.y(), q.z(), q.w());
  }
  const bool ok = std::fflush(file) == 0 && !std::ferror(file);
  std::fclose(file);
  if (!ok) throw EvalError("error writing TUM trajectory " + path);
}

namespace {

// "1700000000.123456" -> 1700000000123456 without going through a double (exact).
bool parseSeconds(const std::string& text, int64_t& utime) {
  std::string s = text;
  bool negative = false;
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) {
    negative = s[0] == '-';
    s = s.substr(1);
  }
  const size_t dot = s.find('.');
  const std::string whole = s.substr(0, dot);
  std::string frac = dot == std::string::npos ? "" : s.substr(dot + 1);
  if (whole.empty() && frac.empty()) return false;
  if (whole.size() > 12) return false;  // beyond 10^12 s the microseconds overflow int64 (and std::stoll throws)
  for (char c : whole + frac)
    if (c < '0' || c > '9') return false;
  // Round to microseconds on the 7th decimal.
  const bool round_up = frac.size() > 6 && frac[6] >= '5';
  frac = (frac + "000000").substr(0, 6);
  utime = (whole.empty() ? 0 : std::stoll(whole)) * 1000000 + std::stoll(frac) + (round_up ? 1 : 0);
  if (negative) utime = -utime;
  return true;
}

}  // namespace

Trajectory readTum(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw EvalError("cannot open TUM trajectory " + path);
  std::vector<StampedPose> poses;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    std::string stamp;
    double v[7];
    fields >> stamp;
    for (double& x : v) fields >> x;
    std::string rest;
    StampedPose p;
    if (fields.fail() || (fields >> rest) || !parseSeconds(stamp, p.utime))
      throw EvalError(path + ":" + std::to_string(line_number) +
                      ": expected 'timestamp tx ty tz qx qy qz qw' (8 numbers), got '" + line + "'");
    p.position = Eigen::Vector3d(v[0], v[1], v[2]);
    p.orientation = Eigen::Quaterniond(v[6], v[3], v[4], v[5]);
    poses.push_back(p);
  }
  try {
    return Trajectory(std::move(poses));
  } catch (const EvalError& e) {
    throw EvalError(path + ": " + e.what());
  }
}

}  // namespace hmcl::eval
