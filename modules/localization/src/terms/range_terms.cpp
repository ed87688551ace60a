// [raycast] and [endpoint]: a range model on one sensor's beams.
#include "hmcl/localization/terms.hpp"
#include "hmcl/map/occupancy_map.hpp"
#include "hmcl/observation/endpoint_model.hpp"
#include "hmcl/observation/raycast_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace hmcl::localization {

BeamSkipping BeamSkipping::fromConfig(const Config& item) {
  BeamSkipping s;
  s.enabled = item.get<bool>("beam_skip", s.enabled);
  s.threshold = item.getInRange<double>("beam_skip_threshold", 0.0, 1.0, s.threshold);
  s.max_fraction = item.getInRange<double>("beam_skip_max_fraction", 0.0, 1.0, s.max_fraction);
  s.particles = item.getInRange<int>("beam_skip_particles", 1, 1 << 20, s.particles);
  return s;
}

RangeTerm::RangeTerm(std::string type, std::string sensor, std::shared_ptr<const observation::RangeModel> model,
                     bool uses_max_range, BeamSkipping skipping)
    : type_(std::move(type)),
      sensor_(std::move(sensor)),
      model_(std::move(model)),
      uses_max_range_(uses_max_range),
      skipping_(skipping) {}

const observation::Beams& RangeTerm::scoredBeams(const Measurement& m) const {
  const RangeReading& r = *m.range(sensor_);
  return skipped_any_ && kept_utime_ == m.utime ? kept_ : r.beams;
}

void RangeTerm::prepare(const ParticleSet& particles, const Measurement& m, bool tracking) const {
  skipped_any_ = false;
  const RangeReading* r = m.range(sensor_);
  if (!skipping_.enabled || !tracking || !r || r->beams.size() == 0 || particles.size() == 0) return;
  const observation::Beams& beams = r->beams;
  const size_t n = particles.size(), samples = std::min(n, size_t(skipping_.particles));
  const double needed = skipping_.threshold * double(samples);
  std::vector<uint32_t> agreeing(beams.size(), 0);
  // A beam is tested until enough particles agree with it (kept) or too few are left to (skipped):
  // a scan the map explains is decided after `needed` particles, not all `samples`.
  std::vector<uint8_t> agrees(beams.size()), pending(beams.size(), 1);
  for (size_t s = 0; s < samples; ++s) {
    const size_t i = s * n / samples;
    model_->beamAgreement((particles.pose(i).isometry() * r->sensor_in_torso).cast<float>(), beams, agrees.data(),
                          pending.data());
    const double left = double(samples - s - 1);
    bool any = false;
    for (size_t k = 0; k < beams.size(); ++k) {
      if (!pending[k]) continue;
      agreeing[k] += agrees[k];
      pending[k] = double(agreeing[k]) < needed && double(agreeing[k]) + left >= needed;
      any = any || pending[k];
    }
    if (!any) break;
  }
  size_t skip = 0;
  for (size_t k = 0; k < beams.size(); ++k) skip += double(agreeing[k]) < needed;
  beams_judged_ += beams.size();
  if (skip == 0) return;
  if (double(skip) > skipping_.max_fraction * double(beams.size())) {
    ++scans_all_kept_;
    return;
  }
  beams_skipped_ += skip;
  last_skipped_ = skip;
  kept_ = beams;
  if (kept_.weights.empty()) kept_.weights.assign(beams.size(), 1.f);
  for (size_t k = 0; k < beams.size(); ++k)
    if (double(agreeing[k]) < needed) kept_.weights[k] = 0.f;
  kept_utime_ = m.utime;
  skipped_any_ = true;
}

std::string RangeTerm::learnedSummary() const {
  std::string text = model_->learnedSummary();
  if (!skipping_.enabled) return text;
  char skipped[160];
  std::snprintf(skipped, sizeof skipped, "%sbeams skipped %.1f %% of %zu (all kept in %zu scans: cloud off the map)",
                text.empty() ? "" : "; ", beams_judged_ ? 100.0 * double(beams_skipped_) / double(beams_judged_) : 0.0,
                beams_judged_, scans_all_kept_);
  return text + skipped;
}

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
  model_->logLikelihoods(scratch.sensor_poses.data(), end - begin, scoredBeams(m), out);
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
  return std::make_unique<RangeTerm>("raycast", sensor.name, std::move(model), /*uses_max_range=*/true,
                                     BeamSkipping::fromConfig(item));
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
  return std::make_unique<RangeTerm>("endpoint", sensor.name, std::move(model), /*uses_max_range=*/false,
                                     BeamSkipping::fromConfig(item));
}

}  // namespace hmcl::localization
