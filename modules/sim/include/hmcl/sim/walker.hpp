// The walking robot: executes a footstep plan with torso sway and bob, leg joints from inverse
// kinematics, moving head joints, and foot slip. The walking controller aims every step at the
// planned footstep relative to where its support foot truly is, so the true path follows the plan
// while the steps the joints describe (what odometry integrates) differ from the true ones by the
// slip: odometry drifts, the ground truth does not wander off the plan.
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/kinematics/robot_config.hpp"
#include "hmcl/kinematics/robot_model.hpp"
#include "hmcl/sim/footsteps.hpp"
#include "hmcl/sim/leg_ik.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace hmcl::sim {

// Slip of the support foot on the ground during each single-support phase: a systematic part,
// linear in the commanded planar step d = (dx, dy, dyaw) of the torso in the support-foot frame,
// plus a Gaussian random part. Slip (x, y, yaw) = systematic · d + noise.
struct SlipParams {
  bool enabled = true;
  Eigen::Matrix3d systematic = (Eigen::Matrix3d() << -0.08, 0.0, 0.0,  //
                                0.02, -0.05, 0.0,                      //
                                3.0 * M_PI / 180.0, 0.0, -0.05)
                                   .finished();
  double translation_sigma = 0.0005;      // per step [m]
  double translation_sigma_per_m = 0.01;  // per metre of step [m/m]
  double yaw_sigma_deg = 0.05;            // per step [deg]
  double yaw_sigma_per_m_deg = 0.5;       // per metre of step [deg/m]
  double yaw_sigma_per_rad = 0.02;        // per radian turned [rad/rad]

  void read(const Config& slip);  // `slip:` section, all keys optional
};

// Head joints: yaw pans sinusoidally, pitch holds an offset plus an optional nod.
struct HeadMotion {
  std::string yaw_joint = "HeadYaw", pitch_joint = "HeadPitch";
  double yaw_amplitude_deg = 20.0, yaw_period_s = 8.0;
  double pitch_deg = 0.0, pitch_amplitude_deg = 0.0, pitch_period_s = 5.0;
  void read(const Config& head);
};

enum class SupportPhase { Double = 0, Left = 1, Right = 2 };

// The true robot at one instant (map frame).
struct RobotState {
  double time = 0;                    // since the start of the run [s]
  kinematics::JointPositions joints;  // true positions of the leg and head joints
  Eigen::Isometry3d torso = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d left_sole = Eigen::Isometry3d::Identity(), right_sole = Eigen::Isometry3d::Identity();
  SupportPhase support = SupportPhase::Double;
  double left_load = 0.5, right_load = 0.5;  // fraction of the body weight on each sole
  int step = -1;                             // index of the step in progress (-1 standing)
};

class Walker {
 public:
  // `ik_seed`: the leg IK's start (sim.ik_seed), see LegIk.
  Walker(const kinematics::RobotModel& model, const kinematics::RobotConfig& robot, FootstepPlan plan,
         const SlipParams& slip, const HeadMotion& head, uint64_t seed, const kinematics::JointPositions& ik_seed = {});

  double duration() const;
  // The state at time t; calls must have non-decreasing t.
  RobotState state(double t);

  const FootstepPlan& plan() const { return plan_; }
  // For each finished step: the true pose of the swing sole at touchdown, and the slip transform
  // (map frame) its support foot underwent during that step. Touchdown = slip · planned footstep.
  const std::vector<Eigen::Isometry3d>& touchdowns() const { return touchdowns_; }
  const std::vector<Eigen::Isometry3d>& slips() const { return slips_; }
  // Largest IK sole error seen [m].
  double maxIkError() const { return max_ik_error_; }

 private:
  struct Desired {
    Eigen::Isometry3d torso, swing;  // in the support sole frame
    SupportPhase support;
    double stance_load;    // fraction on the support foot
    double slip_fraction;  // progress of this step's slip in [0, 1]
  };
  void beginStep(int k);
  void endStep();
  Desired desired(double t) const;
  Eigen::Isometry3d slipAt(double fraction) const;
  void solve(const Desired& d, double t, RobotState& out);

  FootstepPlan plan_;
  SlipParams slip_params_;
  HeadMotion head_;
  LegIk ik_;
  std::mt19937_64 rng_;

  // Step bookkeeping (true world poses of the soles between steps).
  Eigen::Isometry3d feet_[2];
  int step_ = -1;  // current step, -1 before the first, steps.size() after the last
  Foot stance_ = Foot::Left;
  Eigen::Isometry3d stance_start_;                     // true stance sole pose when the step began
  Eigen::Isometry3d swing_start_rel_, swing_end_rel_;  // swing sole in the stance frame
  Eigen::Vector3d slip_ = Eigen::Vector3d::Zero();     // this step's slip (x, y, yaw) in the stance frame
  double previous_stance_load_ = 0.5;
  std::vector<Eigen::Isometry3d> touchdowns_, slips_;
  double max_ik_error_ = 0.0;
  std::string where_;
};

}  // namespace hmcl::sim
