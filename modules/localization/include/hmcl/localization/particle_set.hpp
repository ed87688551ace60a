// The particle set: 6D torso poses with log weights, on MRPT's particle-filter data machinery.
#pragma once

#include <mrpt/bayes/CParticleFilter.h>
#include <mrpt/bayes/CParticleFilterData.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/random/RandomGenerators.h>

#include <Eigen/Core>

#include <vector>

namespace hmcl::localization {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

enum class ResamplingMethod { LowVariance, Multinomial };

// MRPT's CParticleFilterData<CPose3D> (by value) with CParticleFilterDataImpl: log weights,
// normalization and substitution come from MRPT; resampling indices from MRPT's
// CParticleFilterCapable::computeResampling (prSystematic = low variance, O(J), one random start).
class ParticleSet
    : public mrpt::bayes::CParticleFilterData<mrpt::poses::CPose3D, mrpt::bayes::particle_storage_mode::VALUE>,
      public mrpt::bayes::CParticleFilterDataImpl<
          ParticleSet, mrpt::bayes::CParticleFilterData<mrpt::poses::CPose3D,
                                                        mrpt::bayes::particle_storage_mode::VALUE>::CParticleList> {
 public:
  size_t size() const { return m_particles.size(); }
  const mrpt::poses::CPose3D& pose(size_t i) const { return m_particles[i].d; }
  mrpt::poses::CPose3D& pose(size_t i) { return m_particles[i].d; }
  double logWeight(size_t i) const { return m_particles[i].log_w; }

  void assign(const std::vector<mrpt::poses::CPose3D>& poses);
  // Adds per-particle log-likelihoods, then shifts so that the largest log weight is 0.
  // Non-finite entries count as the smallest finite one (never NaN weights).
  void addLogLikelihoods(const std::vector<double>& log_likelihoods);
  // Normalized linear weights (sum 1).
  std::vector<double> normalizedWeights() const;
  // N_eff = 1 / Σ w_i² of the normalized weights, in [1, J]; computed stably in log space.
  double effectiveSampleSize() const;
  // Draws J new particles with equal weights. `rng` seeds MRPT's generator for determinism.
  void resample(ResamplingMethod method, mrpt::random::CRandomGenerator& rng);
  // Low-variance resampling down to `count` particles (global localization once converged).
  void reduceTo(size_t count, mrpt::random::CRandomGenerator& rng);
  // MRPT's substitution default-constructs a new list and sorts the indices; this one copies
  // into a kept buffer and swaps (the hot path for 100k particles).
  void performSubstitution(const std::vector<size_t>& indices) override;

 private:
  CParticleList scratch_;
  void resampleTo(ResamplingMethod method, size_t count, mrpt::random::CRandomGenerator& rng);
};

// Weighted mean with a weighted rotation mean (the eigenvector of Σ w q qᵀ, Markley et al.),
// and the 6 × 6 covariance of (x, y, z, roll, pitch, yaw) with rotations as small angles
// (rotation vector of R_mean⁻¹ R_i) about the mean.
struct PoseEstimate {
  mrpt::poses::CPose3D mean;
  Matrix6d covariance = Matrix6d::Zero();
};
// Deterministic for any `threads` (fixed chunks, summed in order).
PoseEstimate estimatePose(const ParticleSet& particles, int threads = 1);

}  // namespace hmcl::localization
