#include "hmcl/sim/walker.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace hmcl::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;

double yawOf(const Eigen::Isometry3d& p) { return std::atan2(p.linear()(1, 0), p.linear()(0, 0)); }
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }
double smooth(double s) { return s * s * (3.0 - 2.0 * s); }

Eigen::Isometry3d rotZ(double yaw);
Eigen::Isometry3d flat(const Eigen::Isometry3d& pose) {
  Eigen::Isometry3d f = rotZ(yawOf(pose));
  f.translation() = pose.translation();
  return f;
}

Eigen::Isometry3d rotZ(double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}
}  // namespace

void SlipParams::read(const Config& slip) {
  enabled = slip.get<bool>("enabled", enabled);
  if (slip.has("systematic")) systematic = slip.getMatrix("systematic", 3, 3);
  translation_sigma = slip.getInRange<double>("translation_sigma", 0.0, 0.1, translation_sigma);
  translation_sigma_per_m = slip.getInRange<double>("translation_sigma_per_m", 0.0, 1.0, translation_sigma_per_m);
  yaw_sigma_deg = slip.getInRange<double>("yaw_sigma_deg", 0.0, 10.0, yaw_sigma_deg);
  yaw_sigma_per_m_deg = slip.getInRange<double>("yaw_sigma_per_m_deg", 0.0, 90.0, yaw_sigma_per_m_deg);
  yaw_sigma_per_rad = slip.getInRange<double>("yaw_sigma_per_rad", 0.0, 1.0, yaw_sigma_per_rad);
}

void HeadMotion::read(const Config& head) {
  yaw_joint = head.get<std::string>("yaw_joint", yaw_joint);
  pitch_joint = head.get<std::string>("pitch_joint", pitch_joint);
  yaw_amplitude_deg = head.getInRange<double>("yaw_amplitude_deg", 0.0, 120.0, yaw_amplitude_deg);
  yaw_period_s = head.getInRange<double>("yaw_period_s", 0.1, 1000.0, yaw_period_s);
  pitch_deg = head.getInRange<double>("pitch_deg", -40.0, 30.0, pitch_deg);
  pitch_amplitude_deg = head.getInRange<double>("pitch_amplitude_deg", 0.0, 30.0, pitch_amplitude_deg);
  pitch_period_s = head.getInRange<double>("pitch_period_s", 0.1, 1000.0, pitch_period_s);
}

Walker::Walker(const kinematics::RobotModel& model, const kinematics::RobotConfig& robot, FootstepPlan plan,
               const SlipParams& slip, const HeadMotion& head, uint64_t seed, const kinematics::JointPositions& ik_seed)
    : plan_(std::move(plan)),
      slip_params_(slip),
      head_(head),
      ik_(model, robot, ik_seed),
      rng_(seed * 0xD1B54A32D192ED03ULL + 5) {
  for (const std::string& joint : {head_.yaw_joint, head_.pitch_joint}) {
    if (!model.hasJoint(joint)) throw kinematics::KinematicsError(model.source() + ": no head joint '" + joint + "'");
  }
  feet_[0] = plan_.initial_left.pose();
  feet_[1] = plan_.initial_right.pose();
  beginStep(-1);
}

double Walker::duration() const {
  return 2.0 * plan_.gait.stand_time + static_cast<double>(plan_.steps.size()) * plan_.gait.step_duration;
}

