#include "hmcl/observation/raycast_model.hpp"

#include <algorithm>
#include <cmath>

namespace hmcl::observation {

RaycastModel::RaycastModel(const map::OccupancyMap& map, const RaycastParams& params)
    : params_(params), grid_(std::make_shared<const map::OccupancyGrid>(map)) {
  const double sum = params_.z_hit + params_.z_short + params_.z_max + params_.z_rand;
  params_.z_hit /= sum, params_.z_short /= sum, params_.z_max /= sum, params_.z_rand /= sum;
  surface_offset_ = float(params_.surface_offset >= 0 ? params_.surface_offset : map.resolution() / 2);
}

double RaycastModel::logLikelihoodOfRange(float measured, bool is_max_range, float expected) const {
  const RaycastParams& q = params_;
  const double z = is_max_range ? q.max_range : double(measured), zs = expected;
  const double e = (z - zs) / q.sigma_hit;
  double p = q.z_hit * std::exp(-0.5 * e * e) / (std::sqrt(2 * M_PI) * q.sigma_hit);
  if (is_max_range) {
    p += q.z_max;
  } else {
    p += q.z_rand / q.max_range;
    if (z <= zs && zs > 0)
      p += q.z_short * q.lambda_short * std::exp(-q.lambda_short * z) / (1 - std::exp(-q.lambda_short * zs));
  }
  return std::log(std::max(p, 1e-300));
}

void RaycastModel::logLikelihoods(const Eigen::Isometry3f* sensor_in_map, size_t num_particles, const Beams& beams,
                                  double* out) const {
  const float max_range = float(params_.max_range);
  const double tempering = beamTempering(params_.effective_beams, beams.size());
  for (size_t i = 0; i < num_particles; ++i) {
    const Eigen::Matrix3f rotation = sensor_in_map[i].linear();
    const Eigen::Vector3f origin = sensor_in_map[i].translation();
    double sum = 0;
    for (size_t k = 0; k < beams.size(); ++k) {
      const map::RayHit hit = grid_->castRay(origin, rotation * beams.directions[k], max_range);
      const float expected = hit.hit ? std::min(max_range, hit.range + surface_offset_) : hit.range;
      sum += logLikelihoodOfRange(beams.ranges[k], beams.max_range[k] != 0, expected);
    }
    out[i] = tempering * sum;
  }
}

double beamTempering(double effective_beams, size_t num_beams) {
  if (!(effective_beams > 0) || double(num_beams) <= effective_beams) return 1.0;
  return effective_beams / double(num_beams);
}

}  // namespace hmcl::observation
