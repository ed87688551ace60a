// The library's observation terms (config types in brackets): a range model on one sensor
// [raycast, endpoint], torso height [height], IMU roll/pitch [attitude].
#pragma once

#include "hmcl/localization/observation_term.hpp"
#include "hmcl/observation/attitude_model.hpp"
#include "hmcl/observation/height_model.hpp"
#include "hmcl/observation/range_model.hpp"

#include <memory>
#include <string>

namespace hmcl::localization {

// Beam skipping (nav2 AMCL's): a beam that disagrees with the map (the model's beamAgreement
// test) for most particles is taken to see something unmapped, and left out of this update's
// weights, so that it neither drags the cloud nor counts in the scan's N for tempering. Judged on
// `particles` particles evenly spread over the cloud; a beam is kept when at least `threshold` of
// them agree. When more than `max_fraction` of the beams would go, the cloud rather than the map
// is wrong: all are kept. Only while tracking with nothing suspicious: in a multimodal cloud
// (global search) most particles are wrong, and the beams that only the right hypothesis explains
// would be skipped; a wrong cloud would hide the evidence against it.
struct BeamSkipping {
  bool enabled = false;
  double threshold = 0.3;
  double max_fraction = 0.9;
  int particles = 16;
  // Keys beam_skip, beam_skip_threshold, beam_skip_max_fraction, beam_skip_particles of a term item.
  static BeamSkipping fromConfig(const Config& item);
};

// Σ_k log p(beam_k | map, particle ⊕ sensor_in_torso) over the beams of one sensor's scan.
class RangeTerm : public ObservationTerm {
 public:
  RangeTerm(std::string type, std::string sensor, std::shared_ptr<const observation::RangeModel> model,
            bool uses_max_range = false, BeamSkipping skipping = {});
  void prepare(const ParticleSet& particles, const Measurement& m, bool tracking) const override;
  std::string name() const override { return type_ + "(" + sensor_ + ")"; }
  bool applies(const Measurement& m) const override;
  void logLikelihoods(const ParticleSet& particles, size_t begin, size_t end, const Measurement& m,
                      TermScratch& scratch, double* out) const override;
  size_t readings(const Measurement& m) const override;
  double relativeCost(const Measurement& m) const override;
  size_t consistentReadings(const Pose& pose, const Measurement& m, size_t& scored) const override;
  void learnAtEstimate(const Pose& pose, const Measurement& m) const override;
  std::string learnedSummary() const override;
  bool usesMaxRangeReadings() const override { return uses_max_range_; }
  const observation::RangeModel& model() const { return *model_; }
  // Beams the last prepare left out (0 when it kept all).
  size_t skippedBeams() const { return skipped_any_ ? last_skipped_ : 0; }
  // The beams logLikelihoods scores for `m`: the scan, or the one prepare made with skipped beams weighted 0.
  const observation::Beams& scoredBeams(const Measurement& m) const;
  const std::string& sensor() const { return sensor_; }

 private:
  std::string type_, sensor_;
  std::shared_ptr<const observation::RangeModel> model_;
  bool uses_max_range_;
  BeamSkipping skipping_;
  // Set by prepare for the logLikelihoods calls that follow: the scan with skipped beams weighted 0.
  mutable observation::Beams kept_;
  mutable bool skipped_any_ = false;
  mutable int64_t kept_utime_ = 0;  // the measurement kept_ belongs to
  mutable size_t last_skipped_ = 0;
  mutable size_t beams_judged_ = 0, beams_skipped_ = 0, scans_all_kept_ = 0;
};

// log N(torso height above the ground below the particle − measured torso height; σ).
class HeightTerm : public ObservationTerm {
 public:
  explicit HeightTerm(std::shared_ptr<const observation::HeightModel> model) : model_(std::move(model)) {}
  std::string name() const override { return "height"; }
  bool applies(const Measurement& m) const override { return m.torso_height.has_value(); }
  void logLikelihoods(const ParticleSet& particles, size_t begin, size_t end, const Measurement& m,
                      TermScratch& scratch, double* out) const override;
  const std::shared_ptr<const observation::HeightModel>& modelPointer() const { return model_; }

 private:
  std::shared_ptr<const observation::HeightModel> model_;
};

// IMU roll and pitch against the particle's.
class AttitudeTerm : public ObservationTerm {
 public:
  explicit AttitudeTerm(const observation::AttitudeParams& params) : model_(params) {}
  std::string name() const override { return "attitude"; }
  bool applies(const Measurement& m) const override { return m.roll_pitch.has_value(); }
  void logLikelihoods(const ParticleSet& particles, size_t begin, size_t end, const Measurement& m,
                      TermScratch& scratch, double* out) const override;

 private:
  observation::AttitudeModel model_;
};

}  // namespace hmcl::localization
