// Reading the models' parameters from config.
#include "hmcl/observation/attitude_model.hpp"
#include "hmcl/observation/endpoint_model.hpp"
#include "hmcl/observation/height_model.hpp"
#include "hmcl/observation/raycast_model.hpp"

namespace hmcl::observation {
namespace {

Config sectionNamed(const Config& config, const std::string& name) {
  return config.has(name) ? config.section(name) : config;
}

void requirePositiveSum(const Config& c, double sum, const std::string& keys) {
  if (!(sum > 0)) throw ConfigError(c.file() + ": " + c.fullKey(keys) + ": mixture weights must not all be 0");
}

}  // namespace

EndpointParams EndpointParams::fromConfig(const Config& root) {
  const Config c = sectionNamed(root, "endpoint");
  EndpointParams p;
  p.sigma = c.getInRange<double>("sigma", 1e-4, 10.0, p.sigma);
  p.z_hit = c.getInRange<double>("z_hit", 0.0, 1.0, p.z_hit);
  p.z_rand = c.getInRange<double>("z_rand", 0.0, 1.0, p.z_rand);
  p.max_range = c.getInRange<double>("max_range", 0.1, 1e3, p.max_range);
  p.max_distance = c.getInRange<double>("max_distance", 0.01, 100.0, p.max_distance);
  p.surface_offset = c.getInRange<double>("surface_offset", -1.0, 10.0, p.surface_offset);
  p.dense_max_mb = c.getInRange<double>("dense_max_mb", 0.0, 1e6, p.dense_max_mb);
  p.show_progress = c.get<bool>("show_progress", p.show_progress);
  p.effective_beams = c.getInRange<double>("effective_beams", 0.0, 1e6, p.effective_beams);
  requirePositiveSum(c, p.z_hit + p.z_rand, "z_hit");
  if (p.max_distance < 3 * p.sigma) {
    throw ConfigError(c.file() + ": " + c.fullKey("max_distance") + " must be at least 3 * sigma (" +
                      std::to_string(3 * p.sigma) + "), else the field cuts the Gaussian off");
  }
  return p;
}

RaycastParams RaycastParams::fromConfig(const Config& root) {
  const Config c = sectionNamed(root, "raycast");
  RaycastParams p;
  p.sigma_hit = c.getInRange<double>("sigma_hit", 1e-4, 10.0, p.sigma_hit);
  p.lambda_short = c.getInRange<double>("lambda_short", 1e-3, 1e3, p.lambda_short);
  p.z_hit = c.getInRange<double>("z_hit", 0.0, 1.0, p.z_hit);
  p.z_short = c.getInRange<double>("z_short", 0.0, 1.0, p.z_short);
  p.z_max = c.getInRange<double>("z_max", 0.0, 1.0, p.z_max);
  p.z_rand = c.getInRange<double>("z_rand", 0.0, 1.0, p.z_rand);
  p.max_range = c.getInRange<double>("max_range", 0.1, 1e3, p.max_range);
  p.surface_offset = c.getInRange<double>("surface_offset", -1.0, 10.0, p.surface_offset);
  p.learn_surface_offset = c.get<bool>("learn_surface_offset", p.learn_surface_offset);
  p.effective_beams = c.getInRange<double>("effective_beams", 0.0, 1e6, p.effective_beams);
  requirePositiveSum(c, p.z_hit + p.z_short + p.z_max + p.z_rand, "z_hit");
  return p;
}

HeightParams HeightParams::fromConfig(const Config& root) {
  const Config c = sectionNamed(root, "height");
  HeightParams p;
  p.sigma = c.getInRange<double>("sigma", 1e-4, 10.0, p.sigma);
  p.min_headroom = c.getInRange<double>("min_headroom", 0.0, 10.0, p.min_headroom);
  p.hole_fill_radius = c.getInRange<double>("hole_fill_radius", 0.0, 5.0, p.hole_fill_radius);
  p.no_ground_sigmas = c.getInRange<double>("no_ground_sigmas", 0.0, 100.0, p.no_ground_sigmas);
  p.surface_offset = c.getInRange<double>("surface_offset", -1.0, 10.0, p.surface_offset);
  return p;
}

AttitudeParams AttitudeParams::fromConfig(const Config& root) {
  const Config c = sectionNamed(root, "attitude");
  AttitudeParams p;
  p.sigma_roll = c.getInRange<double>("sigma_roll", 1e-5, 10.0, p.sigma_roll);
  p.sigma_pitch = c.getInRange<double>("sigma_pitch", 1e-5, 10.0, p.sigma_pitch);
  return p;
}

}  // namespace hmcl::observation
