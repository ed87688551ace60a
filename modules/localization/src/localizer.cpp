#include "hmcl/localization/localizer.hpp"

#include "hmcl/localization/pose_conversions.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hmcl::localization {
namespace {

// Below this much work (particle-beams × the model's relative cost) waking a second thread costs
// more than it saves; on a loaded machine a parallel region can wait milliseconds for its thread.
constexpr double kMinParallelWork = 300000;

}  // namespace

LocalizerParams LocalizerParams::fromConfig(const Config& c) {
  LocalizerParams p;
  p.num_particles = static_cast<size_t>(c.getInRange<int>("num_particles", 1, 10000000, static_cast<int>(p.num_particles)));
  p.global_num_particles = static_cast<size_t>(
      c.getInRange<int>("global_num_particles", 1, 10000000, static_cast<int>(p.global_num_particles)));
  p.resample_threshold = c.getInRange<double>("resample_threshold", 0.0, 1.0, p.resample_threshold);
  p.resampling = c.getChoice("resampling", {"low_variance", "multinomial"}, "low_variance") == "multinomial"
                     ? ResamplingMethod::Multinomial
                     : ResamplingMethod::LowVariance;
  p.update_min_distance = c.getInRange<double>("update_min_distance", 0.0, 10.0, p.update_min_distance);
  p.update_min_rotation = c.getInRange<double>("update_min_rotation", 0.0, 7.0, p.update_min_rotation);
  p.update_max_interval = c.getInRange<double>("update_max_interval", 0.0, 1e6, p.update_max_interval);
  p.threads = c.getInRange<int>("threads", 1, 256, p.threads);
  p.seed = static_cast<uint32_t>(c.getInRange<int64_t>("seed", 0, 4294967295LL, p.seed));
  p.use_height = c.get<bool>("use_height", p.use_height);
  p.use_attitude = c.get<bool>("use_attitude", p.use_attitude);
  p.max_odometry_jump = c.getInRange<double>("max_odometry_jump", 0.0, 100.0, p.max_odometry_jump);
  p.converged_xy_stddev = c.getInRange<double>("converged_xy_stddev", 0.0, 100.0, p.converged_xy_stddev);
  p.global_cell_spacing = c.getInRange<double>("global_cell_spacing", 0.01, 10.0, p.global_cell_spacing);
  p.recovery = c.get<bool>("recovery", p.recovery);
  p.recovery_alpha_slow = c.getInRange<double>("recovery_alpha_slow", 0.0, 1.0, p.recovery_alpha_slow);
  p.recovery_alpha_fast = c.getInRange<double>("recovery_alpha_fast", 0.0, 1.0, p.recovery_alpha_fast);
  p.recovery_max_fraction = c.getInRange<double>("recovery_max_fraction", 0.0, 1.0, p.recovery_max_fraction);
  p.min_log_likelihood_per_beam =
      c.getInRange<double>("min_log_likelihood_per_beam", -1e9, 0.0, p.min_log_likelihood_per_beam);
  if (p.recovery_alpha_slow >= p.recovery_alpha_fast && p.recovery) {
    throw ConfigError(c.file() + ": key '" + c.fullKey("recovery_alpha_slow") +
                      "': must be smaller than recovery_alpha_fast");
  }
  return p;
}

Localizer::Localizer(const LocalizerParams& params, const MotionModel& motion,
                     const observation::RangeModel* range_model, const observation::HeightModel* height_model,
                     const observation::AttitudeModel* attitude_model)
    : params_(params),
      motion_(motion),
      range_model_(range_model),
      height_model_(height_model),
      attitude_model_(attitude_model) {
  rng_.randomize(params_.seed);
}

