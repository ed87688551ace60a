// [height] and [attitude]: torso height from kinematics and roll/pitch from the IMU.
#include "hmcl/localization/terms.hpp"
#include "hmcl/map/occupancy_map.hpp"

#include <sstream>

namespace hmcl::localization {

void HeightTerm::logLikelihoods(const ParticleSet& particles, size_t begin, size_t end, const Measurement& m,
                                TermScratch&, double* out) const {
  for (size_t i = begin; i < end; ++i) out[i - begin] = model_->logLikelihood(particles.pose(i).position, *m.torso_height);
}

void AttitudeTerm::logLikelihoods(const ParticleSet& particles, size_t begin, size_t end, const Measurement& m,
                                  TermScratch&, double* out) const {
  const Eigen::Vector2d& measured = *m.roll_pitch;
  for (size_t i = begin; i < end; ++i) {
    const Eigen::Vector2d rp = particles.pose(i).rollPitch();
    out[i - begin] = model_.logLikelihood(rp.x(), rp.y(), measured.x(), measured.y());
  }
}

// The height model of `params` on the context's map, shared with the filter's ground (global
// localization, recovery) when both ask for the same parameters.
std::shared_ptr<const observation::HeightModel> sharedHeightModel(const Config& item, TermBuildContext& context,
                                                                  const observation::HeightParams& params) {
  std::ostringstream key;
  key << "height " << params.sigma << " " << params.min_headroom << " " << params.hole_fill_radius << " "
      << params.no_ground_sigmas << " " << params.surface_offset;
  const map::OccupancyMap& map = context.map(item);
  return context.shared<observation::HeightModel>(
      key.str(), [&] { return std::make_shared<const observation::HeightModel>(map, params); });
}

std::unique_ptr<ObservationTerm> makeHeightTerm(const Config& item, TermBuildContext& context) {
  return std::make_unique<HeightTerm>(sharedHeightModel(item, context, observation::HeightParams::fromConfig(item)));
}

std::unique_ptr<ObservationTerm> makeAttitudeTerm(const Config& item, TermBuildContext&) {
  return std::make_unique<AttitudeTerm>(observation::AttitudeParams::fromConfig(item));
}

}  // namespace hmcl::localization
