// Endpoint (likelihood field) model on a precomputed 3D distance field.
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/map/distance_field.hpp"
#include "hmcl/map/occupancy_map.hpp"
#include "hmcl/observation/range_model.hpp"

#include <array>
#include <memory>

namespace hmcl::observation {

struct EndpointParams {
  double sigma = 0.05;         // std. dev. of the endpoint's distance to the closest obstacle [m]
  double z_hit = 0.9;          // weight of the Gaussian part
  double z_rand = 0.1;         // weight of the uniform part, density 1 / max_range
  double max_range = 5.6;      // [m], for the uniform density
  double max_distance = 1.0;   // distance field extent [m]; beyond, the Gaussian part counts as 0
  double surface_offset = -1;  // subtracted from field distances [m]; < 0: half the map resolution when
                               // they are to cell centres (voxel maps), 0 for point-cloud maps
  double dense_max_mb = 256;   // larger fields are block-sparse
  bool show_progress = false;  // progress bar while building the field
  // Correlated beams count as this many independent ones: the scan's summed log-likelihood is
  // scaled by min(1, effective_beams / beams used); 0: off (every beam independent evidence).
  // 0 by default: how correlated the endpoints are depends on the sensor (a planar laser's beams along
  // one wall, against a voxelized depth cloud); the laser configurations set it (docs/localization.md).
  double effective_beams = 0;
  // Reads the `endpoint:` section of `config` if it has one, else `config` itself is the section.
  static EndpointParams fromConfig(const hmcl::Config& config);
};

// log p(beam) = log(z_hit N(d; 0, sigma) + z_rand / max_range), d = max(0, c - surface_offset),
// c = distance from the beam's endpoint (sensor pose * range * direction) to the map's closest
// surface point (DistanceField: a point-cloud map's points, a voxel map's occupied cell centres).
// On voxel maps surfaces lie on average half a cell outside the centres of the cells that hold
// them, so subtracting half a cell removes that bias, and an endpoint inside an occupied cell
// has d = 0: the best likelihood. Max-range beams carry no endpoint and are skipped.
class EndpointModel : public RangeModel {
 public:
  EndpointModel(const map::OccupancyMap& map, const EndpointParams& params);
  // Shares an already built field (its max_distance is used).
  EndpointModel(std::shared_ptr<const map::DistanceField> field, const EndpointParams& params);

  void logLikelihoods(const Eigen::Isometry3f* sensor_in_map, size_t num_particles, const Beams& beams,
                      double* out) const override;
  size_t consistentBeams(const Eigen::Isometry3f& sensor_in_map, const Beams& beams, size_t& scored) const override;
  void beamAgreement(const Eigen::Isometry3f& sensor_in_map, const Beams& beams, uint8_t* agrees,
                     const uint8_t* pending = nullptr) const override;
  // log p of one beam whose endpoint lies at distance c from the closest occupied cell centre.
  double logLikelihoodOfDistance(double c) const;
  double surfaceOffset() const { return surface_offset_; }

  const map::DistanceField& field() const { return *field_; }
  std::shared_ptr<const map::DistanceField> fieldPointer() const { return field_; }
  const EndpointParams& params() const { return params_; }

 private:
  EndpointParams params_;
  std::shared_ptr<const map::DistanceField> field_;
  double surface_offset_;
  std::array<float, 256> table_;  // log p per field code
};

}  // namespace hmcl::observation
