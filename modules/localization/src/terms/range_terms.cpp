// [raycast] and [endpoint]: a range model on one sensor's beams.
#include "hmcl/localization/terms.hpp"
#include "hmcl/map/occupancy_map.hpp"
#include "hmcl/observation/endpoint_model.hpp"
#include "hmcl/observation/raycast_model.hpp"

#include <cmath>
#include <sstream>

namespace hmcl::localization {

RangeTerm::RangeTerm(std::string type, std::string sensor, std::shared_ptr<const observation::RangeModel> model,
                     bool uses_max_range)
    : type_(std::move(type)), sensor_(std::move(sensor)), model_(std::move(model)), uses_max_range_(uses_max_range) {}

bool RangeTerm::applies(const Measurement& m) const {
  const RangeReading* r = m.range(sensor_);
  return r && r->beams.size() > 0;
}

size_t RangeTerm::readings(const Measurement& m) const {
  const RangeReading* r = m.range(sensor_);
  return r ? r->beams.size() : 0;
}

double RangeTerm::relativeCost(const Measurement& m) const {
  return static_cast<double>(readings(m)) * model_->relativeCostPerBeam();
}

void RangeTerm::logLikelihoods(const ParticleSet& particles, size_t begin, size_t end, const Measurement& m,
                               TermScratch& scratch, double* out) const {
  const RangeReading& r = *m.range(sensor_);
  scratch.sensor_poses.resize(end - begin);
  for (size_t i = begin; i < end; ++i)
    scratch.sensor_poses[i - begin] = (particles.pose(i).isometry() * r.sensor_in_torso).cast<float>();
  model_->logLikelihoods(scratch.sensor_poses.data(), end - begin, r.beams, out);
}

size_t RangeTerm::consistentReadings(const Pose& pose, const Measurement& m, size_t& scored) const {
  scored = 0;
  const RangeReading* r = m.range(sensor_);
  if (!r) return 0;
  return model_->consistentBeams((pose.isometry() * r->sensor_in_torso).cast<float>(), r->beams, scored);
}

void RangeTerm::learnAtEstimate(const Pose& pose, const Measurement& m) const {
  if (const RangeReading* r = m.range(sensor_))
    model_->learnAtEstimate((pose.isometry() * r->sensor_in_torso).cast<float>(), r->beams);
}

namespace {

// The sensor's max_range is the model's: a term may repeat it, but not contradict it.
double sensorMaxRange(const Config& item, const SensorConfig& sensor) {
  const double max_range = sensor.beams.max_range;
  if (item.has("max_range")) {
    const double given = item.get<double>("max_range");
    if (std::abs(given - max_range) > 1e-6) {
      std::ostringstream msg;
      msg << item.file() << ": key '" << item.fullKey("max_range") << "': " << given << " differs from sensors."
          << sensor.name << ".max_range " << max_range << " (one max_range per sensor; leave it out here)";
      throw ConfigError(msg.str());
    }
  }
  return max_range;
}

}  // namespace

std::unique_ptr<ObservationTerm> makeRaycastTerm(const Config& item, TermBuildContext& context) {
  SensorConfig& sensor = context.sensor(item);
  observation::RaycastParams params = observation::RaycastParams::fromConfig(item);
  params.max_range = sensorMaxRange(item, sensor);
  auto model = std::make_shared<const observation::RaycastModel>(context.map(item), params);
  return std::make_unique<RangeTerm>("raycast", sensor.name, std::move(model), /*uses_max_range=*/true);
}

std::unique_ptr<ObservationTerm> makeEndpointTerm(const Config& item, TermBuildContext& context) {
  SensorConfig& sensor = context.sensor(item);
  observation::EndpointParams params = observation::EndpointParams::fromConfig(item);
  params.max_range = sensorMaxRange(item, sensor);
  const map::OccupancyMap& map = context.map(item);
  // One distance field per map and field extent, shared by every endpoint term.
  std::ostringstream key;
  key << "distance_field " << params.max_distance << " " << params.dense_max_mb;
  const auto field = context.shared<map::DistanceField>(key.str(), [&] {
    return observation::EndpointModel(map, params).fieldPointer();
  });
  auto model = std::make_shared<const observation::EndpointModel>(field, params);
  return std::make_unique<RangeTerm>("endpoint", sensor.name, std::move(model));
}

}  // namespace hmcl::localization
