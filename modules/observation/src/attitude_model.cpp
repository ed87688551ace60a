#include "hmcl/observation/attitude_model.hpp"

#include <cmath>

namespace hmcl::observation {

double logGaussian(double error, double sigma) {
  return -0.5 * (error / sigma) * (error / sigma) - std::log(sigma * std::sqrt(2 * M_PI));
}

AttitudeModel::AttitudeModel(const AttitudeParams& params) : params_(params) {}

double AttitudeModel::logLikelihood(double roll, double pitch, double measured_roll, double measured_pitch) const {
  const auto wrapped = [](double a) { return std::isfinite(a) ? std::remainder(a, 2 * M_PI) : M_PI; };
  return logGaussian(wrapped(roll - measured_roll), params_.sigma_roll) +
         logGaussian(wrapped(pitch - measured_pitch), params_.sigma_pitch);
}

}  // namespace hmcl::observation
