#include "hmcl/localization/particle_set.hpp"

#include "hmcl/geometry/geometry.hpp"
#include "hmcl/localization/pose_conversions.hpp"

#include "chunked_loops.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <unordered_map>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>

namespace hmcl::localization {

mrpt::poses::CPose3D Pose::toCPose3D() const { return toPose(rotation.toRotationMatrix(), position); }

Pose Pose::fromCPose3D(const mrpt::poses::CPose3D& p) {
  return {Eigen::Quaterniond(p.getRotationMatrix().asEigen()).normalized(), Eigen::Vector3d(p.x(), p.y(), p.z())};
}

Eigen::Vector2d Pose::rollPitch() const {
  const Eigen::Quaterniond& q = rotation;
  const double r20 = 2 * (q.x() * q.z() - q.w() * q.y()), r21 = 2 * (q.y() * q.z() + q.w() * q.x());
  const double r22 = 1 - 2 * (q.x() * q.x() + q.y() * q.y());
  return {std::atan2(r21, r22), std::asin(std::clamp(-r20, -1.0, 1.0))};
}

double Pose::yaw() const {
  const Eigen::Quaterniond& q = rotation;
  return std::atan2(2 * (q.w() * q.z() + q.x() * q.y()), 1 - 2 * (q.y() * q.y() + q.z() * q.z()));
}

void ParticleSet::assign(std::vector<Pose> poses) {
  poses_ = std::move(poses);
  equalWeights();
}

void ParticleSet::addLogLikelihoods(const std::vector<double>& log_likelihoods) {
  const size_t n = log_weights_.size();
  const size_t chunks = particleChunks(n);
  constexpr double kNone = std::numeric_limits<double>::max();
  std::vector<double> chunk_lowest(chunks, kNone), chunk_max(chunks, -std::numeric_limits<double>::infinity());
  forParticleChunks(n, threads_, [&](size_t c, size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i)
      if (std::isfinite(log_likelihoods[i])) chunk_lowest[c] = std::min(chunk_lowest[c], log_likelihoods[i]);
  });
  double lowest = kNone;
  for (double l : chunk_lowest) lowest = std::min(lowest, l);
  if (lowest == kNone) lowest = 0.0;  // nothing finite: weights unchanged
  forParticleChunks(n, threads_, [&](size_t c, size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const double l = log_likelihoods[i];
      chunk_max[c] = std::max(chunk_max[c], log_weights_[i] += std::isfinite(l) ? l : lowest);
    }
  });
  const double max_log_w = chunks ? *std::max_element(chunk_max.begin(), chunk_max.end()) : 0.0;
  forParticleChunks(n, threads_, [&](size_t, size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) log_weights_[i] -= max_log_w;
  });
  deriveWeights();
}

void ParticleSet::equalWeights() {
  const size_t n = poses_.size();
  log_weights_.assign(n, 0.0);
  weights_.assign(n, n ? 1.0 / static_cast<double>(n) : 0.0);
  log_weight_sum_ = n ? std::log(static_cast<double>(n)) : -std::numeric_limits<double>::infinity();
}

void ParticleSet::deriveWeights() {
  const size_t n = log_weights_.size();
  weights_.resize(n);
  if (n == 0) {
    log_weight_sum_ = -std::numeric_limits<double>::infinity();
    return;
  }
  std::vector<double> chunk_max(particleChunks(n), -std::numeric_limits<double>::infinity());
  forParticleChunks(n, threads_, [&](size_t c, size_t begin, size_t end) {
    chunk_max[c] = *std::max_element(log_weights_.begin() + std::ptrdiff_t(begin), log_weights_.begin() + std::ptrdiff_t(end));
  });
  const double max_log = *std::max_element(chunk_max.begin(), chunk_max.end());
  const double sum = sumOverParticles(n, threads_, [&](size_t i) { return weights_[i] = std::exp(log_weights_[i] - max_log); });
  forParticleChunks(n, threads_, [&](size_t, size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) weights_[i] /= sum;
  });
  log_weight_sum_ = max_log + std::log(sum);
}

