// Observation terms: each maps (particles, measurement) to per-particle log-likelihoods; the
// filter sums any number of them. A measurement carries the readings of any number of sensors.
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/localization/particle_set.hpp"
#include "hmcl/observation/beams.hpp"

#include <mrpt/poses/CPose3D.h>

#include <Eigen/Geometry>

#include <any>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hmcl::map {
class OccupancyMap;
}

namespace hmcl::localization {

// The beams of one range sensor's scan, in the sensor frame, and where the sensor was.
struct RangeReading {
  std::string sensor;  // the sensor's name in the config (`sensors:`), e.g. "laser"
  Eigen::Isometry3d sensor_in_torso = Eigen::Isometry3d::Identity();
  observation::Beams beams;
};

// One synchronized measurement set at `utime`.
struct Measurement {
  int64_t utime = 0;
  mrpt::poses::CPose3D odometry;              // torso in odom at utime
  std::vector<RangeReading> ranges;           // any number of range sensors (may be none)
  std::optional<double> torso_height;         // [m] from kinematics
  std::optional<Eigen::Vector2d> roll_pitch;  // [rad] torso roll and pitch from the IMU
  std::map<std::string, std::any> extra;      // data for terms defined outside the library

  const RangeReading* range(const std::string& sensor) const;
};

// Per-thread scratch the filter lends to terms (reused across updates, never shared by threads).
struct TermScratch {
  std::vector<Eigen::Isometry3f> sensor_poses;
  std::vector<double> values;
};

// When a term weighs the particles (an observation item's `when:` key): always, only while the
// filter searches globally (GLOBAL), or only while it tracks (TRACKING and LOST). A ray-casting
// configuration searches with the likelihood field: docs/localization.md, "Global search".
enum class TermWhen { Always, Global, Tracking };

class ObservationTerm {
 public:
  virtual ~ObservationTerm() = default;
  TermWhen when = TermWhen::Always;  // set from the item's `when:` by makeObservationTerm
  // For reports and messages, e.g. "raycast(laser)".
  virtual std::string name() const = 0;
  // Whether `m` carries what this term scores; if not, the term is skipped for this update.
  virtual bool applies(const Measurement& m) const = 0;
  // Once per update, before the filter's own cloud is weighed by `m`, on one thread: a term may
  // look at the whole cloud first (beam skipping). Other particle sets weighed by the same `m`
  // afterwards (a recovery probe) are scored as the cloud was. `tracking`: the filter tracks (one
  // hypothesis) and nothing is suspicious; false during a global search, while LOST, or while a
  // recovery probe runs. Default: nothing.
  virtual void prepare(const ParticleSet& /*particles*/, const Measurement& /*m*/, bool /*tracking*/) const {}
  // out[i - begin] = log p(m | particle i) for i in [begin, end), finite. Called concurrently on
  // disjoint ranges (const, thread-safe); each call sees the whole measurement (all beams).
  virtual void logLikelihoods(const ParticleSet& particles, size_t begin, size_t end, const Measurement& m,
                              TermScratch& scratch, double* out) const = 0;
  // Once all ranges are done: may revise the whole array (out[0 .. n)) with all particles in view,
  // e.g. to temper or to reject beams no particle explains. Default: nothing.
  virtual void finish(const ParticleSet& /*particles*/, const Measurement& /*m*/, double* /*out*/) const {}
  // Independent readings (beams) scored in `m`: the filter's per-beam figures divide by their sum.
  virtual size_t readings(const Measurement& /*m*/) const { return 0; }
  // Cost of one particle relative to one distance-field lookup: whether threads pay.
  virtual double relativeCost(const Measurement& /*m*/) const { return 1.0; }
  // Of this term's readings in `m`, how many agree with the map at `pose` (the localization-quality
  // figure at the estimate); `scored` gets the number judged. Default: none judged.
  virtual size_t consistentReadings(const Pose& /*pose*/, const Measurement& /*m*/, size_t& scored) const {
    scored = 0;
    return 0;
  }
  // Once per correction while the filter tracks and its estimate agrees with the map: terms that
  // calibrate themselves from the data (the ray-casting surface offset) learn from `m` at `pose`.
  // Called between updates, never concurrently with logLikelihoods. Default: nothing.
  virtual void learnAtEstimate(const Pose& /*pose*/, const Measurement& /*m*/) const {}
  // What the term learned so far, for a run's summary ("" if it learns nothing).
  virtual std::string learnedSummary() const { return ""; }
  // Range terms that score max-range readings: their sensor keeps them unless configured otherwise.
  virtual bool usesMaxRangeReadings() const { return false; }
};

// A range sensor as the observation terms see it: its name, beam selection and range limits.
struct SensorConfig {
  std::string name;
  observation::BeamFilter beams;  // beams.max_range is the sensor's one max_range
  bool keep_max_range_configured = false;
};

// What a term factory gets besides its own config item.
class TermBuildContext {
 public:
  // `root`: the whole configuration (sensors are read from its `sensors:` section on first use).
  TermBuildContext(const Config& root, const map::OccupancyMap* map) : root_(root), map_(map) {}
  // The map; throws ConfigError naming `item` when there is none.
  const map::OccupancyMap& map(const Config& item) const;
  // The sensor named by the item's `sensor:` key, read from `sensors.<name>` (beam selection and
  // range limits) on first use; ConfigError naming the key when it is missing.
  SensorConfig& sensor(const Config& item);
  // The sensors the terms asked for, in order of first use.
  const std::vector<SensorConfig>& sensors() const { return sensors_; }
  std::vector<SensorConfig>& sensors() { return sensors_; }
  // A model shared by all terms that ask with the same key (one field or grid per map).
  template <class T>
  std::shared_ptr<const T> shared(const std::string& key, const std::function<std::shared_ptr<const T>()>& make) {
    auto& slot = shared_[key];
    if (!slot.has_value()) slot = std::shared_ptr<const T>(make());
    return std::any_cast<std::shared_ptr<const T>>(slot);
  }

 private:
  Config root_;
  const map::OccupancyMap* map_;
  std::vector<SensorConfig> sensors_;
  std::map<std::string, std::any> shared_;
};

// Builds a term from its config item (the mapping in the `observation:` list, `type` already read).
using TermFactory = std::function<std::unique_ptr<ObservationTerm>(const Config& item, TermBuildContext& context)>;

// Adds a term type; throws std::invalid_argument if `type` is taken.
void registerObservationTerm(const std::string& type, TermFactory factory);
// The registered types, sorted.
std::vector<std::string> observationTermTypes();
// The term for one `observation:` item (by its `type:`); ConfigError for an unknown type.
std::unique_ptr<ObservationTerm> makeObservationTerm(const Config& item, TermBuildContext& context);

}  // namespace hmcl::localization
