// Ceres calibration of the planar drift matrix M (truth ≈ M · odometry on (dx, dy, dyaw)) and of
// the motion noise in the form the localization reads: σ = A · |M u'| per update, plus z, roll
// and pitch noise per metre walked.
#pragma once

#include "hmcl/calibration/increments.hpp"
#include "hmcl/core/config.hpp"

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace hmcl::calibration {

enum class DriftForm {
  Full,      // all 9 entries
  Planar,    // translation 2×2 block and yaw scale; no translation <-> rotation cross terms
  Diagonal,  // scale factors only
};
enum class RobustLoss { None, Huber, Cauchy };

const char* formName(DriftForm form);
const char* lossName(RobustLoss loss);

struct FitParams {
  DriftForm form = DriftForm::Full;
  RobustLoss loss = RobustLoss::Cauchy;
  double loss_scale = 2.0;  // on residuals divided by their standard deviation
  // Identifiability: the odometry must move coherently along an input axis for the column of M
  // that multiplies it to be estimated. Coherent motion sums max(0, |Σ u_j| − dead band) over
  // windows of `excitation_window` increments, so that the torso's sway back and forth (which
  // leaves at most a few centimetres per window) does not count as travel.
  int excitation_window = 10;
  Eigen::Vector3d excitation_dead_band{0.05, 0.05, 0.05};  // [m], [m], [rad] per window
  double min_translation = 0.5;                            // [m] coherent travel along x (resp. y)
  double min_rotation = 0.5;                               // [rad] coherent turning
  // Columns this collinear (smallest singular value of the column-normalized design) are not
  // separable (e.g. arcs of one curvature only: dyaw ∝ dx).
  double min_singular_value = 0.05;
  double outlier_sigma = 5.0;            // noise fit: residuals beyond this many σ are left out
  double min_distance_for_noise = 0.01;  // [m] z/roll/pitch noise per metre from increments at least this long
  // Floors of the standard deviations used to weight the fit, [m], [m], [rad].
  Eigen::Vector3d sigma_floor{2e-4, 2e-4, 2e-4};
  // Prior noise matrix weighting the first pass (the localization's default).
  Eigen::Matrix3d prior_noise_matrix = localization::MotionModelParams{}.noise_matrix;
  int max_iterations = 100;

  // Reads a `fit:` section (all keys optional).
  static FitParams fromConfig(const Config& section);
};

struct Identifiability {
  std::array<bool, 3> column_identifiable{{true, true, true}};  // columns of M: from dx, dy, dyaw
  Eigen::Vector3d coherent_motion = Eigen::Vector3d::Zero();    // [m], [m], [rad]
  Eigen::Vector3d singular_values = Eigen::Vector3d::Zero();    // of the column-normalized design
  std::vector<std::string> messages;                            // why a column is not identifiable
  bool all() const { return column_identifiable[0] && column_identifiable[1] && column_identifiable[2]; }
};

Identifiability checkIdentifiability(const std::vector<Increment>& increments, const FitParams& params);

// "M[r][c] (y from dx)"-style names of entries, for messages.
std::string entryName(int row, int col);

struct CalibrationResult {
  Eigen::Matrix3d drift_matrix = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d drift_stddev = Eigen::Matrix3d::Zero();  // from ceres::Covariance; 0 for fixed entries
  bool covariance_ok = false;
  Eigen::Matrix<bool, 3, 3> estimated = Eigen::Matrix<bool, 3, 3>::Constant(false);  // entries Ceres fitted
  DriftForm form = DriftForm::Full;
  Identifiability identifiability;
  Eigen::Matrix3d noise_matrix = Eigen::Matrix3d::Zero();  // A: σ = A |M u'|, diagonal >= kMinNoiseDiagonal
  double z_noise_per_m = 0, roll_noise_per_m = 0, pitch_noise_per_m = 0;
  int64_t increments = 0, noise_outliers = 0;
  int64_t robust_downweighted = 0;  // increments whose residual lies beyond the loss scale
  std::string ceres_summary;        // brief report of the final drift fit
  bool converged = false;
  std::vector<std::string> warnings;
};

// Throws std::invalid_argument for fewer than 10 increments.
CalibrationResult calibrate(const std::vector<Increment>& increments, const FitParams& params);

// The least noise per unit of motion calibrate() gives an axis (A's diagonal), with a warning:
// a fit on few or one-sided increments (pure forward walking) otherwise returns ~0 there.
constexpr double kMinNoiseDiagonal = 0.005;

// Noise matrix A maximizing the Gaussian likelihood of the residuals e_k with σ_k = A |c_k| + floor
// (c_k the calibrated increments); rows independent, entries >= 0. `inlier` selects samples.
Eigen::Matrix3d fitNoiseMatrix(const std::vector<Eigen::Vector3d>& calibrated,
                               const std::vector<Eigen::Vector3d>& residuals, const std::vector<bool>& inlier,
                               const Eigen::Vector3d& sigma_floor);

}  // namespace hmcl::calibration
