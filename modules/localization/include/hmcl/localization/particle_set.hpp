// The particle set: compact 6D torso poses (unit quaternion + position, 64 bytes with the log
// weight in its own array) and the operations on weights the filter's steps need.
#pragma once

#include <mrpt/poses/CPose3D.h>
#include <mrpt/poses/CPose3DPDFGaussian.h>
#include <mrpt/poses/CPose3DPDFParticles.h>
#include <mrpt/random/RandomGenerators.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <limits>
#include <vector>

namespace hmcl::localization {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// A 6D pose: rotation (unit quaternion) and position, map frame.
struct Pose {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();

  // Inline: both run per particle and update.
  Eigen::Isometry3d isometry() const {
    Eigen::Isometry3d t;
    t.linear() = rotation.toRotationMatrix();
    t.translation() = position;
    t.makeAffine();
    return t;
  }
  // This ⊕ increment (increment in this pose's frame).
  Pose compose(const Pose& increment) const {
    return {(rotation * increment.rotation).normalized(), position + rotation * increment.position};
  }
  mrpt::poses::CPose3D toCPose3D() const;
  static Pose fromCPose3D(const mrpt::poses::CPose3D& p);
  // Roll and pitch of R = Rz(yaw) Ry(pitch) Rx(roll), straight from the quaternion.
  Eigen::Vector2d rollPitch() const;
  double yaw() const;
};

enum class ResamplingScheme { LowVariance, Multinomial };

// Poses with log weights. Log weights are kept shifted so that the largest is 0; the normalized
// weights w_i / Σ w are derived whenever the weights change (the update reads them several times:
// N_eff, the estimate, resampling). Every random draw takes the caller's generator. Loops over
// the particles run on up to threads() threads for clouds of more than kParticleChunk particles,
// with the same results on any number (parallel_chunks.hpp).
class ParticleSet {
 public:
  int threads() const { return threads_; }
  void setThreads(int threads) { threads_ = std::max(1, threads); }
  size_t size() const { return poses_.size(); }
  const Pose& pose(size_t i) const { return poses_[i]; }
  Pose& pose(size_t i) { return poses_[i]; }
  double logWeight(size_t i) const { return log_weights_[i]; }  // shifted: the largest is 0
  const std::vector<Pose>& poses() const { return poses_; }

  // Particles at `poses` with equal weights.
  void assign(std::vector<Pose> poses);
  // Adds per-particle log-likelihoods, then shifts so that the largest log weight is 0.
  // Non-finite entries count as the smallest finite one (never NaN weights).
  void addLogLikelihoods(const std::vector<double>& log_likelihoods);
  // log Σ_i exp(log_weight_i): log(w_i / Σ w) = logWeight(i) - logWeightSum().
  double logWeightSum() const { return log_weight_sum_; }
  // Normalized linear weights (sum 1).
  const std::vector<double>& normalizedWeights() const { return weights_; }
  // N_eff = 1 / Σ w_i² of the normalized weights, in [1, J].
  double effectiveSampleSize() const;
  // Draws `count` particles (0: as many as now) with equal weights: low variance (systematic,
  // one random start, O(J)) or multinomial (independent draws).
  void resample(ResamplingScheme scheme, mrpt::random::CRandomGenerator& rng, size_t count = 0);
  // Replaces the set by the particles at `indices` (equal weights), reusing a kept buffer.
  void select(const std::vector<size_t>& indices);
  // The particles at `indices` with their weights (a cluster, say).
  ParticleSet subset(const std::vector<size_t>& indices) const;

 private:
  // weights_ and log_weight_sum_ from log_weights_; equalWeights() sets all three for equal weights.
  void deriveWeights();
  void equalWeights();

  std::vector<Pose> poses_, scratch_;
  std::vector<double> log_weights_, weights_;
  double log_weight_sum_ = -std::numeric_limits<double>::infinity();
  int threads_ = 1;
};

// Weighted mean with a weighted rotation mean (the eigenvector of Σ w q qᵀ, Markley et al.),
// and the 6 × 6 covariance of (x, y, z, roll, pitch, yaw) with rotations as small angles
// (rotation vector of R_mean⁻¹ R_i) about the mean.
struct PoseEstimate {
  mrpt::poses::CPose3D mean;
  Matrix6d covariance = Matrix6d::Zero();
  // MRPT's Gaussian: its covariance is over (x, y, z, yaw, pitch, roll); the rotation block is
  // mapped from the rotation vector by the Jacobian of (yaw, pitch, roll) at the mean.
  mrpt::poses::CPose3DPDFGaussian toMrptGaussian() const;
};
// Deterministic for any `threads` (fixed chunks, summed in order).
PoseEstimate estimatePose(const ParticleSet& particles, int threads = 1);
// Hypotheses: particles grouped into connected clusters of occupied (x, y, z, yaw) cells. The
// estimate of a multimodal cloud is its heaviest cluster's, not the mean across clusters, which
// may lie between them, in a wall or outside the map.
struct ClusterParams {
  double cell = 0.5;            // [m] x, y (and z) cell size
  double yaw_cell = M_PI / 6;   // [rad]
};
struct ClusteredEstimate {
  PoseEstimate estimate;   // of the heaviest cluster (its weights renormalized)
  double weight = 0;       // that cluster's share of the total weight
  size_t particles = 0;    // particles in it
  size_t hypotheses = 0;   // clusters with at least 1 % of the weight
};
ClusteredEstimate estimateDominantCluster(const ParticleSet& particles, const ClusterParams& params, int threads = 1);

// The weighted particles as MRPT's particle PDF (normalized log weights).
mrpt::poses::CPose3DPDFParticles toMrptParticles(const ParticleSet& particles);

}  // namespace hmcl::localization
