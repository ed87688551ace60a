#include "hmcl/localization/observation_term.hpp"

#include <algorithm>
#include <mutex>
#include <stdexcept>

namespace hmcl::localization {

#define HMCL_TERM(type, factory) std::unique_ptr<ObservationTerm> factory(const Config&, TermBuildContext&);
#include "terms/builtin_terms.def"
#undef HMCL_TERM

namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, TermFactory> factories;
  Registry() {
#define HMCL_TERM(type, factory) factories.emplace(type, factory);
#include "terms/builtin_terms.def"
#undef HMCL_TERM
  }
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

const RangeReading* Measurement::range(const std::string& sensor) const {
  for (const RangeReading& r : ranges)
    if (r.sensor == sensor) return &r;
  return nullptr;
}

const map::OccupancyMap& TermBuildContext::map(const Config& item) const {
  if (!map_) throw ConfigError(item.file() + ": '" + item.fullKey("type") + "': this term needs a map");
  return *map_;
}

SensorConfig& TermBuildContext::sensor(const Config& item) {
  const std::string name = item.get<std::string>("sensor");
  for (SensorConfig& s : sensors_)
    if (s.name == name) return s;
  if (!root_.has("sensors." + name))
    throw ConfigError(item.file() + ": key '" + item.fullKey("sensor") + "': no sensor '" + name +
                      "' under sensors: (its beam selection and max_range go there)");
  const Config section = root_.section("sensors." + name);
  SensorConfig s;
  s.name = name;
  s.beams = observation::BeamFilter::fromConfig(section);
  s.keep_max_range_configured = section.has("keep_max_range");
  sensors_.push_back(s);
  return sensors_.back();
}

void registerObservationTerm(const std::string& type, TermFactory factory) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  if (!r.factories.emplace(type, std::move(factory)).second)
    throw std::invalid_argument("observation term type '" + type + "' is already registered");
}

std::vector<std::string> observationTermTypes() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> types;
  for (const auto& [type, factory] : r.factories) types.push_back(type);
  return types;
}

std::unique_ptr<ObservationTerm> makeObservationTerm(const Config& item, TermBuildContext& context) {
  const std::string type = item.get<std::string>("type");
  TermFactory factory;
  {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    const auto it = r.factories.find(type);
    if (it != r.factories.end()) factory = it->second;
  }
  if (!factory) {
    std::string known;
    for (const auto& t : observationTermTypes()) known += (known.empty() ? "" : ", ") + t;
    throw ConfigError(item.file() + ": key '" + item.fullKey("type") + "': unknown observation term type '" + type +
                      "' (known: " + known + ")");
  }
  const std::string when = item.getChoice("when", {"always", "global", "tracking"}, "always");
  std::unique_ptr<ObservationTerm> term = factory(item, context);
  term->when = when == "global" ? TermWhen::Global : when == "tracking" ? TermWhen::Tracking : TermWhen::Always;
  return term;
}

}  // namespace hmcl::localization
