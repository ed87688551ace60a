#include "hmcl/observation/endpoint_model.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace hmcl::observation {
namespace {

std::shared_ptr<const map::DistanceField> buildField(const map::OccupancyMap& map, const EndpointParams& params) {
  map::DistanceFieldOptions options;
  options.max_distance = params.max_distance;
  options.dense_max_bytes = int64_t(params.dense_max_mb * (1 << 20));
  options.show_progress = params.show_progress;
  return std::make_shared<const map::DistanceField>(map, options);
}

// Beam endpoints in the sensor frame as SoA with their weights (if the beams have any), max-range
// beams left out.
struct Endpoints {
  std::vector<float> x, y, z, w;
  explicit Endpoints(const Beams& beams) {
    x.reserve(beams.size()), y.reserve(beams.size()), z.reserve(beams.size());
    for (size_t k = 0; k < beams.size(); ++k) {
      if (beams.max_range[k]) continue;
      const Eigen::Vector3f p = beams.ranges[k] * beams.directions[k];
      x.push_back(p.x()), y.push_back(p.y()), z.push_back(p.z());
      if (!beams.weights.empty()) w.push_back(beams.weights[k]);
    }
  }
};

}  // namespace

EndpointModel::EndpointModel(const map::OccupancyMap& map, const EndpointParams& params)
    : EndpointModel(buildField(map, params), params) {}

EndpointModel::EndpointModel(std::shared_ptr<const map::DistanceField> field, const EndpointParams& params)
    : params_(params),
      field_(std::move(field)),
      surface_offset_(params.surface_offset >= 0 ? params.surface_offset
                      : field_->toCellCentres() ? field_->geometry().resolution / 2
                                                : 0.0) {
  for (int code = 0; code < 255; ++code)
    table_[size_t(code)] = float(logLikelihoodOfDistance(field_->codeDistance(uint8_t(code))));
  table_[255] = float(logLikelihoodOfDistance(std::numeric_limits<double>::infinity()));  // beyond max_distance
}

double EndpointModel::logLikelihoodOfDistance(double c) const {
  const double d = std::max(0.0, c - surface_offset_);
  const double sigma = params_.sigma;
  const double gaussian =
      std::isfinite(d) ? std::exp(-0.5 * d * d / (sigma * sigma)) / (std::sqrt(2 * M_PI) * sigma) : 0;
  const double p = params_.z_hit * gaussian + params_.z_rand / params_.max_range;
  return std::log(std::max(p, 1e-300));  // finite even with z_rand = 0
}

void EndpointModel::logLikelihoods(const Eigen::Isometry3f* sensor_in_map, size_t num_particles, const Beams& beams,
                                   double* out) const {
  const Endpoints e(beams);
  field_->sumTable(table_.data(), sensor_in_map, num_particles, e.x.data(), e.y.data(), e.z.data(), e.x.size(), out,
                   e.w.empty() ? nullptr : e.w.data());
  double weighted = double(e.x.size());
  if (!e.w.empty()) weighted = std::accumulate(e.w.begin(), e.w.end(), 0.0);
  const double tempering = beamTempering(params_.effective_beams, weighted);
  if (tempering != 1.0)
    for (size_t i = 0; i < num_particles; ++i) out[i] *= tempering;
}

size_t EndpointModel::consistentBeams(const Eigen::Isometry3f& sensor_in_map, const Beams& beams,
                                      size_t& scored) const {
  return countAgreeingBeams(*this, sensor_in_map, beams, scored);
}

void EndpointModel::beamAgreement(const Eigen::Isometry3f& sensor_in_map, const Beams& beams, uint8_t* agrees,
                                  const uint8_t* pending) const {
  const float tolerance = float(3 * params_.sigma + surface_offset_);
  for (size_t k = 0; k < beams.size(); ++k)
    if (!pending || pending[k])
      agrees[k] = beams.max_range[k] ||
                field_->distance(sensor_in_map * (beams.ranges[k] * beams.directions[k])) <= tolerance;
}

}  // namespace hmcl::observation
