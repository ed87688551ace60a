// KLD-sampling (Fox 2003): resampling that draws as many particles as the KL-distance bound
// asks for the number of histogram bins the drawn particles occupy.
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/localization/particle_set.hpp"

#include <mrpt/random/RandomGenerators.h>

#include <cstddef>

namespace hmcl::localization {

struct KldParams {
  bool enabled = false;
  double epsilon = 0.05;        // bound on the KL distance between sample and true posterior
  double delta = 0.01;          // ... holding with probability 1 - delta
  double bin_xy = 0.1;          // [m] histogram bin size in x and y
  double bin_yaw = 0.1745;      // [rad] (10°)
  double bin_z = 0.5;           // [m]: separates the levels of a multi-level map; on one level z
                                // stays in one bin
  size_t min_particles = 100;
  size_t max_particles = 20000;
  static KldParams fromConfig(const Config& kld_section);
};

// z_{1-δ}: the upper 1 - δ quantile of the standard normal distribution.
double standardNormalQuantile(double p);
// Fox 2003, eq. 13: n = (k-1)/(2ε) · (1 - 2/(9(k-1)) + sqrt(2/(9(k-1))) z_{1-δ})³, 0 for k <= 1.
double kldBound(size_t occupied_bins, double epsilon, double delta);

// Draws particles from `particles`' weights (independent draws, as Fox's algorithm) until their
// count reaches max(min_particles, ⌈kldBound(k)⌉) for the k bins occupied so far, or
// max_particles; the drawn set replaces `particles` with equal weights. Returns k.
size_t kldResample(ParticleSet& particles, const KldParams& params, mrpt::random::CRandomGenerator& rng);

}  // namespace hmcl::localization