double ParticleSet::effectiveSampleSize() const {
  const double sum_sq = sumOverParticles(weights_.size(), threads_, [&](size_t i) { return weights_[i] * weights_[i]; });
  return sum_sq > 0 ? 1.0 / sum_sq : 0.0;
}

void ParticleSet::resample(ResamplingScheme scheme, mrpt::random::CRandomGenerator& rng, size_t count) {
  if (count == 0) count = poses_.size();
  const std::vector<double>& w = normalizedWeights();
  std::vector<size_t> indices(count);
  if (scheme == ResamplingScheme::LowVariance) {
    // Thrun et al. Table 4.4: one start r in [0, 1/count), then steps of 1/count along the CDF.
    const double step = 1.0 / static_cast<double>(count);
    double target = rng.drawUniform(0.0, step), cumulative = w.empty() ? 0.0 : w[0];
    size_t i = 0;
    for (size_t k = 0; k < count; ++k, target += step) {
      while (target > cumulative && i + 1 < w.size()) cumulative += w[++i];
      indices[k] = i;
    }
  } else {
    std::vector<double> cdf(w.size());
    double sum = 0;
    for (size_t i = 0; i < w.size(); ++i) cdf[i] = sum += w[i];
    for (size_t k = 0; k < count; ++k) {
      const double u = rng.drawUniform(0.0, sum);
      indices[k] = std::min(w.size() - 1, static_cast<size_t>(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin()));
    }
  }
  select(indices);
}

void ParticleSet::select(const std::vector<size_t>& indices) {
  scratch_.resize(indices.size());
  forParticleChunks(indices.size(), threads_, [&](size_t, size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) scratch_[k] = poses_[indices[k]];
  });
  poses_.swap(scratch_);
  equalWeights();
}

ParticleSet ParticleSet::subset(const std::vector<size_t>& indices) const {
  ParticleSet out;
  out.threads_ = threads_;
  out.poses_.reserve(indices.size());
  out.log_weights_.reserve(indices.size());
  for (size_t i : indices) out.poses_.push_back(poses_[i]), out.log_weights_.push_back(log_weights_[i]);
  out.deriveWeights();
  return out;
}

PoseEstimate estimatePose(const ParticleSet& particles, int threads) {
  PoseEstimate estimate;
  const size_t n = particles.size();
  if (n == 0) return estimate;
  const std::vector<double>& w = particles.normalizedWeights();
  constexpr size_t kChunk = kParticleChunk;
  const size_t chunks = particleChunks(n);
  threads = std::max(1, threads);

  // Pass 1: weighted mean position and Σ w q qᵀ (sign-invariant: q and -q are the same rotation).
  std::vector<Eigen::Vector3d> t_sums(chunks, Eigen::Vector3d::Zero());
  std::vector<Eigen::Matrix4d> q_sums(chunks, Eigen::Matrix4d::Zero());
#pragma omp parallel for num_threads(threads) schedule(static) if (chunks > 1)
  for (size_t c = 0; c < chunks; ++c) {
    for (size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
      const Pose& p = particles.pose(i);
      t_sums[c] += w[i] * p.position;
      const Eigen::Vector4d v(p.rotation.w(), p.rotation.x(), p.rotation.y(), p.rotation.z());
      q_sums[c].noalias() += w[i] * v * v.transpose();
    }
  }
  Eigen::Vector3d mean_t = Eigen::Vector3d::Zero();
  Eigen::Matrix4d q_accum = Eigen::Matrix4d::Zero();
  for (size_t c = 0; c < chunks; ++c) mean_t += t_sums[c], q_accum += q_sums[c];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(q_accum);
  const Eigen::Vector4d v = solver.eigenvectors().col(3);
  const Eigen::Quaterniond mean_q = Eigen::Quaterniond(v(0), v(1), v(2), v(3)).normalized();
  const Eigen::Quaterniond mean_q_inv = mean_q.conjugate();
  estimate.mean = toPose(mean_q.toRotationMatrix(), mean_t);

  // Pass 2: covariance of (translation, rotation vector of R_mean⁻¹ R_i).
  std::vector<Matrix6d> cov_sums(chunks, Matrix6d::Zero());
#pragma omp parallel for num_threads(threads) schedule(static) if (chunks > 1)
  for (size_t c = 0; c < chunks; ++c) {
    for (size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
      const Pose& p = particles.pose(i);
      Eigen::Quaterniond delta = mean_q_inv * p.rotation;  // R_mean⁻¹ R_i
      if (delta.w() < 0) delta.coeffs() = -delta.coeffs();
      const Eigen::Vector3d axis_sin = delta.vec();  // sin(θ/2) · axis
      const double s = axis_sin.norm();
      Vector6d d;
      d.head<3>() = p.position - mean_t;
      d.tail<3>() = s > 1e-12 ? (2.0 * std::atan2(s, delta.w()) / s) * axis_sin : Eigen::Vector3d(2.0 * axis_sin);
      cov_sums[c].noalias() += w[i] * d * d.transpose();
    }
  }
  for (size_t c = 0; c < chunks; ++c) estimate.covariance += cov_sums[c];
  return estimate;
}

