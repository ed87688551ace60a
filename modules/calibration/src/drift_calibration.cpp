#include "hmcl/calibration/drift_calibration.hpp"

#include <ceres/ceres.h>
#include <mrpt/math/wrap2pi.h>

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace hmcl::calibration {

namespace {

const char* kInputName[3] = {"dx", "dy", "dyaw"};
const char* kOutputName[3] = {"x", "y", "yaw"};

// Row `row` of M · u − t, divided by that component's standard deviation.
struct DriftRowResidual {
  DriftRowResidual(int row, const Eigen::Vector3d& u, double target, double inv_sigma)
      : row(row), u(u), target(target), inv_sigma(inv_sigma) {}
  template <class T>
  bool operator()(const T* m, T* residual) const {
    const T* r = m + 3 * row;
    residual[0] = (r[0] * u.x() + r[1] * u.y() + r[2] * u.z() - T(target)) * T(inv_sigma);
    return true;
  }
  int row;
  Eigen::Vector3d u;
  double target, inv_sigma;
};

// Mean negative log-likelihood of one residual component with σ_k = θ² · |c_k| + floor (θ² keeps
// A >= 0), with its gradient (autodiff's FixedArray trips a false GCC -Wfree-nonheap-object here).
class NoiseRowNll : public ceres::FirstOrderFunction {
 public:
  std::vector<Eigen::Vector3d> abs_calibrated;
  std::vector<double> residual;
  double floor = 0;

  int NumParameters() const override { return 3; }
  bool Evaluate(const double* theta, double* cost, double* gradient) const override {
    const Eigen::Vector3d t(theta[0], theta[1], theta[2]);
    const Eigen::Vector3d a = t.cwiseAbs2();
    double sum = 0;
    Eigen::Vector3d grad = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < residual.size(); ++k) {
      const double sigma = a.dot(abs_calibrated[k]) + floor;
      const double e2 = residual[k] * residual[k];
      sum += std::log(sigma) + 0.5 * e2 / (sigma * sigma);
      // d/dθ_j = (1/σ − e²/σ³) · 2 θ_j |c_j|
      grad += (1.0 / sigma - e2 / (sigma * sigma * sigma)) * 2.0 * t.cwiseProduct(abs_calibrated[k]);
    }
    const double n = static_cast<double>(residual.size());
    cost[0] = sum / n;
    if (gradient)
      for (int j = 0; j < 3; ++j) gradient[j] = grad[j] / n;
    return std::isfinite(cost[0]);
  }
};

ceres::LossFunction* makeLoss(RobustLoss loss, double scale) {
  switch (loss) {
    case RobustLoss::Huber:
      return new ceres::HuberLoss(scale);
    case RobustLoss::Cauchy:
      return new ceres::CauchyLoss(scale);
    default:
      return nullptr;
  }
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Which entries of M the form and the identifiable columns leave free; fixed ones get their value.
Eigen::Matrix<bool, 3, 3> freeEntries(DriftForm form, const Identifiability& id, Eigen::Matrix3d& fixed_values) {
  Eigen::Matrix<bool, 3, 3> free = Eigen::Matrix<bool, 3, 3>::Constant(true);
  if (form == DriftForm::Diagonal) {
    free = Eigen::Matrix<bool, 3, 3>::Constant(false);
    for (int i = 0; i < 3; ++i) free(i, i) = true;
  } else if (form == DriftForm::Planar) {
    free(0, 2) = free(1, 2) = free(2, 0) = free(2, 1) = false;
  }
  for (int c = 0; c < 3; ++c)
    if (!id.column_identifiable[c]) free.col(c).setConstant(false);
  fixed_values = Eigen::Matrix3d::Identity();
  return free;
}

struct DriftFit {
  Eigen::Matrix3d m;
  Eigen::Matrix3d stddev = Eigen::Matrix3d::Zero();
  bool covariance_ok = false;
  bool converged = false;
  std::string summary;
  int64_t downweighted = 0;
};

// One weighted, robust least-squares fit of the free entries of M.
DriftFit fitDrift(const std::vector<Increment>& increments, const Eigen::Matrix<bool, 3, 3>& free,
                  const Eigen::Matrix3d& start, const std::vector<Eigen::Vector3d>& sigma, const FitParams& params,
                  bool want_covariance) {
  DriftFit fit;
  fit.m = start;
  if (!free.any()) {
    fit.summary = "no free entries: nothing to fit";
    fit.converged = true;
    fit.covariance_ok = true;
    return fit;
  }
  double m[9];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[3 * i + j] = start(i, j);

  ceres::Problem problem;
  for (size_t k = 0; k < increments.size(); ++k) {
    const Eigen::Vector3d u = increments[k].odometryPlanar();
    const Eigen::Vector3d t = increments[k].truthPlanar();
    for (int row = 0; row < 3; ++row) {
      if (!free.row(row).any()) continue;
      auto* cost = new ceres::AutoDiffCostFunction<DriftRowResidual, 1, 9>(
          new DriftRowResidual(row, u, t[row], 1.0 / sigma[k][row]));
      problem.AddResidualBlock(cost, makeLoss(params.loss, params.loss_scale), m);
    }
  }
  std::vector<int> constant;
  for (int i = 0; i < 9; ++i)
    if (!free(i / 3, i % 3)) constant.push_back(i);
  if (!constant.empty()) problem.SetManifold(m, new ceres::SubsetManifold(9, constant));

  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = params.max_iterations;
  options.num_threads = 1;  // deterministic
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  fit.summary = summary.BriefReport();
  fit.converged = summary.termination_type == ceres::CONVERGENCE;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) fit.m(i, j) = m[3 * i + j];

  for (size_t k = 0; k < increments.size(); ++k) {
    const Eigen::Vector3d r =
        (fit.m * increments[k].odometryPlanar() - increments[k].truthPlanar()).cwiseQuotient(sigma[k]);
    if (r.cwiseAbs().maxCoeff() > params.loss_scale) ++fit.downweighted;
  }

  if (want_covariance) {
    ceres::Covariance::Options cov_options;
    cov_options.algorithm_type = ceres::DENSE_SVD;
    ceres::Covariance covariance(cov_options);
    const std::vector<std::pair<const double*, const double*>> blocks = {{m, m}};
    double cov[81];
    if (covariance.Compute(blocks, &problem) && covariance.GetCovarianceBlock(m, m, cov)) {
      fit.covariance_ok = true;
      for (int i = 0; i < 9; ++i) fit.stddev(i / 3, i % 3) = std::sqrt(std::max(0.0, cov[i * 9 + i]));
    }
  }
  return fit;
}

std::vector<Eigen::Vector3d> weights(const std::vector<Increment>& increments, const Eigen::Matrix3d& m,
                                     const Eigen::Matrix3d& a, const Eigen::Vector3d& floor) {
  std::vector<Eigen::Vector3d> sigma(increments.size());
  for (size_t k = 0; k < increments.size(); ++k)
    sigma[k] = localization::MotionModel::planarStdDev(a, m * increments[k].odometryPlanar()) + floor;
  return sigma;
}

struct NoiseFit {
  Eigen::Matrix3d a;
  int64_t outliers = 0;
};

// Keeps log σ finite in the noise fit; small enough not to bias A (the weighting floor would).
const Eigen::Vector3d kNoiseFloor = Eigen::Vector3d::Constant(1e-7);

// A from the residuals of M, in two rounds: a loose screen on |e| / |c|, then a 'outlier_sigma' screen.
NoiseFit fitNoise(const std::vector<Increment>& increments, const Eigen::Matrix3d& m, const FitParams& params) {
  const size_t n = increments.size();
  std::vector<Eigen::Vector3d> calibrated(n), residuals(n);
  for (size_t k = 0; k < n; ++k) {
    calibrated[k] = m * increments[k].odometryPlanar();
    residuals[k] = increments[k].truthPlanar() - calibrated[k];
    residuals[k].z() = mrpt::math::wrapToPi(residuals[k].z());
  }
  std::vector<bool> inlier(n, true);
  for (int i = 0; i < 3; ++i) {
    std::vector<double> ratio(n);
    for (size_t k = 0; k < n; ++k) ratio[k] = std::abs(residuals[k][i]) / (calibrated[k].cwiseAbs().sum() + 1e-3);
    const double scale = 1.4826 * median(ratio);
    for (size_t k = 0; k < n; ++k)
      if (scale > 0 && ratio[k] > 4.0 * params.outlier_sigma * scale) inlier[k] = false;
  }
  NoiseFit fit;
  fit.a = fitNoiseMatrix(calibrated, residuals, inlier, kNoiseFloor);
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d sigma = localization::MotionModel::planarStdDev(fit.a, calibrated[k]) + params.sigma_floor;
    inlier[k] = (residuals[k].cwiseAbs().array() <= params.outlier_sigma * sigma.array()).all();
    if (!inlier[k]) ++fit.outliers;
  }
  fit.a = fitNoiseMatrix(calibrated, residuals, inlier, kNoiseFloor);
  return fit;
}

