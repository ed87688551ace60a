// A filter from configuration: `filter:` (LocalizerParams), `motion:` (MotionModelParams and its
// `learn_drift:` DriftLearningParams),
// `observation:` (a list of terms, each built by its registered type) and `sensors:` (beam
// selection and max_range per range sensor the terms name).
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/localization/localizer.hpp"

#include <memory>
#include <vector>

namespace hmcl::localization {

struct FilterSetup {
  LocalizerParams params;
  MotionModelParams motion;
  DriftLearningParams drift;                         // motion.learn_drift
  std::vector<std::shared_ptr<const ObservationTerm>> terms;
  std::vector<SensorConfig> sensors;                 // the range sensors the terms use
  std::shared_ptr<const observation::HeightModel> ground;  // null without a map

  std::unique_ptr<Localizer> makeLocalizer() const;
  const SensorConfig* sensor(const std::string& name) const;
};

// `map` may be null when no term needs one. Sensors whose `keep_max_range` is not configured
// keep max-range readings exactly when a term on them scores them (ray casting does).
FilterSetup buildFilter(const Config& config, const map::OccupancyMap* map);

}  // namespace hmcl::localization
