#include "hmcl/localization/particle_set.hpp"

#include "hmcl/localization/pose_conversions.hpp"

#include <mrpt/bayes/CParticleFilterCapable.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hmcl::localization {

void ParticleSet::assign(const std::vector<mrpt::poses::CPose3D>& poses) {
  m_particles.resize(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    m_particles[i].d = poses[i];
    m_particles[i].log_w = 0.0;
  }
}

void ParticleSet::addLogLikelihoods(const std::vector<double>& log_likelihoods) {
  double lowest = std::numeric_limits<double>::max();
  for (double l : log_likelihoods)
    if (std::isfinite(l)) lowest = std::min(lowest, l);
  if (lowest == std::numeric_limits<double>::max()) lowest = 0.0;  // nothing finite: weights unchanged
  double max_log_w = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < m_particles.size(); ++i) {
    const double l = log_likelihoods[i];
    max_log_w = std::max(max_log_w, m_particles[i].log_w += std::isfinite(l) ? l : lowest);
  }
  // As MRPT's normalizeWeights (shift the largest log weight to 0), without its per-element
  // dynamic_cast, which costs ~10 ms per 100,000 particles.
  for (auto& p : m_particles) p.log_w -= max_log_w;
}

std::vector<double> ParticleSet::normalizedWeights() const {
  double max_log = -std::numeric_limits<double>::infinity();
  for (const auto& p : m_particles) max_log = std::max(max_log, p.log_w);
  std::vector<double> w(m_particles.size());
  double sum = 0;
  for (size_t i = 0; i < w.size(); ++i) sum += (w[i] = std::exp(m_particles[i].log_w - max_log));
  for (double& x : w) x /= sum;
  return w;
}

double ParticleSet::effectiveSampleSize() const {
  double sum_sq = 0;
  for (double w : normalizedWeights()) sum_sq += w * w;
  return sum_sq > 0 ? 1.0 / sum_sq : 0.0;
}

void ParticleSet::resample(ResamplingMethod method, mrpt::random::CRandomGenerator& rng) {
  resampleTo(method, m_particles.size(), rng);
}

void ParticleSet::reduceTo(size_t count, mrpt::random::CRandomGenerator& rng) {
  resampleTo(ResamplingMethod::LowVariance, count, rng);
}

void ParticleSet::resampleTo(ResamplingMethod method, size_t count, mrpt::random::CRandomGenerator& rng) {
  std::vector<double> log_w(m_particles.size());
  for (size_t i = 0; i < log_w.size(); ++i) log_w[i] = m_particles[i].log_w;
  // computeResampling draws from MRPT's global generator: seed it from ours so that the result
  // depends only on this filter's seed.
  mrpt::random::getRandomGenerator().randomize(rng.drawUniform32bit());
  std::vector<size_t> indices;
  const auto algorithm = method == ResamplingMethod::LowVariance ? mrpt::bayes::CParticleFilter::prSystematic
                                                                 : mrpt::bayes::CParticleFilter::prMultinomial;
  mrpt::bayes::CParticleFilterCapable::computeResampling(algorithm, log_w, indices, count);
  performSubstitution(indices);
  for (auto& p : m_particles) p.log_w = 0.0;
}

void ParticleSet::performSubstitution(const std::vector<size_t>& indices) {
  if (scratch_.size() != indices.size()) scratch_.resize(indices.size());
  for (size_t i = 0; i < indices.size(); ++i) scratch_[i] = m_particles[indices[i]];
  m_particles.swap(scratch_);
}

PoseEstimate estimatePose(const ParticleSet& particles, int threads) {
  PoseEstimate estimate;
  const size_t n = particles.size();
  if (n == 0) return estimate;
  const std::vector<double> w = particles.normalizedWeights();
  constexpr size_t kChunk = 8192;
  const size_t chunks = (n + kChunk - 1) / kChunk;
  threads = std::max(1, threads);

  // Pass 1: weighted mean position and Σ w q qᵀ (sign-invariant: q and -q are the same rotation).
  std::vector<Eigen::Vector3d> t_sums(chunks, Eigen::Vector3d::Zero());
  std::vector<Eigen::Matrix4d> q_sums(chunks, Eigen::Matrix4d::Zero());
  std::vector<Eigen::Quaterniond> quats(n);
#pragma omp parallel for num_threads(threads) schedule(static) if (chunks > 1)
  for (size_t c = 0; c < chunks; ++c) {
    for (size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
      const auto& p = particles.pose(i);
      t_sums[c] += w[i] * Eigen::Vector3d(p.x(), p.y(), p.z());
      const Eigen::Quaterniond q(p.getRotationMatrix().asEigen());
      quats[i] = q;
      const Eigen::Vector4d v(q.w(), q.x(), q.y(), q.z());
      q_sums[c].noalias() += w[i] * v * v.transpose();
    }
  }
  Eigen::Vector3d mean_t = Eigen::Vector3d::Zero();
  Eigen::Matrix4d q_accum = Eigen::Matrix4d::Zero();
  for (size_t c = 0; c < chunks; ++c) mean_t += t_sums[c], q_accum += q_sums[c];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(q_accum);
  const Eigen::Vector4d v = solver.eigenvectors().col(3);
  const Eigen::Quaterniond mean_q = Eigen::Quaterniond(v(0), v(1), v(2), v(3)).normalized();
  const Eigen::Matrix3d mean_r = mean_q.toRotationMatrix();
  const Eigen::Quaterniond mean_q_inv = mean_q.conjugate();
  estimate.mean = toPose(mean_r, mean_t);

  // Pass 2: covariance of (translation, rotation vector of R_mean⁻¹ R_i).
  std::vector<Matrix6d> cov_sums(chunks, Matrix6d::Zero());
#pragma omp parallel for num_threads(threads) schedule(static) if (chunks > 1)
  for (size_t c = 0; c < chunks; ++c) {
    for (size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
      const auto& p = particles.pose(i);
      Eigen::Quaterniond delta = mean_q_inv * quats[i];  // R_mean⁻¹ R_i
      if (delta.w() < 0) delta.coeffs() = -delta.coeffs();
      const Eigen::Vector3d axis_sin = delta.vec();  // sin(θ/2) · axis
      const double s = axis_sin.norm();
      Vector6d d;
      d.head<3>() = Eigen::Vector3d(p.x(), p.y(), p.z()) - mean_t;
      d.tail<3>() = s > 1e-12 ? (2.0 * std::atan2(s, delta.w()) / s) * axis_sin : Eigen::Vector3d(2.0 * axis_sin);
      cov_sums[c].noalias() += w[i] * d * d.transpose();
    }
  }
  for (size_t c = 0; c < chunks; ++c) estimate.covariance += cov_sums[c];
  return estimate;
}

}  // namespace hmcl::localization
