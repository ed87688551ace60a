#include "hmcl/odometry/odometry_module.hpp"

#include "hmcl/core/message_checks.hpp"
#include "hmcl/core/stream_clock.hpp"
#include "hmcl/geometry/geometry.hpp"
#include "hmcl/kinematics/robot_config.hpp"
#include "hmcl/odometry/walking_odometry.hpp"

#include <hmcl/foot_contact_t.hpp>
#include <hmcl/ins_t.hpp>
#include <hmcl/joint_state_t.hpp>
#include <hmcl/odometry_t.hpp>

#include <cmath>
#include <optional>
#include <memory>

namespace hmcl::odometry {
namespace {

using hmcl::kinematics::RobotConfig;
using hmcl::kinematics::RobotModel;

class OdometryModule : public hmcl::Module {
 public:
  OdometryModule(const hmcl::ModuleContext& ctx, const RobotModel* preloaded)
      : bus_(ctx.bus),
        out_channel_(ctx.channels.odometry),
        joint_state_channel_(ctx.channels.joint_state),
        robot_(RobotConfig::fromConfig(ctx.config)),
        model_(preloaded ? *preloaded : robot_.loadModel()),
        config_(OdometryConfig::fromConfig(ctx.config)) {
    odometry_.emplace(model_, robot_, config_);
    if (!robot_.imu_frame.empty()) {
      const auto imu_chain = model_.chain(robot_.torso_link, robot_.imu_frame);
      if (!imu_chain.jointNames().empty()) {
        throw hmcl::kinematics::KinematicsError("robot.imu_frame '" + robot_.imu_frame + "' must be fixed to '" +
                                                robot_.torso_link + "' in '" + model_.source() + "'");
      }
      imu_in_torso_ = imu_chain.pose(nullptr).linear();
    }
    ctx.bus.subscribe<hmcl::joint_state_t>(ctx.channels.joint_state,
                                           [this](const hmcl::joint_state_t& m) { onJointState(m); });
    ctx.bus.subscribe<hmcl::ins_t>(ctx.channels.imu, [this](const hmcl::ins_t& m) { onImu(m); });
    ctx.bus.subscribe<hmcl::foot_contact_t>(ctx.channels.foot_contact, [this](const hmcl::foot_contact_t& m) {
      if (!std::isfinite(m.left_force) || !std::isfinite(m.right_force)) {
        bad_contact_.report("NaN/inf force at utime " + std::to_string(m.utime));
        return;
      }
      if (!timely(contact_clock_, m.utime, bad_contact_)) return;
      odometry_->addFootContact(m.utime, m.left_force, m.right_force, m.left_contact, m.right_contact);
    });
  }

  std::string summary() const override {
    const OdometryCounts& now = odometry_->counts();
    OdometryCounts c = earlier_counts_;
    c.unknown_joints += now.unknown_joints, c.missing_joints += now.missing_joints;
    c.non_finite += now.non_finite, c.time_backwards += now.time_backwards;
    return std::to_string(published_) + " odometry, " + std::to_string(step_count_) + " steps; joint states skipped: " +
           std::to_string(c.unknown_joints) + " unknown joints, " + std::to_string(c.missing_joints) +
           " missing joints, " + std::to_string(c.non_finite) + " NaN/inf, " + std::to_string(c.time_backwards) +
           " time backwards, " + std::to_string(time_jumps_.count()) + " time jumps; " + std::to_string(bad_imu_.count()) + " bad IMU, " + std::to_string(bad_contact_.count()) +
           " bad foot contact";
  }

  std::vector<Problem> runProblems(const std::string& source) const override {
    if (published_ > 0) return {};
    const auto& in = bus_.receivedCounts();
    if (!in.count(joint_state_channel_))
      return {{true, "no " + joint_state_channel_ + " in " + source +
                         " — the odometry needs the joint encoders (joint_state_t); give a sensor log such as "
                         "hmcl-sim's (hmcl-sim --world ... --path ... --out sensors.lcmlog)"}};
    return {{true, "0 odometry from " + std::to_string(in.at(joint_state_channel_)) + " " + joint_state_channel_ +
                       " messages: every one was skipped (see the counts above; do the joint names match the robot's "
                       "URDF?)"}};
  }

