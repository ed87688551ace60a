#include "hmcl/localization/localizer.hpp"

#include "hmcl/localization/pose_conversions.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hmcl::localization {
namespace {

// Below this much work (particles × the terms' relative cost) waking a second thread costs more
// than it saves; on a loaded machine a parallel region can wait milliseconds for its thread.
constexpr double kMinParallelWork = 300000;

double msSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

bool UpdatePolicy::due(const mrpt::poses::CPose3D& u, double dt, int64_t measurements) const {
  return (min_distance >= 0 && std::hypot(u.x(), u.y()) >= min_distance) ||
         (min_rotation >= 0 && std::abs(u.yaw()) >= min_rotation) || (max_interval >= 0 && dt >= max_interval) ||
         (every_n > 0 && measurements >= every_n);
}

UpdatePolicy UpdatePolicy::fromConfig(const Config& c) {
  UpdatePolicy p;
  p.min_distance = c.getInRange<double>("min_distance", -1.0, 100.0, p.min_distance);
  p.min_rotation = c.getInRange<double>("min_rotation", -1.0, 7.0, p.min_rotation);
  p.max_interval = c.getInRange<double>("max_interval", -1.0, 1e6, p.max_interval);
  p.every_n = c.getInRange<int>("every_n", 0, 1000000, p.every_n);
  return p;
}

bool ResamplePolicy::due(double effective_sample_size, size_t particles, int64_t updates_since_resampling) const {
  switch (when) {
    case When::EffectiveSampleSize:
      return effective_sample_size < n_eff_threshold * static_cast<double>(particles);
    case When::EveryN:
      return updates_since_resampling >= every_n;
    case When::Always:
      return true;
  }
  return false;
}

ResamplePolicy ResamplePolicy::fromConfig(const Config& c) {
  ResamplePolicy p;
  const std::string when = c.getChoice("when", {"n_eff", "every_n", "always"}, "n_eff");
  p.when = when == "n_eff" ? When::EffectiveSampleSize : when == "every_n" ? When::EveryN : When::Always;
  p.n_eff_threshold = c.getInRange<double>("n_eff_threshold", 0.0, 1.0, p.n_eff_threshold);
  p.every_n = c.getInRange<int>("every_n", 1, 1000000, p.every_n);
  p.scheme = c.getChoice("scheme", {"low_variance", "multinomial"}, "low_variance") == "multinomial"
                 ? ResamplingScheme::Multinomial
                 : ResamplingScheme::LowVariance;
  p.kld = KldParams::fromConfig(c.sectionOrEmpty("kld"));
  return p;
}

LocalizerParams LocalizerParams::fromConfig(const Config& c) {
  LocalizerParams p;
  p.num_particles = c.getInRange<size_t>("num_particles", 1, 10000000, p.num_particles);
  p.global_num_particles = c.getInRange<size_t>("global_num_particles", 1, 10000000, p.global_num_particles);
  p.update = UpdatePolicy::fromConfig(c.sectionOrEmpty("update"));
  p.resample = ResamplePolicy::fromConfig(c.sectionOrEmpty("resample"));
  p.threads = c.getInRange<int>("threads", 1, 256, p.threads);
  p.seed = static_cast<uint32_t>(c.getInRange<int64_t>("seed", 0, 4294967295LL, p.seed));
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
                     std::vector<std::shared_ptr<const ObservationTerm>> terms,
                     std::shared_ptr<const observation::HeightModel> ground)
    : params_(params), motion_(motion), terms_(std::move(terms)), ground_(std::move(ground)) {
  for (const auto& t : terms_)
    if (!t) throw std::invalid_argument("Localizer: null observation term");
  rng_.randomize(params_.seed);
}

void Localizer::initializeGaussian(const mrpt::poses::CPose3D& mean, const Matrix6d& covariance) {
  const Eigen::LLT<Matrix6d> llt(covariance + 1e-12 * Matrix6d::Identity());
  if (llt.info() != Eigen::Success) throw std::invalid_argument("initial pose covariance is not positive definite");
  const Matrix6d L = llt.matrixL();
  const Pose center = Pose::fromCPose3D(mean);
  std::vector<Pose> poses(params_.num_particles);
  for (auto& pose : poses) {
    Vector6d n;
    for (int k = 0; k < 6; ++k) n(k) = rng_.drawGaussian1D_normalized();
    const Vector6d d = L * n;  // x, y, z, roll, pitch, yaw perturbation
    // Rotation noise applied in the torso frame, as the covariance's small angles are defined.
    const Eigen::Quaterniond dr = Eigen::AngleAxisd(d(5), Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(d(4), Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(d(3), Eigen::Vector3d::UnitX());
    pose = {(center.rotation * dr).normalized(), center.position + d.head<3>()};
  }
  particles_.assign(std::move(poses));
  mode_ = Mode::Tracking;
  last_odometry_.reset();
  w_slow_ = w_fast_ = 0;
  updates_since_resampling_ = 0;
  sources_.clear();
}

const std::vector<Eigen::Vector3d>& Localizer::standableCells() {
  if (standable_cells_.empty() && ground_) standable_cells_ = ground_->standableCells(params_.global_cell_spacing, 0.5);
  if (standable_cells_.empty()) throw std::runtime_error("the map has no cell where the robot can stand");
  return standable_cells_;
}

Pose Localizer::randomStandablePose(double torso_height, double roll, double pitch) {
  const auto& cells = standableCells();
  const size_t k = std::min(cells.size() - 1, static_cast<size_t>(rng_.drawUniform(0.0, 1.0) * cells.size()));
  const double half = 0.5 * params_.global_cell_spacing;
  const Eigen::Vector3d& c = cells[k];
  const double x = c.x() + rng_.drawUniform(-half, half), y = c.y() + rng_.drawUniform(-half, half);
  const double yaw = rng_.drawUniform(-M_PI, M_PI);
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  return {q, Eigen::Vector3d(x, y, c.z() + torso_height)};
}

void Localizer::initializeGlobal(double torso_height, double roll, double pitch) {
  standableCells();  // throws when there is none
  // KLD-sampling starts at its maximum and lets the count shrink as the particles converge.
  const size_t count = params_.resample.kld.enabled ? params_.resample.kld.max_particles : params_.global_num_particles;
  std::vector<Pose> poses(count);
  for (auto& pose : poses) pose = randomStandablePose(torso_height, roll, pitch);
  particles_.assign(std::move(poses));
  mode_ = Mode::Global;
  converged_streak_ = 0;
  last_odometry_.reset();
  w_slow_ = w_fast_ = 0;
  updates_since_resampling_ = 0;
  sources_.clear();
}

void Localizer::propagate(const mrpt::poses::CPose3D& increment) {
  // CPose3D computes yaw/pitch/roll lazily in its const accessors (a mutable cache): threads
  // reading one shared increment race on it. A copy built from its values has them up to date.
  const mrpt::poses::CPose3D u(increment.x(), increment.y(), increment.z(), increment.yaw(), increment.pitch(),
                               increment.roll());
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
      Pose& pose = particles_.pose(i);
      pose = pose.compose(Pose::fromCPose3D(motion_.sample(u, chunk_rngs_[c])));
    }
  }
}

void Localizer::reweigh(const Measurement& m, std::vector<double>& out, UpdateReport* report) {
  const size_t n = particles_.size();
  std::vector<size_t> active;
  double cost = 0;
  for (size_t k = 0; k < terms_.size(); ++k)
    if (terms_[k]->applies(m)) active.push_back(k), cost += terms_[k]->relativeCost(m);
  term_values_.resize(terms_.size());
  for (size_t k : active) term_values_[k].resize(n);
  const int threads = static_cast<double>(n) * cost >= kMinParallelWork ? std::max(1, params_.threads) : 1;
  if (thread_scratch_.size() < static_cast<size_t>(threads)) thread_scratch_.resize(static_cast<size_t>(threads));
  std::vector<double> term_ms(static_cast<size_t>(threads) * active.size(), 0.0);
  int threads_used = 1;
  // Each particle's value depends only on its own pose, so any thread count gives identical results.
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num(), team = omp_get_num_threads();
    if (t == 0) threads_used = team;
    const size_t chunk = (n + static_cast<size_t>(team) - 1) / static_cast<size_t>(team);
    const size_t begin = std::min(n, static_cast<size_t>(t) * chunk), end = std::min(n, begin + chunk);
    if (end > begin) {
      for (size_t a = 0; a < active.size(); ++a) {
        const auto start = std::chrono::steady_clock::now();
        terms_[active[a]]->logLikelihoods(particles_, begin, end, m, thread_scratch_[static_cast<size_t>(t)],
                                          term_values_[active[a]].data() + begin);
        term_ms[static_cast<size_t>(t) * active.size() + a] = msSince(start);
      }
    }
  }
  out.assign(n, 0.0);
  if (report) report->threads_used = threads_used, report->terms.clear();
  for (size_t a = 0; a < active.size(); ++a) {
    const ObservationTerm& term = *terms_[active[a]];
    std::vector<double>& values = term_values_[active[a]];
    term.finish(particles_, m, values.data());
    double best = -std::numeric_limits<double>::infinity(), sum = 0;
    for (size_t i = 0; i < n; ++i) {
      out[i] += values[i];
      best = std::max(best, values[i]);
      sum += values[i];
    }
    if (report) {
      TermReport r;
      r.name = term.name();
      r.applied = true;
      r.readings = term.readings(m);
      r.best_log_likelihood = best;
      r.mean_log_likelihood = n ? sum / static_cast<double>(n) : 0.0;
      for (int t = 0; t < threads; ++t) r.ms = std::max(r.ms, term_ms[static_cast<size_t>(t) * active.size() + a]);
      report->terms.push_back(r);
    }
  }
  if (report)
    for (const auto& term : terms_)
      if (!term->applies(m)) report->terms.push_back(TermReport{term->name()});
}