// z, roll or pitch noise per metre: σ = k · d, maximum likelihood k² = mean((e/d)²) over inliers.
double perMetreNoise(const std::vector<double>& error, const std::vector<double>& distance, double outlier_sigma) {
  std::vector<double> ratio;
  for (size_t k = 0; k < error.size(); ++k) ratio.push_back(std::abs(error[k]) / distance[k]);
  const double scale = 1.4826 * median(ratio);
  double sum = 0;
  int count = 0;
  for (double r : ratio) {
    if (scale > 0 && r > outlier_sigma * scale) continue;
    sum += r * r;
    ++count;
  }
  return count > 0 ? std::sqrt(sum / count) : 0.0;
}

}  // namespace

const char* formName(DriftForm form) {
  switch (form) {
    case DriftForm::Planar:
      return "planar";
    case DriftForm::Diagonal:
      return "diagonal";
    default:
      return "full";
  }
}

const char* lossName(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::Huber:
      return "huber";
    case RobustLoss::Cauchy:
      return "cauchy";
    default:
      return "none";
  }
}

std::string entryName(int row, int col) {
  std::ostringstream s;
  s << "M[" << row << "][" << col << "] (" << kOutputName[row] << " from " << kInputName[col] << ")";
  return s.str();
}

FitParams FitParams::fromConfig(const Config& c) {
  FitParams p;
  const std::string form = c.getChoice("form", {"full", "planar", "diagonal"}, "full");
  p.form = form == "planar" ? DriftForm::Planar : form == "diagonal" ? DriftForm::Diagonal : DriftForm::Full;
  const std::string loss = c.getChoice("loss", {"huber", "cauchy", "none"}, "cauchy");
  p.loss = loss == "cauchy" ? RobustLoss::Cauchy : loss == "none" ? RobustLoss::None : RobustLoss::Huber;
  p.loss_scale = c.getInRange<double>("loss_scale", 0.1, 100.0, p.loss_scale);
  p.excitation_window = c.getInRange<int>("excitation_window", 1, 100000, p.excitation_window);
  if (c.has("excitation_dead_band")) {
    const auto v = c.getVector("excitation_dead_band", 3);
    p.excitation_dead_band = {v[0], v[1], v[2]};
    if ((p.excitation_dead_band.array() < 0).any())
      throw ConfigError(c.file() + ": key '" + c.fullKey("excitation_dead_band") + "': entries must be >= 0");
  }
  p.min_translation = c.getInRange<double>("min_translation", 0.0, 1e4, p.min_translation);
  p.min_rotation = c.getInRange<double>("min_rotation", 0.0, 1e4, p.min_rotation);
  p.min_singular_value = c.getInRange<double>("min_singular_value", 0.0, 1.0, p.min_singular_value);
  p.outlier_sigma = c.getInRange<double>("outlier_sigma", 1.0, 100.0, p.outlier_sigma);
  p.min_distance_for_noise = c.getInRange<double>("min_distance_for_noise", 1e-4, 10.0, p.min_distance_for_noise);
  if (c.has("sigma_floor")) {
    const auto v = c.getVector("sigma_floor", 3);
    p.sigma_floor = {v[0], v[1], v[2]};
    if ((p.sigma_floor.array() <= 0).any())
      throw ConfigError(c.file() + ": key '" + c.fullKey("sigma_floor") + "': entries must be > 0");
  }
  if (c.has("prior_noise_matrix")) p.prior_noise_matrix = c.getMatrix("prior_noise_matrix", 3, 3);
  p.max_iterations = c.getInRange<int>("max_iterations", 1, 10000, p.max_iterations);
  return p;
}