mrpt::poses::CPose3DPDFGaussian PoseEstimate::toMrptGaussian() const {
  // J = ∂(yaw, pitch, roll) / ∂ω of mean ⊕ exp(ω), by central differences (ω in the torso frame).
  const Eigen::Matrix3d r = mean.getRotationMatrix().asEigen();
  const Eigen::Vector3d ypr0(mean.yaw(), mean.pitch(), mean.roll());
  Eigen::Matrix3d jacobian;
  constexpr double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d ypr[2];
    for (int s = 0; s < 2; ++s) {
      const Eigen::Vector3d omega = (s ? -h : h) * Eigen::Vector3d::Unit(k);
      const mrpt::poses::CPose3D p =
          toPose(r * Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix(), Eigen::Vector3d::Zero());
      ypr[s] = Eigen::Vector3d(p.yaw(), p.pitch(), p.roll()) - ypr0;
      for (int a = 0; a < 3; ++a) ypr[s](a) = std::remainder(ypr[s](a), 2 * M_PI);
    }
    jacobian.col(k) = (ypr[0] - ypr[1]) / (2 * h);
  }
  // Ours: (x, y, z, ω_x, ω_y, ω_z); MRPT's: (x, y, z, yaw, pitch, roll).
  Matrix6d to_mrpt = Matrix6d::Zero();
  to_mrpt.topLeftCorner<3, 3>().setIdentity();
  to_mrpt.bottomRightCorner<3, 3>() = jacobian;
  mrpt::math::CMatrixDouble66 cov;
  cov.asEigen() = to_mrpt * covariance * to_mrpt.transpose();
  return mrpt::poses::CPose3DPDFGaussian(mean, cov);
}