 private:
  void onImu(const hmcl::ins_t& m) {
    const Eigen::Quaterniond q(m.quat[0], m.quat[1], m.quat[2], m.quat[3]);
    if (!hmcl::nearUnitQuaternion(m.quat)) {
      bad_imu_.report("quaternion norm " + std::to_string(q.norm()) + " at utime " + std::to_string(m.utime));
      return;
    }
    if (!timely(imu_clock_, m.utime, bad_imu_)) return;
    // The IMU reports its own frame's attitude; the odometry wants the torso's.
    const Eigen::Vector2d rp = hmcl::geometry::torsoRollPitchFromImu(q, imu_in_torso_);
    odometry_->addImu(m.utime, rp.x(), rp.y());
  }

  // False (counted in `warning`) for a utime not after the stream's newest or an unconfirmed jump.
  static bool timely(hmcl::StreamClock& clock, int64_t utime, hmcl::RateLimitedWarning& warning) {
    switch (clock.check(utime)) {
      case hmcl::StreamClock::Verdict::Backwards:
        warning.report("utime " + std::to_string(utime) + " not after the previous sample");
        return false;
      case hmcl::StreamClock::Verdict::Jump:
        warning.report("utime " + std::to_string(utime) + " jumps more than 5 s from the stream");
        return false;
      default:
        return true;
    }
  }

  void onJointState(const hmcl::joint_state_t& m) {
    switch (joint_clock_.check(m.utime)) {
      case hmcl::StreamClock::Verdict::Jump:
        time_jumps_.report("utime " + std::to_string(m.utime) + " jumps more than 5 s from the stream");
        return;
      case hmcl::StreamClock::Verdict::NewTimeline: {  // the clock really changed (a restarted log): start over
        const OdometryCounts& c = odometry_->counts();
        earlier_counts_.unknown_joints += c.unknown_joints, earlier_counts_.missing_joints += c.missing_joints;
        earlier_counts_.non_finite += c.non_finite, earlier_counts_.time_backwards += c.time_backwards;
        odometry_.emplace(model_, robot_, config_);
        break;
      }
      default:  // WalkingOdometry counts a utime that is not after the previous one
        break;
    }
    q_.clear();
    for (int i = 0; i < m.num_joints; ++i) q_[m.joint_name[i]] = m.joint_position[i];
    const auto estimate = odometry_->addJointState(m.utime, q_);
    if (!estimate) return;
    hmcl::odometry_t out{};
    out.utime = estimate->utime;
    const Eigen::Vector3d p = estimate->torso_in_odom.translation();
    const Eigen::Quaterniond r(estimate->torso_in_odom.linear());
    for (int k = 0; k < 3; ++k) out.pos[k] = p[k];
    out.orientation[0] = r.w();
    out.orientation[1] = r.x();
    out.orientation[2] = r.y();
    out.orientation[3] = r.z();
    out.support = static_cast<int8_t>(estimate->support);
    out.torso_height = estimate->torso_height;
    out.step_count = estimate->step_count;
    step_count_ = estimate->step_count;
    bus_.publish(out_channel_, out);
    ++published_;
  }

  hmcl::Bus& bus_;
  std::string out_channel_, joint_state_channel_;
  RobotConfig robot_;
  RobotModel model_;
  OdometryConfig config_;
  std::optional<WalkingOdometry> odometry_;
  OdometryCounts earlier_counts_;  // of the odometry before a timeline change
  static constexpr int64_t kMaxJumpUs = 5000000;
  hmcl::StreamClock joint_clock_{kMaxJumpUs}, imu_clock_{kMaxJumpUs}, contact_clock_{kMaxJumpUs};
  hmcl::RateLimitedWarning time_jumps_{"joint_state skipped"};
  Eigen::Matrix3d imu_in_torso_ = Eigen::Matrix3d::Identity();
  hmcl::kinematics::JointPositions q_;
  hmcl::RateLimitedWarning bad_imu_{"IMU sample skipped"};
  hmcl::RateLimitedWarning bad_contact_{"foot contact sample skipped"};
  int64_t published_ = 0, step_count_ = 0;
};

}  // namespace

std::unique_ptr<hmcl::Module> makeOdometryModule(const hmcl::ModuleContext& ctx) {
  return std::make_unique<OdometryModule>(ctx, nullptr);
}

std::unique_ptr<hmcl::Module> makeOdometryModuleWithModel(const hmcl::ModuleContext& ctx, const kinematics::RobotModel& model) {
  return std::make_unique<OdometryModule>(ctx, &model);
}

}  // namespace hmcl::odometry
