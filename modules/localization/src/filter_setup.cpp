#include "hmcl/localization/filter_setup.hpp"

#include "hmcl/localization/terms.hpp"
#include "hmcl/map/occupancy_map.hpp"

#include <cmath>

namespace hmcl::localization {

std::unique_ptr<Localizer> FilterSetup::makeLocalizer() const {
  return std::make_unique<Localizer>(params, MotionModel(motion), terms, ground, drift);
}

const SensorConfig* FilterSetup::sensor(const std::string& name) const {
  for (const SensorConfig& s : sensors)
    if (s.name == name) return &s;
  return nullptr;
}

FilterSetup buildFilter(const Config& config, const map::OccupancyMap* map) {
  FilterSetup setup;
  setup.params = LocalizerParams::fromConfig(config.sectionOrEmpty("filter"));
  setup.motion = MotionModelParams::fromConfig(config.sectionOrEmpty("motion"));
  setup.drift = DriftLearningParams::fromConfig(config.sectionOrEmpty("motion"));
  if (setup.params.map_sigma < 0) setup.params.map_sigma = map ? map->resolution() / std::sqrt(24.0) : 0.0;
  if (setup.params.planar)  // one switch: a planar robot's z, roll and pitch are not sampled
    setup.motion.z_noise_per_m = setup.motion.roll_noise_per_m = setup.motion.pitch_noise_per_m = 0;
  TermBuildContext context(config, map);
  std::vector<std::pair<std::string, bool>> max_range_use;  // (sensor, a term scores max-range readings)
  if (config.has("observation")) {
    for (const Config& item : config.sectionList("observation")) {
      std::shared_ptr<const ObservationTerm> term = makeObservationTerm(item, context);
      if (const auto* range = dynamic_cast<const RangeTerm*>(term.get()))
        max_range_use.emplace_back(range->sensor(), range->usesMaxRangeReadings());
      setup.terms.push_back(std::move(term));
    }
  }
  for (SensorConfig& s : context.sensors()) {
    if (s.keep_max_range_configured) continue;
    s.beams.keep_max_range = false;
    for (const auto& [sensor, uses] : max_range_use) s.beams.keep_max_range |= sensor == s.name && uses;
  }
  setup.sensors = context.sensors();
  // The ground for global localization and recovery: the height term's model, else a default one.
  for (const auto& t : setup.terms)
    if (const auto* h = dynamic_cast<const HeightTerm*>(t.get())) setup.ground = h->modelPointer();
  if (!setup.ground && map)
    setup.ground = std::make_shared<const observation::HeightModel>(
        *map, observation::HeightParams::fromConfig(Config::fromString("{}")));
  return setup;
}

}  // namespace hmcl::localization