Identifiability checkIdentifiability(const std::vector<Increment>& increments, const FitParams& params) {
  Identifiability id;
  const size_t n = increments.size();
  const size_t window = static_cast<size_t>(std::max(1, params.excitation_window));
  for (size_t start = 0; start < n; start += window) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (size_t k = start; k < std::min(n, start + window); ++k) sum += increments[k].odometryPlanar();
    id.coherent_motion += (sum.cwiseAbs() - params.excitation_dead_band).cwiseMax(0.0);
  }
  const double threshold[3] = {params.min_translation, params.min_translation, params.min_rotation};
  const char* unit[3] = {"m", "m", "rad"};
  const char* motion[3] = {"travel along the torso's x axis", "travel along the torso's y axis", "turning"};
  for (int c = 0; c < 3; ++c) {
    if (id.coherent_motion[c] >= threshold[c] && id.coherent_motion[c] > 0) continue;
    id.column_identifiable[c] = false;
    std::ostringstream s;
    s << "unidentifiable: " << entryName(0, c) << ", " << entryName(1, c) << ", " << entryName(2, c) << " — only "
      << id.coherent_motion[c] << " " << unit[c] << " of coherent " << motion[c] << " (need " << threshold[c] << " "
      << unit[c] << "); held at identity";
    id.messages.push_back(s.str());
  }
  // Collinear inputs: the smallest singular value of the column-normalized design.
  while (true) {
    std::vector<int> cols;
    for (int c = 0; c < 3; ++c)
      if (id.column_identifiable[c]) cols.push_back(c);
    if (cols.size() < 2 || n < cols.size()) break;
    Eigen::MatrixXd design(n, cols.size());
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d u = increments[k].odometryPlanar();
      for (size_t j = 0; j < cols.size(); ++j)
        design(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(j)) = u[cols[j]];
    }
    for (Eigen::Index j = 0; j < design.cols(); ++j) design.col(j) /= std::max(design.col(j).norm(), 1e-12);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(design, Eigen::ComputeThinV);
    const Eigen::VectorXd sv = svd.singularValues();
    id.singular_values.setZero();
    for (size_t j = 0; j < cols.size(); ++j) id.singular_values[cols[j]] = sv[static_cast<Eigen::Index>(j)];
    if (sv[sv.size() - 1] >= params.min_singular_value) break;
    // Drop the involved column with the least coherent motion relative to its threshold.
    const Eigen::VectorXd v = svd.matrixV().col(sv.size() - 1);
    int worst = -1;
    double worst_ratio = 1e300;
    std::string involved;
    for (size_t j = 0; j < cols.size(); ++j) {
      if (std::abs(v[static_cast<Eigen::Index>(j)]) < 0.3) continue;
      involved += std::string(involved.empty() ? "" : ", ") + kInputName[cols[j]];
      const double ratio = id.coherent_motion[cols[j]] / std::max(threshold[cols[j]], 1e-9);
      if (ratio < worst_ratio) worst_ratio = ratio, worst = cols[j];
    }
    if (worst < 0) break;
    id.column_identifiable[worst] = false;
    std::ostringstream s;
    s << "unidentifiable: " << entryName(0, worst) << ", " << entryName(1, worst) << ", " << entryName(2, worst)
      << " — the inputs " << involved << " move together (singular value " << sv[sv.size() - 1] << " < "
      << params.min_singular_value << "); held at identity";
    id.messages.push_back(s.str());
  }
  return id;
}

