// Online estimate of the odometry's systematic drift while tracking.
//
// A drift matrix M calibrated offline (hmcl-calibrate) removes the odometry's systematic error; an
// uncalibrated robot, or one whose drift changed (floor, gait, load), predicts every step a little
// wrong in the same way. The observation corrects each step, but a filter whose motion model is
// biased settles behind the truth: the corrections stop once the likelihood's pull balances the
// prediction's bias, and the weaker the view along some direction (a corridor seen by the
// endpoint model), the larger that lag. The learner fits the correction C that maps the motion
// model's increment v = M u' onto the increment e of the tracked estimate between two corrections:
//
//     C = argmin Σ w_k |D (e_k − C v_k)|² + prior_m |C̃ − I|²,   C̃ = D C D⁻¹,  D = diag(1, 1, yaw_radius)
//
// solved in closed form, C̃ = (Σ w ẽ ṽᵀ + prior_m I)(Σ w ṽ ṽᵀ + prior_m I)⁻¹ with ṽ = D v, ẽ = D e,
// w = 1/|ṽ| (so the sums count metres of motion, a turn in place as yaw_radius metres per radian)
// and exponential forgetting over window_m metres. The estimate's error is not independent from
// step to step, but its differences telescope: over many steps e sums to the true motion plus the
// change of the error, which stays bounded. C is clamped to I ± max_correction.
#pragma once

#include "hmcl/core/config.hpp"

#include <Eigen/Core>
#include <string>

namespace hmcl::localization {

struct DriftLearningParams {
  bool enabled = false;
  double prior_m = 2.0;          // [m] the prior C = I weighs as much as this much walking
  double window_m = 20.0;        // [m] forgetting: motion older than about this counts less
  double max_correction = 0.25;  // |C - I| per entry at most
  double yaw_radius = 0.3;       // [m/rad] a radian turned counts as this many metres
  // [s] the Localizer hands a pair to the learner only after tracking this long past it without
  // doubting the map (map agreement below lost.min_agreement); pairs not yet handed are dropped
  // when it goes LOST or recovery replaces the cloud.
  double settle_s = 1.0;
  // Reads the `learn_drift:` subsection of the `motion:` section (missing: defaults, off).
  static DriftLearningParams fromConfig(const Config& motion_section);
};

class DriftLearner {
 public:
  explicit DriftLearner(const DriftLearningParams& params = {});

  // One pair: the motion model's planar increment v = M u' (dx, dy, dyaw) and the tracked
  // estimate's planar increment e over the same interval.
  void add(const Eigen::Vector3d& predicted, const Eigen::Vector3d& observed);
  void reset();
  // Goes on from a correction learned before (a warm start): as if `metres` (at most window_m) of
  // motion in every direction had shown `correction`; clamped like a learned one.
  void restore(const Eigen::Matrix3d& correction, double metres);

  // The current correction C (identity before any data).
  const Eigen::Matrix3d& correction() const { return correction_; }
  double metresLearned() const { return metres_; }
  size_t pairs() const { return pairs_; }
  // "odometry drift learned over 12.3 m (240 steps): scale x 0.921, ..." ("" before any pair).
  std::string summary() const;
  const DriftLearningParams& params() const { return params_; }

 private:
  DriftLearningParams params_;
  Eigen::Matrix3d sum_ev_ = Eigen::Matrix3d::Zero(), sum_vv_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d correction_ = Eigen::Matrix3d::Identity();
  double metres_ = 0;
  size_t pairs_ = 0;
};

}  // namespace hmcl::localization
