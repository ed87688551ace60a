// Kinematic walking odometry (Hornung, ch. 3.2): the support foot is fixed in the odom frame, the
// torso is forward kinematics over the support leg, and when the swing foot becomes the support
// foot its odom pose (taken while both feet were on the ground) becomes the new reference.
// No LCM in here: the hmcl-odometry app feeds it decoded samples.
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/core/diagnostics.hpp"
#include "hmcl/kinematics/robot_config.hpp"
#include "hmcl/kinematics/robot_model.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace hmcl::odometry {

enum class Support { Double = 0, Left = 1, Right = 2 };  // values equal odometry_t's constants

const char* supportName(Support support);

struct OdometryEstimate {
  int64_t utime;                    // of the joint state it was computed from [us]
  Eigen::Isometry3d torso_in_odom;  // torso frame -> odom frame
  Support support;                  // feet on the ground now
  double torso_height;              // torso origin above the support sole, along gravity [m]
  int64_t step_count;               // reference-foot changes since start
};

struct OdometryConfig {
  enum class SupportSource { Auto, Contact, Kinematics };
  // Auto: foot contacts once any have arrived, kinematics before that.
  SupportSource support_source = SupportSource::Auto;
  // How foot contacts decide (docs/odometry.md, "Which rule fits"):
  //  LoadShare: the reference is the sole carrying more of the weight (switch once the other one
  //    carries hysteresis · weight more), taken over at the load crossover in double support;
  //  Threshold: force thresholds per sole, the reference changes when the other sole is the only one down;
  //  Flags: like Threshold but with the robot's own contact booleans (foot_contact_t *_contact).
  enum class ContactRule { LoadShare, Threshold, Flags };
  ContactRule contact_rule = ContactRule::LoadShare;
  // A sole is in contact above on, out of contact below off: fractions of the robot's weight
  // (robot mass × g) unless absolute thresholds are set (> 0, both).
  double contact_on_weight_fraction = 0.3;
  double contact_off_weight_fraction = 0.15;
  double contact_on_force_n = 0.0;
  double contact_off_force_n = 0.0;
  double load_share_hysteresis = 0.1;    // fraction of the weight
  double double_support_band_m = 0.002;  // kinematics: soles this close in height are both down
  double hysteresis_m = 0.001;           // kinematics: leave double support at band + hysteresis
  double imu_max_age_s = 0.1;            // older IMU attitude is not used

  // Reads section `odometry` of a config (all keys optional, defaults above; see odometry.yaml).
  static OdometryConfig fromConfig(const hmcl::Config& config);
};

// Samples rejected, by reason, and accepted.
struct OdometryCounts {
  int64_t accepted = 0;
  int64_t unknown_joints = 0;   // a name the URDF does not have
  int64_t missing_joints = 0;   // a leg joint absent
  int64_t non_finite = 0;       // NaN or inf position
  int64_t time_backwards = 0;   // utime not after the previous accepted sample
  int64_t rejected() const { return unknown_joints + missing_joints + non_finite + time_backwards; }
};

class WalkingOdometry {
 public:
  // Throws kinematics::KinematicsError when a configured link is not in the model.
  WalkingOdometry(const kinematics::RobotModel& model, const kinematics::RobotConfig& robot,
                  const OdometryConfig& config);

  // Gravity attitude of the torso (roll, pitch of the torso frame in a gravity-aligned frame) [rad].
  void addImu(int64_t utime, double roll, double pitch);
  // Total normal force under each sole [N]; contact follows with hysteresis. The Flags rule needs
  // the robot's own contact booleans too (std::invalid_argument from the forces-only overload).
  void addFootContact(int64_t utime, double left_force_n, double right_force_n);
  void addFootContact(int64_t utime, double left_force_n, double right_force_n, bool left_flag, bool right_flag);
  // Contact thresholds in use [N] (weight-relative ones resolved).
  double contactOnForce() const { return on_force_n_; }
  double contactOffForce() const { return off_force_n_; }
  // One joint sample -> the torso pose in odom (nullopt when the sample is rejected: unknown/missing joints, NaN,
  // time backwards; counted, with a rate-limited warning naming the joints).
  std::optional<OdometryEstimate> addJointState(int64_t utime, const kinematics::JointPositions& q);

  const OdometryCounts& counts() const { return counts_; }
  // Odom pose of the current reference (support) sole; identity before the first sample.
  const Eigen::Isometry3d& referenceSoleInOdom() const { return reference_in_odom_; }
  bool referenceIsLeft() const { return reference_left_; }

 private:
  struct Attitude {
    int64_t utime;
    double roll, pitch;
  };
  struct ContactState {
    int64_t utime;
    bool left, right;   // in contact
    bool heavier_left;  // load share with hysteresis: the left sole carries more
  };
  void addContact(int64_t utime, double left_force_n, double right_force_n, const bool* flags);
  bool validate(int64_t utime, const kinematics::JointPositions& q);
  std::optional<Eigen::Matrix3d> gravityAttitude(int64_t utime);
  Support supportFromContact(int64_t utime);
  Support supportFromKinematics(double height_difference);

  kinematics::KinematicChain left_leg_, right_leg_;  // torso -> sole
  std::vector<std::string> leg_joints_;              // union of both chains' joints
  std::vector<int> left_index_, right_index_;        // into leg_joints_
  kinematics::RobotModel model_;
  OdometryConfig config_;

  std::deque<Attitude> attitudes_;
  std::deque<ContactState> contacts_;
  bool left_contact_ = false, right_contact_ = false;  // hysteresis state of the newest force sample
  bool heavier_left_ = true;                           // load-share state of the newest force sample
  double on_force_n_ = 0, off_force_n_ = 0, load_share_hysteresis_n_ = 0;
  bool contact_seen_ = false;

  bool initialized_ = false;
  int64_t last_utime_ = 0;
  bool reference_left_ = true;
  Eigen::Isometry3d reference_in_odom_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d torso_in_odom_ = Eigen::Isometry3d::Identity();
  Support support_ = Support::Double;
  int64_t step_count_ = 0;
  // The other sole's odom pose from the best double-support sample since the last switch (feet most level).
  std::optional<Eigen::Isometry3d> other_candidate_;
  double other_candidate_quality_ = 0;
  Eigen::Isometry3d other_previous_ = Eigen::Isometry3d::Identity();  // the other sole at the previous sample

  OdometryCounts counts_;
  RateLimitedWarning unknown_warning_{"joint_state skipped: unknown joints"};
  RateLimitedWarning missing_warning_{"joint_state skipped: missing joints"};
  RateLimitedWarning non_finite_warning_{"joint_state skipped: NaN/inf positions"};
  RateLimitedWarning time_warning_{"joint_state skipped: time not after the previous sample"};
  std::vector<double> values_, left_q_, right_q_;
};

}  // namespace hmcl::odometry
