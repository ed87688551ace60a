#include "hmcl/localization/resume_state.hpp"

#include "hmcl/localization/input_checks.hpp"
#include "hmcl/localization/pose_conversions.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace hmcl::localization {
namespace {

const char* const kHeader = "hmcl-localize resume state 1";

void putPose(std::ostream& out, const char* key, const mrpt::poses::CPose3D& pose) {
  double pos[3], quat[4];
  toArrays(pose, pos, quat);
  char line[256];
  std::snprintf(line, sizeof line, "%s %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", key, pos[0], pos[1], pos[2],
                quat[0], quat[1], quat[2], quat[3]);
  out << line;
}

// One number, all of `word` (strtod, so "nan" and "inf" are read and refused later as such).
bool parse(const std::string& word, double* value) {
  char* end = nullptr;
  *value = std::strtod(word.c_str(), &end);
  return !word.empty() && *end == '\0';
}
bool parse(const std::string& word, int64_t* value) {
  char* end = nullptr;
  errno = 0;
  *value = std::strtoll(word.c_str(), &end, 10);
  return !word.empty() && *end == '\0' && errno == 0;
}

// "key" followed by exactly `n` numbers on one line.
template <typename T>
bool getNumbers(std::istream& in, const std::string& key, T* values, int n) {
  std::string line, word;
  if (!std::getline(in, line)) return false;
  std::istringstream fields(line);
  if (!(fields >> word) || word != key) return false;
  for (int k = 0; k < n; ++k)
    if (!(fields >> word) || !parse(word, &values[k])) return false;
  return !(fields >> word);
}

}  // namespace

std::string writeResumeState(const std::string& path, const ResumeState& state) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    if (!out) return temporary + ": cannot write: " + std::strerror(errno);
    out << kHeader << "\n" << "utime " << state.utime << "\n";
    putPose(out, "pose", state.pose);
    putPose(out, "odometry", state.odometry);
    out << "covariance";
    char number[32];
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) {
        std::snprintf(number, sizeof number, " %.17g", state.covariance(r, c));
        out << number;
      }
    out << "\n";
    if (state.drift_metres > 0) {
      out << "drift";
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
          std::snprintf(number, sizeof number, " %.17g", state.drift_correction(r, c));
          out << number;
        }
      std::snprintf(number, sizeof number, " %.17g", state.drift_metres);
      out << number << "\n";
    }
    out.close();
    if (!out) return temporary + ": write failed (disk full?)";
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0)
    return "cannot rename " + temporary + " to " + path + ": " + std::strerror(errno);
  return "";
}

std::optional<ResumeState> readResumeState(const std::string& path, std::string* why) {
  why->clear();
  std::ifstream in(path);
  if (!in) {
    if (errno != ENOENT) *why = path + ": cannot read: " + std::strerror(errno);
    return std::nullopt;
  }
  std::string header;
  std::getline(in, header);
  if (header != kHeader) {
    *why = path + ": not an hmcl-localize state file (first line '" + header.substr(0, 60) + "')";
    return std::nullopt;
  }
  int64_t utime = 0;
  double pose[7], odometry[7], covariance[6][6];
  if (!getNumbers(in, "utime", &utime, 1) || !getNumbers(in, "pose", pose, 7) ||
      !getNumbers(in, "odometry", odometry, 7) || !getNumbers(in, "covariance", &covariance[0][0], 36)) {
    *why = path + ": truncated or malformed (expected lines utime, pose, odometry, covariance)";
    return std::nullopt;
  }
  ResumeState state;
  const auto checked_pose = checkedPose(pose, pose + 3);
  const auto checked_odometry = checkedPose(odometry, odometry + 3);
  const auto checked_covariance = checkedCovariance(covariance);
  if (!checked_pose || !checked_odometry || !checked_covariance || utime < 0) {
    *why = path + ": NaN/inf, a negative utime, a non-unit quaternion or a covariance that is not positive definite";
    return std::nullopt;
  }
  // Optional last line: the learned drift (C row by row, then the metres it was learned from).
  std::string rest;
  if (std::getline(in, rest) && !rest.empty()) {
    std::istringstream line(rest);
    double drift[10];
    if (!getNumbers(line, "drift", drift, 10)) {
      *why = path + ": malformed drift line (expected 'drift' and 10 numbers)";
      return std::nullopt;
    }
    for (int k = 0; k < 10; ++k)
      if (!std::isfinite(drift[k])) {
        *why = path + ": NaN/inf in the drift line";
        return std::nullopt;
      }
    if (drift[9] < 0) {
      *why = path + ": negative metres in the drift line";
      return std::nullopt;
    }
    for (int k = 0; k < 9; ++k) state.drift_correction(k / 3, k % 3) = drift[k];
    state.drift_metres = drift[9];
  }
  state.utime = utime;
  state.pose = *checked_pose;
  state.odometry = *checked_odometry;
  state.covariance = *checked_covariance;
  return state;
}

mrpt::poses::CPose3D resumedPose(const ResumeState& state, const mrpt::poses::CPose3D& odometry_now) {
  return state.pose + (odometry_now - state.odometry);  // pose ⊕ (saved⁻¹ ⊕ now)
}

}  // namespace hmcl::localization