Eigen::Matrix3d fitNoiseMatrix(const std::vector<Eigen::Vector3d>& calibrated,
                               const std::vector<Eigen::Vector3d>& residuals, const std::vector<bool>& inlier,
                               const Eigen::Vector3d& sigma_floor) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  for (int row = 0; row < 3; ++row) {
    auto* nll = new NoiseRowNll;
    nll->floor = sigma_floor[row];
    double sum_sq = 0, sum_c = 0;
    for (size_t k = 0; k < residuals.size(); ++k) {
      if (!inlier[k]) continue;
      nll->abs_calibrated.push_back(calibrated[k].cwiseAbs());
      nll->residual.push_back(residuals[k][row]);
      sum_sq += residuals[k][row] * residuals[k][row];
      sum_c += calibrated[k].cwiseAbs().sum();
    }
    const size_t count = nll->residual.size();
    if (count < 3) {
      delete nll;
      continue;
    }
    // Start with σ spread evenly over the inputs at the overall residual-to-motion ratio.
    const double start = std::sqrt(std::max(std::sqrt(sum_sq / count) / std::max(sum_c / count, 1e-9), 1e-8));
    double theta[3] = {start, start, start};
    ceres::GradientProblem problem(nll);
    ceres::GradientProblemSolver::Options options;
    options.max_num_iterations = 500;
    options.line_search_direction_type = ceres::BFGS;  // 3 parameters: the full BFGS is cheap
    options.function_tolerance = 1e-10;
    options.gradient_tolerance = 1e-10;
    options.parameter_tolerance = 1e-10;
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(options, problem, theta, &summary);
    for (int j = 0; j < 3; ++j) a(row, j) = std::isfinite(theta[j]) ? theta[j] * theta[j] : 0.0;
  }
  return a;
}

