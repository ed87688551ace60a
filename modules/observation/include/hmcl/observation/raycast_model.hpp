// Beam (ray-casting) model: measured vs expected range in the map, Thrun/Burgard/Fox ch. 6.
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/map/occupancy_grid.hpp"
#include "hmcl/map/occupancy_map.hpp"
#include "hmcl/observation/range_model.hpp"

#include <atomic>
#include <memory>
#include <optional>
#include <vector>

namespace hmcl::observation {

struct RaycastParams {
  double sigma_hit = 0.05;    // std. dev. of the measured around the expected range [m]
  double lambda_short = 1.0;  // rate of the exponential for unexpected short readings [1/m]
  double z_hit = 0.8, z_short = 0.1, z_max = 0.05, z_rand = 0.05;  // mixture weights (normalized to sum 1)
  double max_range = 5.6;  // [m]: rays are cast this far; readings at max_range are "max" readings
  // Added to the range where a ray enters an occupied cell [m]; < 0: half the map resolution. A
  // surface lies anywhere inside its cell, on average at the centre, not on the entry face.
  double surface_offset = -1;
  // Learn the offset from the scans at the tracked estimate (surface_offset is the start value).
  // How deep a surface lies behind the first occupied cell's face depends on how the map was made:
  // half a cell for a map voxelized from exact geometry, more for a map built from noisy scans, whose
  // surfaces grow towards the free side (docs/localization.md, "Where the surface is").
  bool learn_surface_offset = true;
  // Correlated beams count as this many independent ones: the scan's summed log-likelihood is
  // scaled by min(1, effective_beams / beams used); 0: off (every beam independent evidence).
  // 10 by default: measured on the real log, the mismatch worlds and the clean sim
  // (docs/localization.md, "Correlated beams").
  double effective_beams = 10;
  // Reads the `raycast:` section of `config` if it has one, else `config` itself is the section.
  static RaycastParams fromConfig(const hmcl::Config& config);
};

// p(z | z*) = z_hit N(z; z*, sigma_hit) + z_short lambda e^(-lambda z) / (1 - e^(-lambda z*)) [z <= z*]
//           + z_max [z is a max-range reading] + z_rand / max_range [z < max_range],
// z* = range to the first occupied cell along the beam (max_range if none), from a DDA over the
// map's occupancy bit grid.
class RaycastModel : public RangeModel {
 public:
  RaycastModel(const map::OccupancyMap& map, const RaycastParams& params);

  void logLikelihoods(const Eigen::Isometry3f* sensor_in_map, size_t num_particles, const Beams& beams,
                      double* out) const override;
  double relativeCostPerBeam() const override { return 50.0; }  // a packet cast is ~50x a field lookup
  size_t consistentBeams(const Eigen::Isometry3f& sensor_in_map, const Beams& beams, size_t& scored) const override;
  void beamAgreement(const Eigen::Isometry3f& sensor_in_map, const Beams& beams, uint8_t* agrees,
                     const uint8_t* pending = nullptr) const override;
  // With learn_surface_offset: one scan at the tracked estimate updates the surface offset (see
  // surfaceOffsetOfScan). Not concurrent with logLikelihoods: the filter calls it between updates.
  void learnAtEstimate(const Eigen::Isometry3f& sensor_in_map, const Beams& beams) const override;
  // The offset b of one scan by least squares over the beams that hit within 3 σ + one cell of
  // the current offset: z - z_entry = b + u·d, with u the beam's direction in the map and d a
  // translation error of the pose (which the fit separates from b, so a slightly wrong estimate
  // does not bias it). Empty when fewer than 20 beams qualify or they do not separate b from d.
  std::optional<double> surfaceOffsetOfScan(const Eigen::Isometry3f& sensor_in_map, const Beams& beams) const;
  float surfaceOffset() const { return surface_offset_.load(std::memory_order_relaxed); }
  std::string learnedSummary() const override;
  // log p(z | z*) for one beam.
  double logLikelihoodOfRange(float measured, bool is_max_range, float expected) const;

  const map::OccupancyGrid& grid() const { return *grid_; }
  const RaycastParams& params() const { return params_; }

 private:
  RaycastParams params_;
  std::shared_ptr<const map::OccupancyGrid> grid_;
  // Mutable so that a const, shared model can learn between updates; atomic so that a reader on
  // another thread never sees a torn value.
  mutable std::atomic<float> surface_offset_{0};
  mutable std::atomic<int> learned_scans_{0};
  float min_offset_ = 0, max_offset_ = 0;
  // consistentBeams: the cell offsets whose centre can lie within the largest radius the
  // (learned) surface offset allows of a point in cell (0, 0, 0), nearest first; empty when that
  // reach exceeds kMaxNearReach (the plain cube search then).
  static constexpr int kMaxNearReach = 15;
  std::vector<Eigen::Vector3i> near_offsets_;
};

}  // namespace hmcl::observation
