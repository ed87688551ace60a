// The humanoid odometry motion model: per-particle samples of the calibrated odometry increment.
// Its form (planar part, M, σ = A·|M u'|, the default A) is also what hmcl-calibrate fits, so
// calibration uses these same functions (target hmcl::motion_model, no filter attached).
#pragma once

#include "hmcl/core/config.hpp"

#include <mrpt/poses/CPose3D.h>
#include <mrpt/random/RandomGenerators.h>

#include <Eigen/Core>

namespace hmcl::localization {

// The form hmcl-calibrate writes (section `motion:`):
//   drift_matrix  M (3×3): calibrated planar increment  u'' = M · u',  u' = (dx, dy, dyaw) of the
//                 odometry increment in the torso frame at the previous pose.
//   noise_matrix  A (3×3): standard deviations of (dx, dy, dyaw) are  σ = A · |u''|  (per update).
//   z_noise_per_m, roll_noise_per_m, pitch_noise_per_m: standard deviation of z [m], roll and
//                 pitch [rad] added per metre walked; z, roll and pitch do not drift systematically.
struct MotionModelParams {
  Eigen::Matrix3d drift_matrix = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d noise_matrix = (Eigen::Matrix3d() << 0.15, 0.02, 0.02, 0.05, 0.1, 0.02, 0.1, 0.05, 0.2).finished();
  double z_noise_per_m = 0.05;
  double roll_noise_per_m = 0.05;
  double pitch_noise_per_m = 0.05;

  static MotionModelParams fromConfig(const Config& motion_section);
};

class MotionModel {
 public:
  explicit MotionModel(const MotionModelParams& params = {});

  // (dx, dy, dyaw) of a 6D increment.
  static Eigen::Vector3d planarPart(const mrpt::poses::CPose3D& increment);
  // σ = A · |u''|: standard deviations of (dx, dy, dyaw) for a calibrated planar increment u''.
  static Eigen::Vector3d planarStdDev(const Eigen::Matrix3d& noise_matrix, const Eigen::Vector3d& calibrated_planar);
  // C · M · u' for an odometry increment (C: the learned drift correction, identity unless set).
  Eigen::Vector3d calibratedPlanar(const mrpt::poses::CPose3D& increment) const;
  // Standard deviations of (dx, dy, dyaw) for a calibrated planar increment.
  Eigen::Vector3d planarStdDev(const Eigen::Vector3d& calibrated_planar) const;
  // The increment's deterministic (noise-free) calibrated version.
  mrpt::poses::CPose3D calibrated(const mrpt::poses::CPose3D& increment) const;
  // One particle's sample of the increment: planar part ~ N(M u', diag(σ²)), z/roll/pitch as
  // measured plus noise growing with the distance walked.
  mrpt::poses::CPose3D sample(const mrpt::poses::CPose3D& increment, mrpt::random::CRandomGenerator& rng) const;

  // What every particle's sample of one increment shares: the mean and standard deviation of
  // x, y, z [m] and yaw, pitch, roll [rad]. The filter computes it once per update and draws per
  // particle with draw(); sample() is the two in one.
  struct Spread {
    double mean[6];   // x, y, z, yaw, pitch, roll
    double sigma[6];  // same order
  };
  Spread spread(const mrpt::poses::CPose3D& increment) const;
  // mean + sigma · N(0, 1) for each of x, y, z, yaw, pitch, roll (draws in the order x, y, yaw, z, roll, pitch).
  static void draw(const Spread& spread, mrpt::random::CRandomGenerator& rng, double out[6]);

  const MotionModelParams& params() const { return params_; }
  // A correction learned online (DriftLearner) applied after M: u'' = C · M · u'. Identity by default.
  void setDriftCorrection(const Eigen::Matrix3d& correction) { correction_ = correction; }
  const Eigen::Matrix3d& driftCorrection() const { return correction_; }

 private:
  MotionModelParams params_;
  Eigen::Matrix3d correction_ = Eigen::Matrix3d::Identity();
};

}  // namespace hmcl::localization
