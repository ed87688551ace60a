#include "hmcl/localization/kld.hpp"

#include "hmcl/geometry/geometry.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_set>

namespace hmcl::localization {
namespace {

struct BinHash {
  size_t operator()(const std::array<int64_t, 4>& b) const {
    size_t h = 0;
    for (int64_t v : b) h = h * 1000003u ^ std::hash<int64_t>()(v);
    return h;
  }
};

}  // namespace

KldParams KldParams::fromConfig(const Config& c) {
  KldParams p;
  p.enabled = c.get<bool>("enabled", p.enabled);
  p.epsilon = c.getInRange<double>("epsilon", 1e-4, 1.0, p.epsilon);
  p.delta = c.getInRange<double>("delta", 1e-6, 0.5, p.delta);
  p.bin_xy = c.getInRange<double>("bin_xy", 1e-3, 100.0, p.bin_xy);
  p.bin_yaw = c.getInRange<double>("bin_yaw", 1e-3, 7.0, p.bin_yaw);
  p.bin_z = c.getInRange<double>("bin_z", 1e-3, 100.0, p.bin_z);
  p.min_particles = c.getInRange<size_t>("min_particles", 1, 10000000, p.min_particles);
  p.max_particles = c.getInRange<size_t>("max_particles", 1, 10000000, p.max_particles);
  if (p.max_particles < p.min_particles)
    throw ConfigError(c.file() + ": key '" + c.fullKey("max_particles") + "': must be >= min_particles");
  return p;
}

double standardNormalQuantile(double p) {
  // Bisection on Φ(x) = erfc(-x/√2)/2: exact to double precision after ~60 halvings.
  double lo = -40, hi = 40;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double kldBound(size_t occupied_bins, double epsilon, double delta) {
  if (occupied_bins <= 1) return 0.0;
  const double k1 = static_cast<double>(occupied_bins - 1), a = 2.0 / (9.0 * k1);
  const double b = 1.0 - a + std::sqrt(a) * standardNormalQuantile(1.0 - delta);
  return k1 / (2.0 * epsilon) * b * b * b;
}

size_t kldResample(ParticleSet& particles, const KldParams& params, mrpt::random::CRandomGenerator& rng) {
  const std::vector<double> w = particles.normalizedWeights();
  std::vector<double> cdf(w.size());
  double sum = 0;
  for (size_t i = 0; i < w.size(); ++i) cdf[i] = sum += w[i];
  std::unordered_set<std::array<int64_t, 4>, BinHash> bins;
  std::vector<size_t> indices;
  double bound = 0;
  while (indices.size() < params.max_particles &&
         (indices.size() < params.min_particles || static_cast<double>(indices.size()) < bound)) {
    const double u = rng.drawUniform(0.0, sum);
    const size_t i =
        std::min(w.size() - 1, static_cast<size_t>(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin()));
    indices.push_back(i);
    const Pose& p = particles.pose(i);
    const std::array<int64_t, 4> bin = {geometry::saturatedFloor(p.position.x() / params.bin_xy),
                                        geometry::saturatedFloor(p.position.y() / params.bin_xy),
                                        geometry::saturatedFloor((p.yaw() + M_PI) / params.bin_yaw),
                                        geometry::saturatedFloor(p.position.z() / params.bin_z)};
    if (bins.insert(bin).second) bound = std::ceil(kldBound(bins.size(), params.epsilon, params.delta));
  }
  particles.select(indices);
  return bins.size();
}

}  // namespace hmcl::localization