size_t Localizer::injectRandomParticles(const Measurement& m, double fraction) {
  if (!ground_ || !m.torso_height) return 0;
  const size_t count = static_cast<size_t>(fraction * static_cast<double>(particles_.size()));
  const double roll = m.roll_pitch ? m.roll_pitch->x() : 0.0, pitch = m.roll_pitch ? m.roll_pitch->y() : 0.0;
  for (size_t k = 0; k < count; ++k) {
    const size_t i = std::min(particles_.size() - 1, static_cast<size_t>(rng_.drawUniform(0.0, 1.0) * particles_.size()));
    particles_.pose(i) = randomStandablePose(*m.torso_height, roll, pitch);
  }
  return count;
}

void Localizer::resample() {
  if (params_.resample.kld.enabled) kldResample(particles_, params_.resample.kld, rng_);
  else particles_.resample(params_.resample.scheme, rng_);
  updates_since_resampling_ = 0;
}

std::optional<UpdateReport> Localizer::update(const Measurement& m) {
  if (!initialized()) return std::nullopt;
  const auto start = std::chrono::steady_clock::now();
  UpdateReport report;
  report.utime = m.utime;
  report.particles_before = particles_.size();
  // Due? Motion, time and count since this source's (these sensors') last update.
  std::string source;
  for (const RangeReading& r : m.ranges) source += r.sensor + " ";
  const auto known = sources_.find(source);
  if (known != sources_.end()) {
    SourceState& s = known->second;
    ++s.measurements;
    const double dt = static_cast<double>(m.utime - s.utime) * 1e-6;
    if (!params_.update.due(m.odometry - s.odometry, dt, s.measurements)) return std::nullopt;
  }
  sources_[source] = SourceState{m.odometry, m.utime, 0};

  // Propagate by the odometry increment since the last propagation.
  if (last_odometry_) {
    const mrpt::poses::CPose3D u = m.odometry - *last_odometry_;  // last⁻¹ ⊕ current
    report.odometry_jump = std::hypot(u.x(), u.y()) > params_.max_odometry_jump;
    propagate(u);
  }
  report.predict_ms = msSince(start);
  last_odometry_ = m.odometry;
  ++num_updates_;

  // Reweight.
  const auto weighing = std::chrono::steady_clock::now();
  std::vector<double> log_likelihoods;
  reweigh(m, log_likelihoods, &report);
  report.weight_ms = msSince(weighing);
  const auto resampling = std::chrono::steady_clock::now();
  size_t readings = 0;
  for (const TermReport& t : report.terms) readings += t.readings;
  const double beams = readings > 0 ? static_cast<double>(readings) : 1.0;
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

    // Normalise.
    particles_.addLogLikelihoods(log_likelihoods);
    report.effective_sample_size = particles_.effectiveSampleSize();

    // Resample.
    ++updates_since_resampling_;
    const double inject_fraction =
        params_.recovery && mode_ != Mode::Global
            ? std::min(params_.recovery_max_fraction, std::max(0.0, 1.0 - w_fast_ / (0.5 * w_slow_)))
            : 0.0;
    if (params_.resample.due(report.effective_sample_size, particles_.size(), updates_since_resampling_) ||
        inject_fraction > 0) {
      resample();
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
        // A fixed-count filter shrinks to its tracking size; KLD-sampling has shrunk already.
        if (!params_.resample.kld.enabled && particles_.size() > params_.num_particles)
          particles_.resample(ResamplingScheme::LowVariance, rng_, params_.num_particles);
      }
    } else {
      mode_ = report.injected > 0 ? Mode::Lost : Mode::Tracking;
    }
  }
  report.particles_after = particles_.size();
  report.resample_ms = msSince(resampling);
  report.update_ms = msSince(start);
  return report;
}

}  // namespace hmcl::localization