void Walker::beginStep(int k) {
  step_ = k;
  const bool standing = k < 0 || k >= static_cast<int>(plan_.steps.size());
  const Foot swing = standing ? Foot::Right : plan_.steps[static_cast<size_t>(k)].foot;
  const Foot previous_stance = stance_;
  const bool previous_standing = step_ <= 0;
  stance_ = otherFoot(swing);
  stance_start_ = feet_[static_cast<int>(stance_)];
  swing_start_rel_ = stance_start_.inverse() * feet_[static_cast<int>(swing)];
  swing_end_rel_ = standing ? swing_start_rel_ : stance_start_.inverse() * plan_.steps[static_cast<size_t>(k)].pose();
  // Load on the new stance foot when the step begins: half when standing, all of it when it
  // was already the stance foot, none when it has just landed.
  previous_stance_load_ = previous_standing ? 0.5 : (previous_stance == stance_ ? 1.0 : 0.0);
  slip_.setZero();
  if (standing || !slip_params_.enabled) return;
  // Commanded torso motion over the step in the stance frame: between the foot midpoints.
  const Eigen::Vector3d c0 = 0.5 * swing_start_rel_.translation(), c1 = 0.5 * swing_end_rel_.translation();
  const double yaw0 = 0.5 * yawOf(swing_start_rel_), yaw1 = 0.5 * yawOf(swing_end_rel_);
  const Eigen::Vector2d delta = Eigen::Rotation2Dd(-yaw0) * Eigen::Vector2d(c1.x() - c0.x(), c1.y() - c0.y());
  const Eigen::Vector3d d(delta.x(), delta.y(), wrap(yaw1 - yaw0));
  const double length = delta.norm();
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double sigma_t = slip_params_.translation_sigma + slip_params_.translation_sigma_per_m * length;
  const double sigma_yaw = (slip_params_.yaw_sigma_deg + slip_params_.yaw_sigma_per_m_deg * length) * kDeg +
                           slip_params_.yaw_sigma_per_rad * std::abs(d.z());
  slip_ = slip_params_.systematic * d;
  slip_.x() += sigma_t * gauss(rng_);
  slip_.y() += sigma_t * gauss(rng_);
  slip_.z() += sigma_yaw * gauss(rng_);
}

Eigen::Isometry3d Walker::slipAt(double fraction) const {
  // The stance sole slides by (x, y) in its own heading and turns by yaw about its origin.
  const Eigen::Vector3d pivot = stance_start_.translation();
  const double heading = yawOf(stance_start_);
  const Eigen::Vector2d shift = Eigen::Rotation2Dd(heading) * Eigen::Vector2d(slip_.x(), slip_.y()) * fraction;
  Eigen::Isometry3d s = Eigen::Isometry3d::Identity();
  s.translation() = Eigen::Vector3d(shift.x(), shift.y(), 0.0) + pivot;
  s = s * rotZ(slip_.z() * fraction);
  s.translate(-pivot);
  return s;
}

void Walker::endStep() {
  const Eigen::Isometry3d slip = slipAt(1.0);
  const Eigen::Isometry3d stance_end = slip * stance_start_;
  const Foot swing = otherFoot(stance_);
  // Soles on the ground are flat: rebuilding their rotation from the yaw keeps the chain of
  // products (and the transpose-based inverses) exactly rigid from step to step.
  feet_[static_cast<int>(stance_)] = flat(stance_end);
  feet_[static_cast<int>(swing)] = flat(stance_end * swing_end_rel_);
  touchdowns_.push_back(feet_[static_cast<int>(swing)]);
  slips_.push_back(slip);
}