void Localizer::initializeGaussian(const mrpt::poses::CPose3D& mean, const Matrix6d& covariance) {
  const Eigen::LLT<Matrix6d> llt(covariance + 1e-12 * Matrix6d::Identity());
  if (llt.info() != Eigen::Success) throw std::invalid_argument("initial pose covariance is not positive definite");
  const Matrix6d L = llt.matrixL();
  std::vector<mrpt::poses::CPose3D> poses(params_.num_particles);
  for (auto& pose : poses) {
    Vector6d n;
    for (int k = 0; k < 6; ++k) n(k) = rng_.drawGaussian1D_normalized();
    const Vector6d d = L * n;  // x, y, z, roll, pitch, yaw perturbation
    // Rotation noise applied in the torso frame, as the covariance's small angles are defined.
    const Eigen::Matrix3d dr = (Eigen::AngleAxisd(d(5), Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(d(4), Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(d(3), Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
    pose = toPose(mean.getRotationMatrix().asEigen() * dr, Eigen::Vector3d(mean.x() + d(0), mean.y() + d(1), mean.z() + d(2)));
  }
  particles_.assign(poses);
  mode_ = Mode::Tracking;
  last_odometry_.reset();
  w_slow_ = w_fast_ = 0;
}

const std::vector<Eigen::Vector3d>& Localizer::standableCells() {
  if (standable_cells_.empty() && height_model_) {
    standable_cells_ = height_model_->standableCells(params_.global_cell_spacing, 0.5);
  }
  if (standable_cells_.empty()) throw std::runtime_error("the map has no cell where the robot can stand");
  return standable_cells_;
}

mrpt::poses::CPose3D Localizer::randomStandablePose(double torso_height, double roll, double pitch) {
  const auto& cells = standableCells();
  const size_t k = std::min(cells.size() - 1, static_cast<size_t>(rng_.drawUniform(0.0, 1.0) * cells.size()));
  const double half = 0.5 * params_.global_cell_spacing;
  const Eigen::Vector3d& c = cells[k];
  return mrpt::poses::CPose3D(c.x() + rng_.drawUniform(-half, half), c.y() + rng_.drawUniform(-half, half),
                              c.z() + torso_height, rng_.drawUniform(-M_PI, M_PI), pitch, roll);
}

void Localizer::initializeGlobal(double torso_height, double roll, double pitch) {
  standableCells();  // throws when there is none
  std::vector<mrpt::poses::CPose3D> poses(params_.global_num_particles);
  for (auto& pose : poses) pose = randomStandablePose(torso_height, roll, pitch);
  particles_.assign(poses);
  mode_ = Mode::Global;
  converged_streak_ = 0;
  last_odometry_.reset();
  w_slow_ = w_fast_ = 0;
}

void Localizer::predict(const mrpt::poses::CPose3D& u) {
  // Fixed-size chunks, each with its own generator seeded from the filter's: the samples depend
  // on the seed and the particle count only, not on the number of threads.
  const size_t n = particles_.size();
  const size_t chunks = (n + kPredictChunk - 1) / kPredictChunk;
  if (chunk_rngs_.size() < chunks) chunk_rngs_.resize(chunks);
  for (size_t c = 0; c < chunks; ++c) chunk_rngs_[c].randomize(rng_.drawUniform32bit());
#pragma omp parallel for num_threads(std::max(1, params_.threads)) schedule(static) if (chunks > 1)
  for (size_t c = 0; c < chunks; ++c) {
    const size_t end = std::min(n, (c + 1) * kPredictChunk);
    for (size_t i = c * kPredictChunk; i < end; ++i) {
      mrpt::poses::CPose3D& pose = particles_.pose(i);
      pose = pose + motion_.sample(u, chunk_rngs_[c]);
    }
  }
}

void Localizer::computeLogLikelihoods(const Measurement& m, std::vector<double>& out) {
  const size_t n = particles_.size();
  out.assign(n, 0.0);
  const bool use_range = range_model_ && m.beams && m.beams->size() > 0;
  if (use_range) sensor_poses_.resize(n);
  const bool use_height = params_.use_height && height_model_ && m.torso_height;
  const bool use_attitude = params_.use_attitude && attitude_model_ && m.roll_pitch;
  const double work = static_cast<double>(n) * (use_range ? static_cast<double>(m.beams->size()) *
                                                                   range_model_->relativeCostPerBeam()
                                                             : 1.0);
  const int threads = work >= kMinParallelWork ? std::max(1, params_.threads) : 1;
  const size_t chunk = (n + threads - 1) / threads;
  // Each particle's value depends only on its own pose, so any thread count gives identical results.
#pragma omp parallel for num_threads(threads) schedule(static, 1)
  for (int t = 0; t < threads; ++t) {
    const size_t begin = std::min(n, t * chunk), end = std::min(n, begin + chunk);
    for (size_t i = begin; i < end; ++i) {
      const mrpt::poses::CPose3D& p = particles_.pose(i);
      if (use_range) sensor_poses_[i] = (toIsometry(p) * m.sensor_in_torso).cast<float>();
      double l = 0;
      if (use_height) l += height_model_->logLikelihood(Eigen::Vector3d(p.x(), p.y(), p.z()), *m.torso_height);
      if (use_attitude) {
        // Roll and pitch straight from the rotation matrix (R = Rz Ry Rx); cheaper than CPose3D's yaw/pitch/roll.
        const Eigen::Vector2d rp = rollPitch(p.getRotationMatrix().asEigen());
        l += attitude_model_->logLikelihood(rp.x(), rp.y(), m.roll_pitch->x(), m.roll_pitch->y());
      }
      out[i] = l;
    }
    if (use_range && end > begin) {
      std::vector<double> range_ll(end - begin);
      range_model_->logLikelihoods(sensor_poses_.data() + begin, end - begin, *m.beams, range_ll.data());
      for (size_t i = begin; i < end; ++i) out[i] += range_ll[i - begin];
    }
  }
}

size_t Localizer::injectRandomParticles(const Measurement& m, double fraction) {
  if (!height_model_ || !m.torso_height) return 0;
  const size_t count = static_cast<size_t>(fraction * static_cast<double>(particles_.size()));
  const double roll = m.roll_pitch ? m.roll_pitch->x() : 0.0, pitch = m.roll_pitch ? m.roll_pitch->y() : 0.0;
  for (size_t k = 0; k < count; ++k) {
    const size_t i = std::min(particles_.size() - 1, static_cast<size_t>(rng_.drawUniform(0.0, 1.0) * particles_.size()));
    particles_.pose(i) = randomStandablePose(*m.torso_height, roll, pitch);
  }
  return count;
}

std::optional<UpdateReport> Localizer::update(const Measurement& m) {
  if (!initialized()) return std::nullopt;
  const auto start = std::chrono::steady_clock::now();
  UpdateReport report;
  report.utime = m.utime;

  if (last_odometry_) {
    const mrpt::poses::CPose3D u = m.odometry - *last_odometry_;  // last⁻¹ ⊕ current
    const double distance = std::hypot(u.x(), u.y());
    const double dt = static_cast<double>(m.utime - last_update_utime_) * 1e-6;
    if (distance < params_.update_min_distance && std::abs(u.yaw()) < params_.update_min_rotation &&
        dt < params_.update_max_interval) {
      return std::nullopt;
    }
    report.odometry_jump = distance > params_.max_odometry_jump;
    predict(u);
  }
  const auto predicted = std::chrono::steady_clock::now();
  report.predict_ms = std::chrono::duration<double, std::milli>(predicted - start).count();
  last_odometry_ = m.odometry;
  last_update_utime_ = m.utime;
  ++num_updates_;

  std::vector<double> log_likelihoods;
  computeLogLikelihoods(m, log_likelihoods);
  const auto weighted = std::chrono::steady_clock::now();
  report.weight_ms = std::chrono::duration<double, std::milli>(weighted - predicted).count();
  const double beams = (m.beams && m.beams->size() > 0) ? static_cast<double>(m.beams->size()) : 1.0;
  double best = -std::numeric_limits<double>::infinity();
  for (double l : log_likelihoods)
    if (std::isfinite(l)) best = std::max(best, l);
  report.best_log_likelihood_per_beam = std::isfinite(best) ? best / beams : -std::numeric_limits<double>::infinity();

  if (!std::isfinite(best) || report.best_log_likelihood_per_beam < params_.min_log_likelihood_per_beam) {
    report.all_unlikely = true;  // keep particles and weights: this observation explains nothing
    report.effective_sample_size = particles_.effectiveSampleSize();
    mode_ = Mode::Lost;
  } else {
    // Augmented MCL: short- and long-term averages of the per-beam observation likelihood.
    double w_avg = 0;
    for (double l : log_likelihoods) w_avg += std::isfinite(l) ? std::exp(l / beams) : 0.0;
    w_avg /= static_cast<double>(log_likelihoods.size());
    if (w_slow_ == 0) w_slow_ = w_fast_ = w_avg;
    w_slow_ += params_.recovery_alpha_slow * (w_avg - w_slow_);
    w_fast_ += params_.recovery_alpha_fast * (w_avg - w_fast_);

    particles_.addLogLikelihoods(log_likelihoods);
    report.effective_sample_size = particles_.effectiveSampleSize();
    const double j = static_cast<double>(particles_.size());
    const double inject_fraction =
        params_.recovery && mode_ != Mode::Global
            ? std::min(params_.recovery_max_fraction, std::max(0.0, 1.0 - w_fast_ / (0.5 * w_slow_)))
            : 0.0;
    if (report.effective_sample_size < params_.resample_threshold * j || inject_fraction > 0) {
      particles_.resample(params_.resampling, rng_);
      report.resampled = true;
    }
    if (inject_fraction > 0) report.injected = injectRandomParticles(m, inject_fraction);

    if (mode_ == Mode::Global) {
      const PoseEstimate e = estimate();
      const double xy_std = std::sqrt(std::max(e.covariance(0, 0), e.covariance(1, 1)));
      // Converged only when it stays so: right after the first updates the weights may sit on a
      // single particle by chance.
      converged_streak_ = xy_std < params_.converged_xy_stddev ? converged_streak_ + 1 : 0;
      if (converged_streak_ >= 3) {
        mode_ = Mode::Tracking;
        if (particles_.size() > params_.num_particles) particles_.reduceTo(params_.num_particles, rng_);
      }
    } else {
      mode_ = report.injected > 0 ? Mode::Lost : Mode::Tracking;
    }
  }
  const auto end = std::chrono::steady_clock::now();
  report.resample_ms = std::chrono::duration<double, std::milli>(end - weighted).count();
  report.update_ms = std::chrono::duration<double, std::milli>(end - start).count();
  return report;
}

}  // namespace hmcl::localization
