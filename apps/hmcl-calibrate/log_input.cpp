#include "log_input.hpp"

#include "hmcl/core/config.hpp"
#include "hmcl/core/diagnostics.hpp"
#include "hmcl/core/lcm_log.hpp"
#include "hmcl/geometry/geometry.hpp"
#include "hmcl/kinematics/robot_config.hpp"
#include "hmcl/odometry/walking_odometry.hpp"

#include <hmcl/foot_contact_t.hpp>
#include <hmcl/ins_t.hpp>
#include <hmcl/joint_state_t.hpp>
#include <hmcl/odometry_t.hpp>
#include <hmcl/pose_t.hpp>

#include <Eigen/Geometry>

#include <cmath>

namespace hmcl::calibration {

namespace {

// Appends a sample unless its pose is not finite, its quaternion far from unit, or its time not
// after the previous one; counts the rejects.
class TrajectoryBuilder {
 public:
  void add(Trajectory& out, int64_t utime, const double pos[3], const double quat_wxyz[4], int64_t step_count) {
    const Eigen::Quaterniond q(quat_wxyz[0], quat_wxyz[1], quat_wxyz[2], quat_wxyz[3]);
    const Eigen::Vector3d t(pos[0], pos[1], pos[2]);
    if (!t.allFinite() || !std::isfinite(q.norm()) || std::abs(q.norm() - 1.0) > 0.1) {
      ++invalid;
      return;
    }
    if (!out.empty() && utime <= out.back().utime) {
      ++backwards;
      return;
    }
    out.push_back({utime, geometry::toPose(q, t), step_count});
  }
  int64_t invalid = 0, backwards = 0;
};

// The walking odometry over the log's joint states, as hmcl-odometry computes it.
Trajectory computeOdometry(const std::string& path, const Channels& channels, const std::string& odometry_config,
                           std::vector<std::string>& notes) {
  const Config config = Config::load(odometry_config);
  const auto robot = kinematics::RobotConfig::fromConfig(config);
  const auto model = robot.loadModel();
  odometry::WalkingOdometry walking(model, robot, odometry::OdometryConfig::fromConfig(config));
  Eigen::Matrix3d imu_in_torso = Eigen::Matrix3d::Identity();
  if (!robot.imu_frame.empty()) imu_in_torso = model.chain(robot.torso_link, robot.imu_frame).pose(nullptr).linear();

  Trajectory odometry;
  LogReader reader(path);
  kinematics::JointPositions q;
  int64_t rejected = 0;
  while (const lcm::LogEvent* event = reader.next()) {
    const int size = static_cast<int>(event->datalen);
    if (event->channel == channels.joint_state) {
      joint_state_t m;
      if (m.decode(event->data, 0, size) < 0) continue;
      q.clear();
      for (int i = 0; i < m.num_joints; ++i) q[m.joint_name[i]] = m.joint_position[i];
      const auto estimate = walking.addJointState(m.utime, q);
      if (!estimate) {
        ++rejected;
        continue;
      }
      const Eigen::Quaterniond r(estimate->torso_in_odom.linear());
      odometry.push_back({estimate->utime, geometry::toPose(r, estimate->torso_in_odom.translation()), estimate->step_count});
    } else if (event->channel == channels.imu) {
      ins_t m;
      if (m.decode(event->data, 0, size) < 0) continue;
      const Eigen::Quaterniond qi(m.quat[0], m.quat[1], m.quat[2], m.quat[3]);
      if (!std::isfinite(qi.norm()) || std::abs(qi.norm() - 1.0) > 0.1) continue;
      const Eigen::Vector2d rp = geometry::torsoRollPitchFromImu(qi, imu_in_torso);
      walking.addImu(m.utime, rp.x(), rp.y());
    } else if (event->channel == channels.foot_contact) {
      foot_contact_t m;
      if (m.decode(event->data, 0, size) < 0) continue;
      walking.addFootContact(m.utime, m.left_force, m.right_force);
    }
  }
  notes.push_back(path + ": no " + channels.odometry + "; odometry computed from " + channels.joint_state + " with " +
                  odometry_config + (rejected ? " (" + std::to_string(rejected) + " joint states rejected)" : ""));
  return odometry;
}

}  // namespace

LogInput readCalibrationLog(const std::string& path, const Channels& channels, const std::string& odometry_config) {
  LogInput input;
  TrajectoryBuilder odometry_builder, truth_builder;
  int64_t joint_states = 0, decode_errors = 0;
  {
    LogReader reader(path);
    Progress progress("reading " + path, static_cast<double>(reader.size()));
    int64_t events = 0;
    while (const lcm::LogEvent* event = reader.next()) {
      if (++events % 2000 == 0) progress.update(static_cast<double>(reader.position()));
      const int size = static_cast<int>(event->datalen);
      if (event->channel == channels.odometry) {
        odometry_t m;
        if (m.decode(event->data, 0, size) < 0) {
          ++decode_errors;
          continue;
        }
        odometry_builder.add(input.odometry, m.utime, m.pos, m.orientation, m.step_count);
      } else if (event->channel == channels.ground_truth) {
        pose_t m;
        if (m.decode(event->data, 0, size) < 0) {
          ++decode_errors;
          continue;
        }
        truth_builder.add(input.truth, m.utime, m.pos, m.orientation, 0);
      } else if (event->channel == channels.joint_state) {
        ++joint_states;
      }
    }
    progress.finish();
  }
  if (input.truth.empty())
    throw InputError(path + ": no " + channels.ground_truth +
                     " (pose_t) messages: calibration needs ground truth (motion capture, scan matching or "
                     "visual odometry) on that channel");
  if (input.odometry.empty()) {
    if (joint_states == 0)
      throw InputError(path + ": no " + channels.odometry + " (odometry_t) and no " + channels.joint_state +
                       " (joint_state_t) to compute it from");
    input.odometry = computeOdometry(path, channels, odometry_config, input.notes);
    input.odometry_computed = true;
    if (input.odometry.empty())
      throw InputError(path + ": the walking odometry accepted none of the " + std::to_string(joint_states) + " " +
                       channels.joint_state + " messages (see the warnings above)");
  }
  if (decode_errors)
    input.notes.push_back(path + ": " + std::to_string(decode_errors) + " undecodable messages skipped");
  const auto note = [&](const TrajectoryBuilder& b, const std::string& channel) {
    if (b.invalid)
      input.notes.push_back(path + ": " + std::to_string(b.invalid) + " " + channel +
                            " samples with a non-finite pose or non-unit quaternion skipped");
    if (b.backwards)
      input.notes.push_back(path + ": " + std::to_string(b.backwards) + " " + channel +
                            " samples not after the previous one skipped");
  };
  note(odometry_builder, channels.odometry);
  note(truth_builder, channels.ground_truth);
  return input;
}

}  // namespace hmcl::calibration