Walker::Desired Walker::desired(double t) const {
  const GaitParams& g = plan_.gait;
  const int n = static_cast<int>(plan_.steps.size());
  const bool standing = step_ < 0 || step_ >= n;
  double tau = 0.0;
  if (!standing) tau = std::clamp((t - g.stand_time - step_ * g.step_duration) / g.step_duration, 0.0, 1.0);

  Desired d;
  const double ds = g.double_support_fraction;
  Eigen::Vector3d swing_pos = swing_start_rel_.translation();
  double swing_yaw = yawOf(swing_start_rel_);
  d.slip_fraction = 0.0;
  if (standing) {
    d.support = SupportPhase::Double;
    d.stance_load = 0.5;
  } else if (tau < ds) {
    d.support = SupportPhase::Double;
    d.stance_load = previous_stance_load_ + (1.0 - previous_stance_load_) * tau / ds;
  } else {
    const double s = (tau - ds) / (1.0 - ds), w = smooth(s);
    const Eigen::Vector3d p0 = swing_start_rel_.translation(), p1 = swing_end_rel_.translation();
    swing_pos = p0 + (p1 - p0) * w;
    swing_pos.z() =
        p0.z() + (p1.z() - p0.z()) * w + (g.swing_height + 0.5 * std::abs(p1.z() - p0.z())) * std::sin(M_PI * s);
    swing_yaw = yawOf(swing_start_rel_) + wrap(yawOf(swing_end_rel_) - yawOf(swing_start_rel_)) * w;
    d.support = stance_ == Foot::Left ? SupportPhase::Left : SupportPhase::Right;
    d.stance_load = 1.0;
    d.slip_fraction = w;
  }
  d.swing = rotZ(swing_yaw);
  d.swing.translation() = swing_pos;

  // Torso: over the midpoint of the soles, moving linearly through the step, swaying towards the
  // stance foot and bobbing; constant lean, roll wobble with the sway.
  const Eigen::Vector3d c0 = 0.5 * swing_start_rel_.translation(), c1 = 0.5 * swing_end_rel_.translation();
  const double yaw0 = 0.5 * yawOf(swing_start_rel_), yaw1 = 0.5 * yawOf(swing_end_rel_);
  const Eigen::Vector3d c = c0 + (c1 - c0) * tau;
  const double yaw = yaw0 + wrap(yaw1 - yaw0) * tau;
  const Eigen::Vector3d lateral(-std::sin(yaw), std::cos(yaw), 0.0);
  const double side = (-c).dot(lateral) >= 0.0 ? 1.0 : -1.0;  // +1: stance foot on the left
  const double sway = std::sin(M_PI * tau);
  d.torso = Eigen::Isometry3d::Identity();
  d.torso.translation() =
      c + lateral * (g.sway * sway * side) + Eigen::Vector3d(0, 0, g.torso_height - g.bob * std::cos(2 * M_PI * tau));
  d.torso.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(g.torso_pitch_deg * kDeg, Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(-side * g.torso_roll_deg * kDeg * sway, Eigen::Vector3d::UnitX()))
                         .toRotationMatrix();
  return d;
}

RobotState Walker::state(double t) {
  const GaitParams& g = plan_.gait;
  const int n = static_cast<int>(plan_.steps.size());
  // Advance the step bookkeeping up to t.
  while (step_ < n) {
    const double next_start = g.stand_time + (step_ + 1) * g.step_duration;
    if (t < next_start - 1e-9) break;
    if (step_ >= 0) endStep();
    beginStep(step_ + 1);
  }

  const Desired d = desired(t);
  const bool left_stance = stance_ == Foot::Left;
  const Eigen::Isometry3d identity = Eigen::Isometry3d::Identity();
  const LegIk::Result r = ik_.solve(d.torso, left_stance ? identity : d.swing, left_stance ? d.swing : identity);
  max_ik_error_ = std::max(max_ik_error_, r.position_error);
  if (r.position_error > 1e-4 || r.rotation_error > 1e-3 || std::abs(r.torso_height_offset) > 0.03) {
    std::ostringstream msg;
    msg << "path '" << plan_.name << "': the legs cannot reach step " << step_ << " at t = " << t << " s (sole error "
        << r.position_error * 1000 << " mm, torso moved by " << r.torso_height_offset * 1000
        << " mm): change gait.torso_height or shorten the steps";
    throw std::runtime_error(msg.str());
  }

  RobotState s;
  s.time = t;
  s.step = step_ < n ? step_ : -1;
  s.support = d.support;
  const Eigen::Isometry3d stance_world = slipAt(d.slip_fraction) * stance_start_;
  const Eigen::Isometry3d left = ik_.leftSoleInTorso(), right = ik_.rightSoleInTorso();
  s.torso = stance_world * (left_stance ? left : right).inverse();
  s.left_sole = s.torso * left;
  s.right_sole = s.torso * right;
  s.left_load = left_stance ? d.stance_load : 1.0 - d.stance_load;
  s.right_load = 1.0 - s.left_load;
  for (size_t i = 0; i < ik_.jointNames().size(); ++i) s.joints[ik_.jointNames()[i]] = ik_.jointPositions()[i];
  s.joints[head_.yaw_joint] = head_.yaw_amplitude_deg * kDeg * std::sin(2 * M_PI * t / head_.yaw_period_s);
  s.joints[head_.pitch_joint] =
      (head_.pitch_deg + head_.pitch_amplitude_deg * std::sin(2 * M_PI * t / head_.pitch_period_s)) * kDeg;
  return s;
}

}  // namespace hmcl::sim
