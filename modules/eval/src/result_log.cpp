#include "hmcl/eval/result_log.hpp"

#include "hmcl/core/diagnostics.hpp"
#include "hmcl/core/lcm_log.hpp"
#include "hmcl/core/message_checks.hpp"

#include <hmcl/odometry_t.hpp>
#include <hmcl/particle_cloud_t.hpp>
#include <hmcl/pose_cov_t.hpp>
#include <hmcl/pose_t.hpp>

#include <cmath>
#include <iostream>
#include <memory>

namespace hmcl::eval {
namespace {

StampedPose stamped(int64_t utime, const double pos[3], const double quat_wxyz[4]) {
  StampedPose p;
  p.utime = utime;
  p.position = Eigen::Vector3d(pos[0], pos[1], pos[2]);
  p.orientation = Eigen::Quaterniond(quat_wxyz[0], quat_wxyz[1], quat_wxyz[2], quat_wxyz[3]);
  return p;
}

}  // namespace

ResultLog readResultLog(const std::string& path, const hmcl::Channels& ch, bool show_progress) {
  ResultLog log;
  hmcl::LogReader reader(path);
  std::unique_ptr<hmcl::Progress> progress;
  if (show_progress) progress = std::make_unique<hmcl::Progress>("hmcl-eval reading " + path, double(reader.size()));
  int64_t events = 0;
  // A pose with NaN/inf or a zero quaternion would make the whole trajectory unusable: skip it.
  auto addPose = [&](std::vector<StampedPose>& to, int64_t utime, const double pos[3], const double q[4],
                     const std::string& channel) {
    if (!hmcl::allFinite(pos, 3) || !hmcl::allFinite(q, 4) || q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] < 1e-12) {
      ++log.invalid[channel];
      return false;
    }
    to.push_back(stamped(utime, pos, q));
    return true;
  };
  auto decode = [&](auto& msg, const lcm::LogEvent& e) {
    if (hmcl::decodeChecked(msg, e.data, static_cast<int>(e.datalen))) return true;
    ++log.decode_errors[e.channel];
    return false;
  };
  while (const lcm::LogEvent* e = reader.next()) {
    ++log.events_per_channel[e->channel];
    if (e->channel == ch.pose_estimate) {
      hmcl::pose_cov_t m;
      if (decode(m, *e) && addPose(log.estimates, m.utime, m.pos, m.orientation, e->channel)) {
        Covariance6& c = log.annotations.covariance[m.utime];
        for (int r = 0; r < 6; ++r)
          for (int k = 0; k < 6; ++k) c(r, k) = m.covariance[r][k];
      }
    } else if (e->channel == ch.ground_truth) {
      hmcl::pose_t m;
      if (decode(m, *e)) addPose(log.truth, m.utime, m.pos, m.orientation, e->channel);
    } else if (e->channel == ch.odometry) {
      hmcl::odometry_t m;
      if (decode(m, *e) && addPose(log.odometry, m.utime, m.pos, m.orientation, e->channel))
        log.torso_heights.push_back(m.torso_height);
    } else if (e->channel == ch.particles) {
      hmcl::particle_cloud_t m;
      if (decode(m, *e)) {
        ParticleSnapshot s;
        s.utime = m.utime;
        for (int i = 0; i < m.num_particles; ++i) {
          s.positions.emplace_back(m.pos[i][0], m.pos[i][1], m.pos[i][2]);
          const auto& q = m.orientation[i];
          s.yaws.push_back(std::atan2(2.f * (q[0] * q[3] + q[1] * q[2]), 1.f - 2.f * (q[2] * q[2] + q[3] * q[3])));
          s.log_weights.push_back(m.log_weight[i]);
        }
        log.particles.push_back(std::move(s));
      }
    } else if (e->channel == ch.localization_status) {
      hmcl::localization_status_t m;
      if (decode(m, *e)) log.status.push_back(m);
    }
    if (progress && ++events % 2000 == 0) progress->update(double(reader.position()));
  }
  if (progress) progress->finish();
  for (const auto& [channel, count] : log.decode_errors)
    std::cerr << "warning: " << path << ": " << count << " undecodable events on " << channel << "\n";
  for (const auto& [channel, count] : log.invalid)
    std::cerr << "warning: " << path << ": " << count << " poses with NaN/inf or a zero quaternion skipped on " << channel
              << "\n";
  return log;
}

}  // namespace hmcl::eval