CalibrationResult calibrate(const std::vector<Increment>& all_increments, const FitParams& params) {
  std::vector<Increment> increments;
  for (const auto& inc : all_increments)
    if (inc.odometryPlanar().allFinite() && inc.truthPlanar().allFinite()) increments.push_back(inc);
  if (increments.size() < 10)
    throw std::invalid_argument("only " + std::to_string(increments.size()) +
                                " increments with ground truth; need at least 10 to calibrate");
  CalibrationResult result;
  if (increments.size() < all_increments.size())
    result.warnings.push_back(std::to_string(all_increments.size() - increments.size()) +
                              " increments with NaN/inf poses left out");
  result.form = params.form;
  result.increments = static_cast<int64_t>(increments.size());
  result.identifiability = checkIdentifiability(increments, params);
  for (const auto& m : result.identifiability.messages) result.warnings.push_back(m);

  Eigen::Matrix3d start;
  const Eigen::Matrix<bool, 3, 3> free = freeEntries(params.form, result.identifiability, start);
  result.estimated = free;

  // Pass 1: weights from the prior noise; pass 2: from the noise fitted to pass 1's residuals.
  DriftFit fit = fitDrift(increments, free, start,
                          weights(increments, start, params.prior_noise_matrix, params.sigma_floor), params, false);
  NoiseFit noise = fitNoise(increments, fit.m, params);
  fit = fitDrift(increments, free, fit.m, weights(increments, fit.m, noise.a, params.sigma_floor), params, true);
  noise = fitNoise(increments, fit.m, params);

  if (!fit.m.allFinite() || !noise.a.allFinite()) {
    result.warnings.push_back("the fit did not give finite values; keeping the identity drift matrix and prior noise");
    fit.m = Eigen::Matrix3d::Identity();
    noise.a = params.prior_noise_matrix;
    fit.covariance_ok = false;
  }
  result.drift_matrix = fit.m;
  result.drift_stddev = fit.covariance_ok ? fit.stddev : Eigen::Matrix3d::Zero();
  result.covariance_ok = fit.covariance_ok && fit.stddev.allFinite();
  if (!result.covariance_ok) result.warnings.push_back("ceres::Covariance failed: no parameter uncertainty");
  result.converged = fit.converged;
  if (!fit.converged) result.warnings.push_back("Ceres did not converge: " + fit.summary);
  result.ceres_summary = fit.summary;
  result.robust_downweighted = fit.downweighted;
  result.noise_matrix = noise.a;
  result.noise_outliers = noise.outliers;
  // An axis the increments barely excite fits to ~0 noise, and a filter with no noise on an axis
  // collapses its particles there: floor the diagonal (docs/calibration.md).
  const char* axis[3] = {"x", "y", "yaw"};
  for (int k = 0; k < 3; ++k) {
    if (result.noise_matrix(k, k) >= kMinNoiseDiagonal) continue;
    std::ostringstream s;
    s << "noise_matrix[" << k << "][" << k << "] (" << axis[k] << " noise per unit of " << axis[k] << " motion) fitted to "
      << result.noise_matrix(k, k) << ": too little " << axis[k] << " motion to estimate it; raised to the floor "
      << kMinNoiseDiagonal;
    result.warnings.push_back(s.str());
    result.noise_matrix(k, k) = kMinNoiseDiagonal;
  }

  std::vector<double> dz, droll, dpitch, distance;
  for (const auto& inc : increments) {
    const Eigen::Vector3d c = result.drift_matrix * inc.odometryPlanar();
    const double d = std::hypot(c.x(), c.y());
    if (d < params.min_distance_for_noise) continue;
    distance.push_back(d);
    dz.push_back(inc.truth.z() - inc.odometry.z());
    droll.push_back(mrpt::math::wrapToPi(inc.truth.roll() - inc.odometry.roll()));
    dpitch.push_back(mrpt::math::wrapToPi(inc.truth.pitch() - inc.odometry.pitch()));
  }
  if (distance.empty()) {
    result.warnings.push_back("no increment walked " + std::to_string(params.min_distance_for_noise) +
                              " m: z/roll/pitch noise per metre kept at the localization's default 0.05");
    result.z_noise_per_m = result.roll_noise_per_m = result.pitch_noise_per_m = 0.05;
  } else {
    // The localization accepts [0, 1].
    result.z_noise_per_m = std::min(1.0, perMetreNoise(dz, distance, params.outlier_sigma));
    result.roll_noise_per_m = std::min(1.0, perMetreNoise(droll, distance, params.outlier_sigma));
    result.pitch_noise_per_m = std::min(1.0, perMetreNoise(dpitch, distance, params.outlier_sigma));
  }
  return result;
}

}  // namespace hmcl::calibration