ClusteredEstimate estimateDominantCluster(const ParticleSet& particles, const ClusterParams& params, int threads) {
  ClusteredEstimate out;
  const size_t n = particles.size();
  if (n == 0) return out;
  const int yaw_cells = std::max(1, static_cast<int>(std::lround(2 * M_PI / params.yaw_cell)));
  using Key = std::array<int32_t, 4>;  // x, y, z, yaw cell
  struct KeyHash {
    size_t operator()(const Key& k) const {
      return (static_cast<size_t>(static_cast<uint32_t>(k[0])) * 73856093u) ^
             (static_cast<size_t>(static_cast<uint32_t>(k[1])) * 19349663u) ^
             (static_cast<size_t>(static_cast<uint32_t>(k[2])) * 83492791u) ^ static_cast<size_t>(k[3]) * 2654435761u;
    }
  };
  const double per_cell = 1.0 / params.cell;  // multiplications: this runs for every particle
  // Saturated: the inputs keep particles within 1000 km (input_checks.hpp), this guards the conversion.
  const auto positionKey = [&](const Pose& p) {
    return std::array<int32_t, 3>{geometry::saturatedFloor(p.position.x() * per_cell),
                                  geometry::saturatedFloor(p.position.y() * per_cell),
                                  geometry::saturatedFloor(p.position.z() * per_cell)};
  };
  // Heading (cos yaw, sin yaw) · cos pitch, straight from the quaternion (no atan2).
  const auto heading = [](const Pose& p) {
    const Eigen::Quaterniond& q = p.rotation;
    return Eigen::Vector2d(1 - 2 * (q.y() * q.y() + q.z() * q.z()), 2 * (q.w() * q.z() + q.x() * q.y()));
  };
  // A compact cloud (the usual case while tracking) is one cluster: its position cells all
  // neighbour each other and its yaws lie within one yaw cell's width of arc, which meets at most
  // two adjacent yaw cells. Tested first without any atan2, over fixed chunks in parallel (the
  // bounds are exact and the heading sums are added in chunk order: the same for any `threads`).
  constexpr size_t kChunk = kParticleChunk;
  const size_t chunks = particleChunks(n);
  threads = std::max(1, threads);
  struct Bounds {
    std::array<int32_t, 3> low{INT32_MAX, INT32_MAX, INT32_MAX}, high{INT32_MIN, INT32_MIN, INT32_MIN};
    Eigen::Vector2d heading_sum = Eigen::Vector2d::Zero();
  };
  std::vector<Bounds> chunk_bounds(chunks);
#pragma omp parallel for num_threads(threads) schedule(static) if (chunks > 1)
  for (size_t c = 0; c < chunks; ++c) {
    Bounds& b = chunk_bounds[c];
    for (size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
      const Pose& p = particles.pose(i);
      const std::array<int32_t, 3> key = positionKey(p);
      for (int a = 0; a < 3; ++a) b.low[a] = std::min(b.low[a], key[a]), b.high[a] = std::max(b.high[a], key[a]);
      const Eigen::Vector2d h = heading(p);
      const double length = h.norm();
      if (length > 0) b.heading_sum += h * (1.0 / length);
    }
  }
  std::array<int32_t, 3> low{INT32_MAX, INT32_MAX, INT32_MAX}, high{INT32_MIN, INT32_MIN, INT32_MIN};
  Eigen::Vector2d heading_sum = Eigen::Vector2d::Zero();
  for (const Bounds& b : chunk_bounds) {
    for (int a = 0; a < 3; ++a) low[a] = std::min(low[a], b.low[a]), high[a] = std::max(high[a], b.high[a]);
    heading_sum += b.heading_sum;
  }
  bool compact = high[0] - low[0] <= 1 && high[1] - low[1] <= 1 && high[2] - low[2] <= 1 && heading_sum.norm() > 0;
  if (compact) {
    // Every heading within half a yaw cell of the mean heading: cos(angle) >= cos(yaw_cell / 2).
    const Eigen::Vector2d mean_heading = heading_sum.normalized();
    const double min_cos = std::cos(std::min(M_PI, 2 * M_PI / yaw_cells) / 2);
    std::vector<uint8_t> chunk_compact(chunks, 1);
#pragma omp parallel for num_threads(threads) schedule(static) if (chunks > 1)
    for (size_t c = 0; c < chunks; ++c) {
      for (size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk) && chunk_compact[c]; ++i) {
        const Eigen::Vector2d h = heading(particles.pose(i));
        const double along = h.dot(mean_heading);
        chunk_compact[c] = along >= 0 && along * along >= min_cos * min_cos * h.squaredNorm();
      }
    }
    compact = std::all_of(chunk_compact.begin(), chunk_compact.end(), [](uint8_t v) { return v != 0; });
  }
  if (compact) {
    out.weight = 1.0;
    out.particles = n;
    out.hypotheses = 1;
    out.estimate = estimatePose(particles, threads);
    return out;
  }
  std::vector<Key> particle_keys(n);
  for (size_t i = 0; i < n; ++i) {
    const Pose& p = particles.pose(i);
    const std::array<int32_t, 3> position = positionKey(p);
    particle_keys[i] = {position[0], position[1], position[2],
                        geometry::saturatedFloor((p.yaw() + M_PI) / (2 * M_PI) * yaw_cells) % yaw_cells};
  }
  // Cells are found through a dense index over the cloud's bounding box when that box is small
  // (the usual case: one or a few hypotheses), else by hashing (a cloud spread over a big map).
  const int64_t sx = int64_t(high[0]) - low[0] + 1, sy = int64_t(high[1]) - low[1] + 1, sz = int64_t(high[2]) - low[2] + 1;
  const bool dense = double(sx) * double(sy) * double(sz) * yaw_cells <= std::max(65536.0, 8.0 * double(n));
  std::vector<int32_t> dense_cell(dense ? size_t(sx * sy * sz * yaw_cells) : 0, -1);
  std::unordered_map<Key, size_t, KeyHash> cell_of_key;
  std::vector<Key> keys;
  const auto denseIndex = [&](const Key& k) -> int64_t {
    const int64_t x = int64_t(k[0]) - low[0], y = int64_t(k[1]) - low[1], z = int64_t(k[2]) - low[2];
    if (x < 0 || y < 0 || z < 0 || x >= sx || y >= sy || z >= sz) return -1;
    return ((x * sy + y) * sz + z) * yaw_cells + k[3];
  };
  const auto find = [&](const Key& k) -> int64_t {  // the cell's number, -1 if no particle is in it
    if (dense) {
      const int64_t d = denseIndex(k);
      return d < 0 ? -1 : dense_cell[size_t(d)];
    }
    const auto it = cell_of_key.find(k);
    return it == cell_of_key.end() ? -1 : int64_t(it->second);
  };
  std::vector<size_t> cell_of_particle(n);
  for (size_t i = 0; i < n; ++i) {
    const Key& key = particle_keys[i];
    if (dense) {
      int32_t& cell = dense_cell[size_t(denseIndex(key))];
      if (cell < 0) cell = int32_t(keys.size()), keys.push_back(key);
      cell_of_particle[i] = size_t(cell);
    } else {
      const auto [it, added] = cell_of_key.emplace(key, keys.size());
      if (added) keys.push_back(key);
      cell_of_particle[i] = it->second;
    }
  }
  const std::vector<double>& w = particles.normalizedWeights();  // the fast path above needs none
  std::vector<double> cell_weight(keys.size(), 0.0);
  for (size_t i = 0; i < n; ++i) cell_weight[cell_of_particle[i]] += w[i];
  // Connected components over the 3 × 3 × 3 × 3 neighbourhood (yaw wraps around).
  std::vector<int> component(keys.size(), -1);
  std::vector<double> component_weight;
  std::vector<size_t> stack;
  for (size_t seed = 0; seed < keys.size(); ++seed) {
    if (component[seed] >= 0) continue;
    const int label = static_cast<int>(component_weight.size());
    component_weight.push_back(0.0);
    component[seed] = label;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const size_t c = stack.back();
      stack.pop_back();
      component_weight[static_cast<size_t>(label)] += cell_weight[c];
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz)
            for (int dyaw = -1; dyaw <= 1; ++dyaw) {
              const Key& k = keys[c];
              const Key neighbour{k[0] + dx, k[1] + dy, k[2] + dz, (k[3] + dyaw + yaw_cells) % yaw_cells};
              const int64_t cell = find(neighbour);
              if (cell >= 0 && component[size_t(cell)] < 0) {
                component[size_t(cell)] = label;
                stack.push_back(size_t(cell));
              }
            }
    }
  }
  const size_t best = static_cast<size_t>(
      std::max_element(component_weight.begin(), component_weight.end()) - component_weight.begin());
  for (double cw : component_weight) out.hypotheses += cw >= 0.01;
  std::vector<size_t> members;
  for (size_t i = 0; i < n; ++i)
    if (component[cell_of_particle[i]] == static_cast<int>(best)) members.push_back(i);
  out.weight = component_weight[best];
  out.particles = members.size();
  out.estimate = members.size() == n ? estimatePose(particles, threads) : estimatePose(particles.subset(members), threads);
  return out;
}

mrpt::poses::CPose3DPDFParticles toMrptParticles(const ParticleSet& particles) {
  mrpt::poses::CPose3DPDFParticles pdf(particles.size());
  const double log_sum = particles.logWeightSum();
  for (size_t i = 0; i < particles.size(); ++i) {
    pdf.m_particles[i].d = particles.pose(i).toCPose3D().asTPose();
    pdf.m_particles[i].log_w = particles.logWeight(i) - log_sum;
  }
  return pdf;
}

}  // namespace hmcl::localization
