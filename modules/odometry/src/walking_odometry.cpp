#include "hmcl/odometry/walking_odometry.hpp"

#include "hmcl/geometry/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hmcl::odometry {
namespace {

Eigen::Matrix3d rollPitchMatrix(double roll, double pitch) {
  return (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Drops samples older than `utime` except the newest one at or before it.
template <class Sample>
const Sample* latestAtOrBefore(std::deque<Sample>& samples, int64_t utime) {
  while (samples.size() >= 2 && samples[1].utime <= utime) samples.pop_front();
  if (samples.empty() || samples.front().utime > utime) return nullptr;
  return &samples.front();
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string text;
  for (const auto& n : names) text += (text.empty() ? "" : ", ") + n;
  return text;
}

}  // namespace

const char* supportName(Support support) {
  switch (support) {
    case Support::Double:
      return "double";
    case Support::Left:
      return "left";
    case Support::Right:
      return "right";
  }
  return "?";
}

OdometryConfig OdometryConfig::fromConfig(const hmcl::Config& config) {
  const hmcl::Config section = config.sectionOrEmpty("odometry");
  OdometryConfig c;
  const std::string source = section.getChoice("support_source", {"auto", "contact", "kinematics"}, "auto");
  c.support_source = source == "contact"      ? SupportSource::Contact
                     : source == "kinematics" ? SupportSource::Kinematics
                                              : SupportSource::Auto;
  const std::string rule = section.getChoice("contact.rule", {"load_share", "threshold", "flags"}, "load_share");
  c.contact_rule = rule == "threshold" ? ContactRule::Threshold
                   : rule == "flags"   ? ContactRule::Flags
                                       : ContactRule::LoadShare;
  const bool absolute = section.has("contact.on_force_n") || section.has("contact.off_force_n");
  const bool relative = section.has("contact.on_weight_fraction") || section.has("contact.off_weight_fraction");
  if (absolute && relative) {
    throw hmcl::ConfigError(config.file() +
                            ": odometry.contact: give either on/off_force_n or on/off_weight_fraction, not both");
  }
  if (absolute) {
    c.contact_on_force_n = section.getInRange("contact.on_force_n", 1e-6, 1e4);
    c.contact_off_force_n = section.getInRange("contact.off_force_n", 0.0, c.contact_on_force_n);
  } else {
    c.contact_on_weight_fraction =
        section.getInRange("contact.on_weight_fraction", 1e-6, 1.0, c.contact_on_weight_fraction);
    c.contact_off_weight_fraction = section.getInRange("contact.off_weight_fraction", 0.0,
                                                       c.contact_on_weight_fraction, c.contact_off_weight_fraction);
  }
  c.load_share_hysteresis = section.getInRange("contact.load_share_hysteresis", 0.0, 1.0, c.load_share_hysteresis);
  c.double_support_band_m = section.getInRange("kinematics.double_support_band_m", 0.0, 0.1, c.double_support_band_m);
  c.hysteresis_m = section.getInRange("kinematics.hysteresis_m", 0.0, 0.1, c.hysteresis_m);
  c.imu_max_age_s = section.getInRange("imu_max_age_s", 0.0, 10.0, c.imu_max_age_s);
  return c;
}

WalkingOdometry::WalkingOdometry(const kinematics::RobotModel& model, const kinematics::RobotConfig& robot,
                                 const OdometryConfig& config)
    : left_leg_((robot.requireSoles("walking odometry"), robot.check(model),
                 model.chain(robot.torso_link, robot.left_sole_link))),
      right_leg_(model.chain(robot.torso_link, robot.right_sole_link)),
      model_(model),
      config_(config) {
  const bool absolute = config_.contact_on_force_n > 0;
  const bool needs_weight = !absolute || config_.contact_rule == OdometryConfig::ContactRule::LoadShare;
  const double weight_n = needs_weight ? robot.massKg(model) * 9.80665 : 0.0;
  on_force_n_ = absolute ? config_.contact_on_force_n : config_.contact_on_weight_fraction * weight_n;
  off_force_n_ = absolute ? config_.contact_off_force_n : config_.contact_off_weight_fraction * weight_n;
  load_share_hysteresis_n_ = config_.load_share_hysteresis * weight_n;
  for (const auto* chain : {&left_leg_, &right_leg_}) {
    for (const auto& joint : chain->jointNames()) {
      if (std::find(leg_joints_.begin(), leg_joints_.end(), joint) == leg_joints_.end()) leg_joints_.push_back(joint);
    }
  }
  auto indices = [this](const kinematics::KinematicChain& chain) {
    std::vector<int> index;
    for (const auto& joint : chain.jointNames()) {
      index.push_back(static_cast<int>(std::find(leg_joints_.begin(), leg_joints_.end(), joint) - leg_joints_.begin()));
    }
    return index;
  };
  left_index_ = indices(left_leg_);
  right_index_ = indices(right_leg_);
  values_.resize(leg_joints_.size());
  left_q_.resize(left_index_.size());
  right_q_.resize(right_index_.size());
}

void WalkingOdometry::addImu(int64_t utime, double roll, double pitch) {
  if (!std::isfinite(roll) || !std::isfinite(pitch)) return;
  if (!attitudes_.empty() && utime < attitudes_.back().utime) return;  // out of order: keep the newer
  attitudes_.push_back({utime, roll, pitch});
  if (attitudes_.size() > 1000) attitudes_.pop_front();
}

void WalkingOdometry::addFootContact(int64_t utime, double left_force_n, double right_force_n) {
  if (config_.contact_rule == OdometryConfig::ContactRule::Flags) {
    throw std::invalid_argument("odometry contact rule 'flags' needs the contact flags (addFootContact with flags)");
  }
  addContact(utime, left_force_n, right_force_n, nullptr);
}

void WalkingOdometry::addFootContact(int64_t utime, double left_force_n, double right_force_n, bool left_flag,
                                     bool right_flag) {
  const bool flags[2] = {left_flag, right_flag};
  addContact(utime, left_force_n, right_force_n, flags);
}

void WalkingOdometry::addContact(int64_t utime, double left_force_n, double right_force_n, const bool* flags) {
  if (!contacts_.empty() && utime < contacts_.back().utime) return;
  if (config_.contact_rule == OdometryConfig::ContactRule::Flags) {
    left_contact_ = flags[0];
    right_contact_ = flags[1];
  } else {
    auto update = [this](bool& in_contact, double force) {
      if (!std::isfinite(force)) return;
      if (in_contact && force < off_force_n_) in_contact = false;
      if (!in_contact && force > on_force_n_) in_contact = true;
    };
    update(left_contact_, left_force_n);
    update(right_contact_, right_force_n);
    // Load share: the reference moves to the other sole once it carries clearly more, and only
    // onto a sole in contact.
    if (std::isfinite(left_force_n) && std::isfinite(right_force_n)) {
      const double more_on_left = left_force_n - right_force_n;
      if (!contact_seen_) {
        heavier_left_ = more_on_left >= 0;
      } else if (heavier_left_ && right_contact_ && more_on_left < -load_share_hysteresis_n_) {
        heavier_left_ = false;
      } else if (!heavier_left_ && left_contact_ && more_on_left > load_share_hysteresis_n_) {
        heavier_left_ = true;
      }
    }
  }
  contact_seen_ = true;
  contacts_.push_back({utime, left_contact_, right_contact_, heavier_left_});
  if (contacts_.size() > 1000) contacts_.pop_front();
}

bool WalkingOdometry::validate(int64_t utime, const kinematics::JointPositions& q) {
  std::vector<std::string> unknown, non_finite, missing;
  for (const auto& [name, value] : q) {
    if (!model_.hasJoint(name)) unknown.push_back(name);
    if (!std::isfinite(value)) non_finite.push_back(name);
  }
  for (size_t i = 0; i < leg_joints_.size(); ++i) {
    const auto it = q.find(leg_joints_[i]);
    if (it == q.end()) {
      missing.push_back(leg_joints_[i]);
    } else {
      values_[i] = it->second;
    }
  }
  const std::string at = " at utime " + std::to_string(utime);
  if (!unknown.empty()) {
    std::sort(unknown.begin(), unknown.end());
    ++counts_.unknown_joints;
    unknown_warning_.report(joinNames(unknown) + at);
    return false;
  }
  if (!missing.empty()) {
    ++counts_.missing_joints;
    missing_warning_.report(joinNames(missing) + at);
    return false;
  }
  if (!non_finite.empty()) {
    std::sort(non_finite.begin(), non_finite.end());
    ++counts_.non_finite;
    non_finite_warning_.report(joinNames(non_finite) + at);
    return false;
  }
  if (initialized_ && utime <= last_utime_) {
    ++counts_.time_backwards;
    time_warning_.report("utime " + std::to_string(utime) + " after " + std::to_string(last_utime_));
    return false;
  }
  return true;
}

std::optional<Eigen::Matrix3d> WalkingOdometry::gravityAttitude(int64_t utime) {
  const Attitude* a = latestAtOrBefore(attitudes_, utime);
  if (!a || static_cast<double>(utime - a->utime) * 1e-6 > config_.imu_max_age_s) return std::nullopt;
  return rollPitchMatrix(a->roll, a->pitch);
}

Support WalkingOdometry::supportFromContact(int64_t utime) {
  const ContactState* c = latestAtOrBefore(contacts_, utime);
  if (!c) return support_;
  if (c->left && c->right) return Support::Double;
  if (c->left) return Support::Left;
  if (c->right) return Support::Right;
  return support_;  // no foot on the ground (lifted, falling): keep what we had
}

Support WalkingOdometry::supportFromKinematics(double d) {
  // d = left sole height - right sole height, gravity-aligned.
  const double band = config_.double_support_band_m;
  const double leave = band + config_.hysteresis_m;
  const Support lower = d < 0 ? Support::Left : Support::Right;
  if (!initialized_) return std::abs(d) <= band ? Support::Double : lower;
  switch (support_) {
    case Support::Double:
      return std::abs(d) <= leave ? Support::Double : lower;
    case Support::Left:
      if (std::abs(d) <= band) return Support::Double;
      return d > leave ? Support::Right : Support::Left;
    case Support::Right:
      if (std::abs(d) <= band) return Support::Double;
      return d < -leave ? Support::Left : Support::Right;
  }
  return support_;
}

std::optional<OdometryEstimate> WalkingOdometry::addJointState(int64_t utime, const kinematics::JointPositions& q) {
  if (!validate(utime, q)) return std::nullopt;
  for (size_t i = 0; i < left_index_.size(); ++i) left_q_[i] = values_[left_index_[i]];
  for (size_t i = 0; i < right_index_.size(); ++i) right_q_[i] = values_[right_index_[i]];
  const Eigen::Isometry3d torso_to_left = left_leg_.pose(left_q_.data());
  const Eigen::Isometry3d torso_to_right = right_leg_.pose(right_q_.data());

  // Gravity attitude: the IMU when fresh, else the torso's attitude in odom (the first reference
  // sole is taken as level), else upright.
  const std::optional<Eigen::Matrix3d> imu_attitude = gravityAttitude(utime);
  Eigen::Matrix3d attitude = Eigen::Matrix3d::Identity();
  auto odomAttitude = [this] {
    const Eigen::Vector2d rp = geometry::rollPitch(torso_in_odom_.linear());
    return rollPitchMatrix(rp.x(), rp.y());
  };
  if (imu_attitude) {
    attitude = *imu_attitude;
  } else if (initialized_) {
    attitude = odomAttitude();
  }
  const double left_height = (attitude * torso_to_left.translation()).z();
  const double right_height = (attitude * torso_to_right.translation()).z();
  const double height_difference = left_height - right_height;

  const bool use_contact = config_.support_source == OdometryConfig::SupportSource::Contact ||
                           (config_.support_source == OdometryConfig::SupportSource::Auto && contact_seen_);
  Support support = use_contact ? supportFromContact(utime) : supportFromKinematics(height_difference);
  const bool load_share = use_contact && config_.contact_rule == OdometryConfig::ContactRule::LoadShare;
  const ContactState* contact = load_share ? latestAtOrBefore(contacts_, utime) : nullptr;

  if (!initialized_) {
    // The odom frame is the first reference sole's frame.
    reference_left_ = contact ? contact->heavier_left : support != Support::Right;  // in double support: the left sole
    reference_in_odom_ = Eigen::Isometry3d::Identity();
    initialized_ = true;
  } else if (load_share) {
    if (contact && contact->heavier_left != reference_left_) {
      // The other sole carries more now: it becomes the reference with the odom pose it had at
      // the previous sample, when the old reference was still the loaded one (no jump, and a
      // sole that lifts or rolls as it unloads never carries its motion into the odometry).
      reference_in_odom_ = other_previous_;
      reference_left_ = contact->heavier_left;
      ++step_count_;
    }
  } else {
    const bool new_left = support == Support::Left;
    if (support != Support::Double && new_left != reference_left_) {
      // The swing foot became the support foot: fix its odom pose from the double support before.
      reference_in_odom_ = other_candidate_ ? *other_candidate_ : other_previous_;
      reference_left_ = new_left;
      ++step_count_;
      other_candidate_.reset();
    }
  }
  support_ = support;

  const Eigen::Isometry3d& torso_to_reference = reference_left_ ? torso_to_left : torso_to_right;
  const Eigen::Isometry3d& torso_to_other = reference_left_ ? torso_to_right : torso_to_left;
  torso_in_odom_ = reference_in_odom_ * torso_to_reference.inverse();
  other_previous_ = torso_in_odom_ * torso_to_other;
  if (support == Support::Double) {
    // Both chains give the transform between the feet; keep the sample with the feet most level.
    const double quality = std::abs(height_difference);
    if (!other_candidate_ || use_contact || quality <= other_candidate_quality_) {
      other_candidate_ = other_previous_;
      other_candidate_quality_ = quality;
    }
  } else {
    other_candidate_.reset();
  }

  if (!imu_attitude) attitude = odomAttitude();
  const double torso_height = -(attitude * torso_to_reference.translation()).z();
  last_utime_ = utime;
  ++counts_.accepted;
  return OdometryEstimate{utime, torso_in_odom_, support, torso_height, step_count_};
}

}  // namespace hmcl::odometry
