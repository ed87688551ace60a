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

// Σ_k log p(beam_k | map, particle ⊕ sensor_in_torso) over the beams of one sensor's scan.
class RangeTerm : public ObservationTerm {
 public:
  RangeTerm(std::string type, std::string sensor, std::shared_ptr<const observation::RangeModel> model,
            bool uses_max_range = false);
  std::string name() const override { return type_ + "(" + sensor_ + ")"; }
  bool applies(const Measurement& m) const override;
  void logLikelihoods(const ParticleSet& particles, size_t begin, size_t end, const Measurement& m,
                      TermScratch& scratch, double* out) const override;
  size_t readings(const Measurement& m) const override;
  double relativeCost(const Measurement& m) const override;
  size_t consistentReadings(const Pose& pose, const Measurement& m, size_t& scored) const override;
  void learnAtEstimate(const Pose& pose, const Measurement& m) const override;
  std::string learnedSummary() const override { return model_->learnedSummary(); }
  bool usesMaxRangeReadings() const override { return uses_max_range_; }
  const observation::RangeModel& model() const { return *model_; }
  const std::string& sensor() const { return sensor_; }

 private:
  std::string type_, sensor_;
  std::shared_ptr<const observation::RangeModel> model_;
  bool uses_max_range_;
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
