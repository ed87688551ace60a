// Range models: per particle, the summed log-likelihood of all beams of one scan.
#pragma once

#include "hmcl/observation/beams.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hmcl::observation {

class RangeModel {
 public:
  virtual ~RangeModel() = default;
  // out[i] = sum over beams of log p(beam | map, sensor pose i), times the model's beamTempering
  // factor (1 unless effective_beams is set), finite (never -inf or NaN).
  // Const and thread-safe: callers may split the particles over threads and pass sub-ranges.
  virtual void logLikelihoods(const Eigen::Isometry3f* sensor_in_map, size_t num_particles, const Beams& beams,
                              double* out) const = 0;
  // Rough cost of one particle-beam relative to a field lookup (1): callers use it to decide
  // whether splitting the work over threads pays.
  virtual double relativeCostPerBeam() const { return 1.0; }
  // Agreement of one scan with the map at one sensor pose: how many of the beams the model scores
  // read what the map predicts there within 3 σ of the model's hit part (an unmapped object, an
  // open door or a wrong pose make a beam disagree). `scored` is set to the number of beams scored.
  // The filter's localization-quality figure at its estimate. Default: no figure (scored = 0).
  virtual size_t consistentBeams(const Eigen::Isometry3f& /*sensor_in_map*/, const Beams& /*beams*/,
                                 size_t& scored) const {
    scored = 0;
    return 0;
  }
  // The same test per beam: agrees[k] = 1 if beam k agrees with the map at the pose, 0 if not;
  // max-range readings (not judged) 1. With `pending`, only beams k with pending[k] != 0 are
  // tested (agrees[k] is left alone for the others). Default: every beam 1.
  virtual void beamAgreement(const Eigen::Isometry3f& /*sensor_in_map*/, const Beams& beams, uint8_t* agrees,
                             const uint8_t* pending = nullptr) const {
    for (size_t k = 0; k < beams.size(); ++k)
      if (!pending || pending[k]) agrees[k] = 1;
  }
  // One scan at the pose the filter tracks, for models that calibrate themselves from the data.
  // Called between updates, never concurrently with logLikelihoods. Default: nothing.
  virtual void learnAtEstimate(const Eigen::Isometry3f& /*sensor_in_map*/, const Beams& /*beams*/) const {}
  // What the model learned so far, for a run's summary ("" if it learns nothing).
  virtual std::string learnedSummary() const { return ""; }
};

// consistentBeams from beamAgreement: the beams that agree among those judged (not max-range).
inline size_t countAgreeingBeams(const RangeModel& model, const Eigen::Isometry3f& sensor_in_map, const Beams& beams,
                                 size_t& scored) {
  std::vector<uint8_t> agrees(beams.size());
  model.beamAgreement(sensor_in_map, beams, agrees.data());
  size_t consistent = 0;
  scored = 0;
  for (size_t k = 0; k < beams.size(); ++k) {
    if (beams.max_range[k]) continue;
    ++scored;
    consistent += agrees[k];
  }
  return consistent;
}

// Tempering of correlated beams: the factor a scan's summed log-likelihood is multiplied by so
// that `num_beams` beams count as `effective_beams` independent ones (min(1, N_eff / N)); 1 when
// effective_beams <= 0 (off). With weighted beams (Beams::weights) N is the sum of the weights:
// the weights share the scan's N_eff out among its beams. Derivation and measurements:
// docs/localization.md, "Correlated beams".
double beamTempering(double effective_beams, double num_beams);

}  // namespace hmcl::observation
