// Range models: per particle, the summed log-likelihood of all beams of one scan.
#pragma once

#include "hmcl/observation/beams.hpp"

#include <Eigen/Geometry>

#include <cstddef>

namespace hmcl::observation {

class RangeModel {
 public:
  virtual ~RangeModel() = default;
  // out[i] = sum over beams of log p(beam | map, sensor pose i), finite (never -inf or NaN).
  // Const and thread-safe: callers may split the particles over threads and pass sub-ranges.
  virtual void logLikelihoods(const Eigen::Isometry3f* sensor_in_map, size_t num_particles, const Beams& beams,
                              double* out) const = 0;
  // Rough cost of one particle-beam relative to a field lookup (1): callers use it to decide
  // whether splitting the work over threads pays.
  virtual double relativeCostPerBeam() const { return 1.0; }
};

}  // namespace hmcl::observation
