// IMU roll and pitch vs the particle's roll and pitch.
#pragma once

#include "hmcl/core/config.hpp"

namespace hmcl::observation {

struct AttitudeParams {
  double sigma_roll = 0.05;   // [rad]
  double sigma_pitch = 0.05;  // [rad]
  // Reads the `attitude:` section of `config` if it has one, else `config` itself is the section.
  static AttitudeParams fromConfig(const hmcl::Config& config);
};

class AttitudeModel {
 public:
  explicit AttitudeModel(const AttitudeParams& params);
  // log N(roll - measured_roll; sigma_roll) + log N(pitch - measured_pitch; sigma_pitch), angle
  // differences wrapped to [-pi, pi]. Finite for any finite input; non-finite input scores as
  // an error of pi.
  double logLikelihood(double roll, double pitch, double measured_roll, double measured_pitch) const;

  const AttitudeParams& params() const { return params_; }

 private:
  AttitudeParams params_;
};

// log of the normal density N(error; 0, sigma).
double logGaussian(double error, double sigma);

}  // namespace hmcl::observation
