#include "hmcl/localization/drift_learner.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hmcl::localization {
namespace {

// I + (c - I) with every entry of c - I within ±bound.
Eigen::Matrix3d clamped(const Eigen::Matrix3d& c, double bound) {
  const Eigen::Matrix3d identity = Eigen::Matrix3d::Identity();
  return identity + (c - identity).cwiseMax(-bound).cwiseMin(bound);
}

}  // namespace

DriftLearningParams DriftLearningParams::fromConfig(const Config& motion) {
  DriftLearningParams p;
  if (!motion.has("learn_drift")) return p;
  const Config c = motion.section("learn_drift");
  p.enabled = c.get<bool>("enabled", p.enabled);
  p.prior_m = c.getInRange<double>("prior_m", 0.01, 1e6, p.prior_m);
  p.window_m = c.getInRange<double>("window_m", 0.1, 1e6, p.window_m);
  p.max_correction = c.getInRange<double>("max_correction", 0.0, 1.0, p.max_correction);
  p.yaw_radius = c.getInRange<double>("yaw_radius", 0.01, 10.0, p.yaw_radius);
  p.settle_s = c.getInRange<double>("settle_s", 0.0, 3600.0, p.settle_s);
  return p;
}

DriftLearner::DriftLearner(const DriftLearningParams& params) : params_(params) {}

void DriftLearner::reset() {
  sum_ev_.setZero(), sum_vv_.setZero();
  correction_.setIdentity();
  metres_ = 0, pairs_ = 0;
}

void DriftLearner::restore(const Eigen::Matrix3d& correction, double metres) {
  reset();
  if (!(metres > 0) || !correction.allFinite()) return;
  const Eigen::Vector3d scale(1.0, 1.0, params_.yaw_radius);
  const double m = std::min(metres, params_.window_m);
  sum_vv_ = m * Eigen::Matrix3d::Identity();
  sum_ev_ = (scale.asDiagonal() * correction * scale.cwiseInverse().asDiagonal()) * sum_vv_;
  metres_ = metres;
  correction_ = clamped(correction, params_.max_correction);
}

void DriftLearner::add(const Eigen::Vector3d& predicted, const Eigen::Vector3d& observed) {
  const Eigen::Vector3d scale(1.0, 1.0, params_.yaw_radius);
  const Eigen::Vector3d v = scale.cwiseProduct(predicted), e = scale.cwiseProduct(observed);
  const double length = v.norm();
  if (!std::isfinite(length) || !e.allFinite() || length < 1e-4) return;  // no motion: nothing to learn
  const double forget = std::exp(-length / params_.window_m);
  const double w = 1.0 / length;
  sum_ev_ = forget * sum_ev_ + w * e * v.transpose();
  sum_vv_ = forget * sum_vv_ + w * v * v.transpose();
  metres_ += length, ++pairs_;
  const Eigen::Matrix3d prior = params_.prior_m * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d scaled = (sum_ev_ + prior) * (sum_vv_ + prior).inverse();  // prior keeps it invertible
  correction_ = clamped(scale.cwiseInverse().asDiagonal() * scaled * scale.asDiagonal(), params_.max_correction);
}

std::string DriftLearner::summary() const {
  if (pairs_ == 0) return "";
  const Eigen::Matrix3d& c = correction_;
  char text[256];
  std::snprintf(text, sizeof text,
                "odometry drift learned over %.1f m (%zu steps): x scale %.3f, y per x %+.3f, yaw per m %+.4f rad, "
                "yaw scale %.3f",
                metres_, pairs_, c(0, 0), c(1, 0), c(2, 0), c(2, 2));
  return text;
}

}  // namespace hmcl::localization
