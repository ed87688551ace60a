#include "hmcl/localization/localizer.hpp"

#include "hmcl/localization/pose_conversions.hpp"

#include "chunked_loops.hpp"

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

namespace {
bool motionTriggered(const UpdatePolicy& p, const mrpt::poses::CPose3D& u) {
  return (p.min_distance >= 0 && std::hypot(u.x(), u.y()) >= p.min_distance) ||
         (p.min_rotation >= 0 && std::abs(u.yaw()) >= p.min_rotation);
}
}  // namespace

bool UpdatePolicy::movedEnough(const mrpt::poses::CPose3D& u) const {
  if (min_distance < 0 && min_rotation < 0) return true;  // no motion trigger: every update corrects
  return motionTriggered(*this, u);
}

bool UpdatePolicy::due(const mrpt::poses::CPose3D& u, double dt, int64_t measurements) const {
  return motionTriggered(*this, u) || (max_interval >= 0 && dt >= max_interval) || (every_n > 0 && measurements >= every_n);
}

UpdatePolicy UpdatePolicy::fromConfig(const Config& c) {
  UpdatePolicy p;
  p.min_distance = c.getInRange<double>("min_distance", -1.0, 100.0, p.min_distance);
  p.min_rotation = c.getInRange<double>("min_rotation", -1.0, 7.0, p.min_rotation);
  p.max_interval = c.getInRange<double>("max_interval", -1.0, 1e6, p.max_interval);
  p.every_n = c.getInRange<int>("every_n", 0, 1000000, p.every_n);
  p.per_source_correction = c.get<bool>("per_source_correction", p.per_source_correction);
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

LostPolicy LostPolicy::fromConfig(const Config& c) {
  LostPolicy p;
  p.min_agreement = c.getInRange<double>("min_agreement", 0.0, 1.0, p.min_agreement);
  p.after = c.getInRange<double>("after", 0.0, 1e6, p.after);
  p.track_agreement = c.getInRange<double>("track_agreement", 0.0, 1.0, p.track_agreement);
  p.switch_margin = c.getInRange<double>("switch_margin", 0.0, 1.0, p.switch_margin);
  p.relative_agreement = c.getInRange<double>("relative_agreement", 0.0, 1.0, p.relative_agreement);
  p.relative_for = c.getInRange<double>("relative_for", 0.0, 1e6, p.relative_for);
  if (p.track_agreement < p.min_agreement)
    throw ConfigError(c.file() + ": key '" + c.fullKey("track_agreement") + "': must be at least min_agreement");
  return p;
}

LocalizerParams LocalizerParams::fromConfig(const Config& c) {
  LocalizerParams p;
  p.num_particles = c.getInRange<size_t>("num_particles", 1, 10000000, p.num_particles);
  p.global_num_particles = c.getInRange<size_t>("global_num_particles", 1, 10000000, p.global_num_particles);
  p.global_particles_per_m2 = c.getInRange<double>("global_particles_per_m2", 0.0, 100000.0, p.global_particles_per_m2);
  p.update = UpdatePolicy::fromConfig(c.sectionOrEmpty("update"));
  p.resample = ResamplePolicy::fromConfig(c.sectionOrEmpty("resample"));
  p.lost = LostPolicy::fromConfig(c.sectionOrEmpty("lost"));
  const Config cluster = c.sectionOrEmpty("cluster");
  p.cluster.cell = cluster.getInRange<double>("cell", 0.01, 100.0, p.cluster.cell);
  p.cluster.yaw_cell = cluster.getInRange<double>("yaw_cell", 0.01, 2 * M_PI, p.cluster.yaw_cell);
  p.planar = c.get<bool>("planar", p.planar);
  p.converged_weight = c.getInRange<double>("converged_weight", 0.0, 1.0, p.converged_weight);
  p.recovery_local_xy = c.getInRange<double>("recovery_local_xy", 0.0, 100.0, p.recovery_local_xy);
  p.recovery_local_yaw = c.getInRange<double>("recovery_local_yaw", 0.0, 7.0, p.recovery_local_yaw);
  p.recovery_switch_updates = c.getInRange<int>("recovery_switch_updates", 1, 1000, p.recovery_switch_updates);
  p.recovery_switch_evidence = c.getInRange<double>("recovery_switch_evidence", 0.0, 1e9, p.recovery_switch_evidence);
  p.recovery_switch_distance = c.getInRange<double>("recovery_switch_distance", 0.0, 1e6, p.recovery_switch_distance);
  p.recovery_switch_rotation = c.getInRange<double>("recovery_switch_rotation", 0.0, 1e6, p.recovery_switch_rotation);
  p.threads = c.getInRange<int>("threads", 1, 256, p.threads);
  p.seed = static_cast<uint32_t>(c.getInRange<int64_t>("seed", 0, 4294967295LL, p.seed));
  p.max_odometry_jump = c.getInRange<double>("max_odometry_jump", 0.0, 100.0, p.max_odometry_jump);
  p.converged_xy_stddev = c.getInRange<double>("converged_xy_stddev", 0.0, 100.0, p.converged_xy_stddev);
  p.global_cell_spacing = c.getInRange<double>("global_cell_spacing", 0.01, 10.0, p.global_cell_spacing);
  p.global_tempering = c.getInRange<double>("global_tempering", 1e-6, 1.0, p.global_tempering);
  p.map_sigma = c.getInRange<double>("map_sigma", -1.0, 10.0, p.map_sigma);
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
                     std::shared_ptr<const observation::HeightModel> ground, const DriftLearningParams& drift)
    : params_(params), motion_(motion), drift_(drift), terms_(std::move(terms)), ground_(std::move(ground)) {
  for (const auto& t : terms_)
    if (!t) throw std::invalid_argument("Localizer: null observation term");
  rng_.randomize(params_.seed);
  particles_.setThreads(params_.threads), probe_.setThreads(params_.threads);
}

void Localizer::initializeGaussian(const mrpt::poses::CPose3D& mean, const Matrix6d& given_covariance) {
  Matrix6d covariance = given_covariance;
  if (params_.planar) {  // z, roll and pitch are the robot's own: not spread
    for (int k = 2; k < 5; ++k) covariance.row(k).setZero(), covariance.col(k).setZero();
  }
  const Eigen::LLT<Matrix6d> llt(covariance + 1e-12 * Matrix6d::Identity());
  const Matrix6d L = llt.matrixL();
  if (llt.info() != Eigen::Success || !L.allFinite())
    throw std::invalid_argument("initial pose covariance is not positive definite");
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
  planar_z_ = center.position.z();
  resetRunState();
}

void Localizer::resetRunState() {
  last_odometry_.reset();
  last_corrected_odometry_.reset();
  w_slow_ = w_fast_ = 0;
  updates_since_resampling_ = 0;
  converged_streak_ = 0;
  disagreeing_since_ = -1;
  tracking_agreement_ = -1;
  lost_since_ = -1;
  sources_.clear();
  drift_estimate_.reset(), drift_odometry_.reset();  // what was learned stays: it is the robot's
  drift_pending_.clear();
  stopProbe();
  probe_quiet_ = 0;
  updateEstimate();
}

const std::vector<Eigen::Vector3d>& Localizer::standableCells() {
  if (standable_cells_.empty() && ground_) {
    standable_cells_ = ground_->standableCells(params_.global_cell_spacing, 0.5);
    if (params_.planar && !standable_cells_.empty()) {
      // A planar robot drives on one floor: the level with the most standable cells (tables,
      // shelves and upper storeys are not where it can be).
      std::map<long, size_t> per_level;
      for (const auto& c : standable_cells_) ++per_level[std::lround(c.z() / 0.1)];
      const long floor = std::max_element(per_level.begin(), per_level.end(), [](const auto& a, const auto& b) {
                           return a.second < b.second;
                         })->first;
      std::vector<Eigen::Vector3d> on_floor;
      for (const auto& c : standable_cells_)
        if (std::lround(c.z() / 0.1) == floor) on_floor.push_back(c);
      standable_cells_.swap(on_floor);
    }
  }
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

double Localizer::standableArea() {
  return static_cast<double>(standableCells().size()) * params_.global_cell_spacing * params_.global_cell_spacing;
}

void Localizer::initializeGlobal(double torso_height, double roll, double pitch) {
  standableCells();  // throws when there is none
  // KLD-sampling starts at its maximum and lets the count shrink as the particles converge.
  size_t count = params_.resample.kld.enabled ? params_.resample.kld.max_particles : params_.global_num_particles;
  // A sharp likelihood (a 360° lidar) has a narrow basin around the true pose: the start must put
  // particles into it however large the map, so the count grows with the floor area.
  if (params_.global_particles_per_m2 > 0)
    count = std::max(count, static_cast<size_t>(std::ceil(params_.global_particles_per_m2 * standableArea())));
  std::vector<Pose> poses(count);
  for (auto& pose : poses) pose = randomStandablePose(torso_height, roll, pitch);
  particles_.assign(std::move(poses));
  mode_ = Mode::Global;
  resetRunState();
}

bool Localizer::weighs(const ObservationTerm& term, const Measurement& m) const {
  if (!term.applies(m)) return false;
  switch (term.when) {
    case TermWhen::Always: return true;
    case TermWhen::Global: return mode_ == Mode::Global;
    case TermWhen::Tracking: return mode_ != Mode::Global;
  }
  return true;
}

void Localizer::propagate(const mrpt::poses::CPose3D& increment) { propagate(particles_, increment); }

void Localizer::propagate(ParticleSet& set, const mrpt::poses::CPose3D& increment) {
  // Computed once, before the threads start: CPose3D computes yaw/pitch/roll lazily in its const
  // accessors (a mutable cache), so threads reading one shared increment would race on it.
  const MotionModel::Spread spread = motion_.spread(increment);
  // Fixed-size chunks, each with its own generator seeded from the filter's: the samples depend
  // on the seed and the particle count only, not on the number of threads.
  const size_t n = set.size();
  const size_t chunks = (n + kPredictChunk - 1) / kPredictChunk;
  if (chunk_rngs_.size() < chunks) chunk_rngs_.resize(chunks);
  for (size_t c = 0; c < chunks; ++c) chunk_rngs_[c].randomize(rng_.drawUniform32bit());
#pragma omp parallel for num_threads(std::max(1, params_.threads)) schedule(static) if (chunks > 1)
  for (size_t c = 0; c < chunks; ++c) {
    const size_t end = std::min(n, (c + 1) * kPredictChunk);
    for (size_t i = c * kPredictChunk; i < end; ++i) {
      double v[6];  // x, y, z, yaw, pitch, roll
      MotionModel::draw(spread, chunk_rngs_[c], v);
      Pose& pose = set.pose(i);
      pose = pose.compose(Pose{geometry::quaternionFromYawPitchRoll(v[3], v[4], v[5]), Eigen::Vector3d(v[0], v[1], v[2])});
    }
  }
}

void Localizer::reweigh(const Measurement& m, std::vector<double>& out, UpdateReport* report) {
  reweigh(particles_, m, out, report);
}

void Localizer::reweigh(const ParticleSet& set, const Measurement& m, std::vector<double>& out, UpdateReport* report) {
  const size_t n = set.size();
  std::vector<size_t> active;
  double cost = 0;
  for (size_t k = 0; k < terms_.size(); ++k)
    if (weighs(*terms_[k], m)) active.push_back(k), cost += terms_[k]->relativeCost(m);
  term_values_.resize(terms_.size());
  for (size_t k : active) term_values_[k].resize(n);
  const int threads = static_cast<double>(n) * cost >= kMinParallelWork ? std::max(1, params_.threads) : 1;
  if (thread_scratch_.size() < static_cast<size_t>(threads)) thread_scratch_.resize(static_cast<size_t>(threads));
  std::vector<double> term_ms(static_cast<size_t>(threads) * active.size(), 0.0);
  // The filter's own cloud decides what its terms skip, and only while it tracks with nothing
  // suspicious: no recovery probe running, and the last estimate agreed with the map at least as
  // much as lost.track_agreement asks of a converged cloud. Otherwise every beam's evidence counts:
  // a cloud that sits off (after a kidnap, on a twin) would skip the beams that say so, and look
  // fine to the likelihood averages that start recovery. A recovery probe is weighed on the beams
  // the cloud was weighed on in this update, so that the two compare fairly.
  if (&set == &particles_) {
    const bool agreed = last_map_agreement_ < 0 || last_map_agreement_ >= params_.lost.track_agreement;
    const bool tracking = mode_ == Mode::Tracking && probe_.size() == 0 && agreed;
    for (size_t k : active) terms_[k]->prepare(set, m, tracking);
  }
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
        terms_[active[a]]->logLikelihoods(set, begin, end, m, thread_scratch_[static_cast<size_t>(t)],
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
    term.finish(set, m, values.data());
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
      if (!weighs(*term, m)) report->terms.push_back(TermReport{term->name()});
}

Pose Localizer::poseNear(const mrpt::poses::CPose3D& around) {
  // Position and heading around a pose (the estimate); z, roll and pitch as estimated (the torso
  // height and attitude are measured, and a planar robot keeps them anyway).
  Pose center = Pose::fromCPose3D(around);
  const Pose estimate = Pose::fromCPose3D(estimate_.estimate.mean);
  center.position.z() = estimate.position.z();
  const double dx = params_.recovery_local_xy * rng_.drawGaussian1D_normalized();
  const double dy = params_.recovery_local_xy * rng_.drawGaussian1D_normalized();
  const double dyaw = params_.recovery_local_yaw * rng_.drawGaussian1D_normalized();
  return {(Eigen::AngleAxisd(dyaw, Eigen::Vector3d::UnitZ()) * center.rotation).normalized(),
          center.position + Eigen::Vector3d(dx, dy, 0)};
}

Pose Localizer::alternativePose(const Measurement& m, bool global) {
  if (!global) return poseNear(estimate_.estimate.mean);
  const Pose center = Pose::fromCPose3D(estimate_.estimate.mean);
  const Eigen::Vector2d estimated_rp = center.rollPitch();
  // Roll and pitch as measured (IMU), else as estimated; a planar robot keeps its own.
  const bool measured = m.roll_pitch && !params_.planar;
  Pose pose = randomStandablePose(params_.planar ? 0.0 : m.torso_height.value_or(0.0),
                                  measured ? m.roll_pitch->x() : estimated_rp.x(),
                                  measured ? m.roll_pitch->y() : estimated_rp.y());
  if (params_.planar) pose.position.z() = center.position.z();
  return pose;
}

void Localizer::stopProbe() {
  probe_.assign({});
  probe_wins_ = 0;
  probe_evidence_ = 0;
  probe_walked_ = probe_turned_ = 0;
  probe_odometry_.reset();
  jump_origin_.reset();
  jump_corrections_ = 0;
}

void Localizer::runProbe(const Measurement& m, double main_best, UpdateReport& report) {
  // Augmented MCL's signal (Thrun et al. Table 8.3: the short-term likelihood average fell below
  // the long-term one) or a map agreement below lost.min_agreement starts the probe; LOST keeps it
  // running. (With tempered beams the likelihood ratio is flattened, so the agreement is the
  // signal that fires first.)
  // An odometry jump too: the glitch hypothesis (no such motion) is tried for 20 corrections.
  if (jump_origin_ && ++jump_corrections_ > 20) jump_origin_.reset();
  const bool suspicious = mode_ == Mode::Lost || w_fast_ < 0.5 * w_slow_ || jump_origin_ ||
                          (report.map_agreement >= 0 && report.map_agreement < params_.lost.min_agreement);
  probe_quiet_ = suspicious ? 0 : probe_quiet_ + 1;
  if (probe_.size() == 0 && !suspicious) return;
  if (probe_quiet_ >= 10) return stopProbe();  // evidence good again for a while
  const bool global_ok = ground_ && (m.torso_height || params_.planar);
  // While LOST the search is global: twice the size, half of it redrawn per correction.
  const bool lost = mode_ == Mode::Lost;
  const size_t size = (lost ? 2 : 1) * std::max<size_t>(1, static_cast<size_t>(params_.recovery_max_fraction *
                                                                                 static_cast<double>(params_.num_particles)));
  // Top up to full size, else refresh a quarter: half around the estimate (drift, a slip), half
  // anywhere (a kidnap); all anywhere once LOST.
  std::vector<Pose> poses = probe_.poses();
  if (poses.size() > size) {  // back from LOST's larger search: keep a random subset
    for (size_t k = 0; k < size; ++k) std::swap(poses[k], poses[k + rng_.drawUniform32bit() % (poses.size() - k)]);
    poses.resize(size);
  }
  const size_t fresh = poses.size() < size ? size - poses.size() : size / (lost ? 2 : 4);
  for (size_t k = 0; k < fresh; ++k) {
    // After an odometry jump a quarter go around where the glitch hypothesis puts the robot.
    const bool near_jump_origin = jump_origin_ && k % 4 == 0;
    const bool global = !near_jump_origin && global_ok && (lost || k % 2 == 1);
    const Pose pose = near_jump_origin ? poseNear(*jump_origin_) : alternativePose(m, global);
    if (poses.size() < size) poses.push_back(pose);
    else poses[rng_.drawUniform32bit() % poses.size()] = pose;
  }
  probe_.assign(std::move(poses));
  report.injected = fresh;
  std::vector<double> log_likelihoods;
  reweigh(probe_, m, log_likelihoods);
  double best = -std::numeric_limits<double>::infinity();
  size_t best_index = 0;
  for (size_t i = 0; i < log_likelihoods.size(); ++i)
    if (std::isfinite(log_likelihoods[i]) && log_likelihoods[i] > best) best = log_likelihoods[i], best_index = i;
  // The probe's best must beat the cloud's best in `recovery_switch_updates` corrections in a row
  // (the robot moves in between, so the views differ), and either the filter is LOST (the map has
  // disagreed with the scans at the estimate for a while) or the advantage summed over the streak
  // reaches `recovery_switch_evidence`. In a building of repeated rooms and corridors a pose
  // elsewhere often fits a partly unmapped view better for a while; one scan that fits elsewhere
  // by chance, or a door open for a few seconds, does not make the switch.
  if (best > main_best) {
    if (probe_wins_ > 0 && probe_odometry_) {
      const mrpt::poses::CPose3D u = m.odometry - *probe_odometry_;
      probe_walked_ += std::hypot(u.x(), u.y());
      probe_turned_ += std::abs(u.yaw());
    }
    ++probe_wins_;
    probe_evidence_ += best - main_best;
  } else {
    probe_wins_ = 0, probe_evidence_ = 0;
    probe_walked_ = probe_turned_ = 0;
  }
  probe_odometry_ = m.odometry;
  // The probe is a global search: weighed like global localization (annealed), so that a
  // symmetric building's look-alike poses both stay in it until views tell them apart.
  if (params_.global_tempering != 1.0)
    for (double& l : log_likelihoods) l *= params_.global_tempering;
  probe_.addLogLikelihoods(log_likelihoods);
  const bool new_views =
      probe_walked_ >= params_.recovery_switch_distance || probe_turned_ >= params_.recovery_switch_rotation;
  // A cloud that still explains the scan as a tracked pose does (agreement at least
  // lost.track_agreement) is kept: in a symmetric corridor the mirror pose may fit a cluttered view
  // better for a while, and with a short view (no return beyond a few metres) some place elsewhere
  // fits almost perfectly; neither is a reason to leave a pose that agrees with the map. The one
  // exception is right after an odometry jump, when "the jump was real" and "the jump was a glitch"
  // are two hypotheses of comparable prior: a pose near the glitch hypothesis that agrees by
  // lost.switch_margin more replaces the cloud. A scan with no figure (every beam without a return)
  // shows no disagreement.
  const auto cloudMayGo = [&] {
    if (report.map_agreement < 0) return false;
    if (report.map_agreement < params_.lost.track_agreement) return true;
    if (!jump_origin_) return false;
    const Pose& candidate = probe_.poses()[best_index];
    const Pose origin = Pose::fromCPose3D(*jump_origin_);
    return (candidate.position - origin.position).head<2>().norm() <= 2 * params_.recovery_local_xy &&
           mapAgreement(m, candidate) >= report.map_agreement + params_.lost.switch_margin;
  };
  if (probe_wins_ >= params_.recovery_switch_updates && new_views &&
      (mode_ == Mode::Lost || probe_evidence_ >= params_.recovery_switch_evidence) && cloudMayGo()) {
    particles_ = probe_;
    particles_.resample(ResamplingScheme::LowVariance, rng_, params_.num_particles);
    stopProbe();
    report.switched = true;
    mode_ = Mode::Lost;  // until the new cloud has converged
    converged_streak_ = 0;
    w_slow_ = w_fast_ = 0;
    return;
  }
  probe_.resample(ResamplingScheme::LowVariance, rng_);
}

void Localizer::updateEstimate() {
  estimate_ = estimateDominantCluster(particles_, params_.cluster, params_.threads);
  if (params_.map_sigma > 0) {
    const double variance = params_.map_sigma * params_.map_sigma;
    Matrix6d& covariance = estimate_.estimate.covariance;
    covariance(0, 0) += variance, covariance(1, 1) += variance;
    if (!params_.planar) covariance(2, 2) += variance;
  }
}

double Localizer::mapAgreement(const Measurement& m) const {
  return mapAgreement(m, Pose::fromCPose3D(estimate_.estimate.mean));
}

double Localizer::mapAgreement(const Measurement& m, const Pose& at) const {
  size_t consistent = 0, scored = 0;
  for (const auto& term : terms_) {
    if (!weighs(*term, m)) continue;
    size_t n = 0;
    consistent += term->consistentReadings(at, m, n);
    scored += n;
  }
  return scored > 0 ? static_cast<double>(consistent) / static_cast<double>(scored) : -1.0;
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
  SourceState& source_state = sources_[source];
  source_state.odometry = m.odometry, source_state.utime = m.utime, source_state.measurements = 0;

  // Propagate by the odometry increment since the last propagation.
  if (last_odometry_) {
    const mrpt::poses::CPose3D u = m.odometry - *last_odometry_;  // last⁻¹ ⊕ current
    report.odometry_jump = std::hypot(u.x(), u.y()) > params_.max_odometry_jump;
    if (report.odometry_jump && params_.recovery && mode_ != Mode::Global) {
      jump_origin_ = estimate_.estimate.mean, jump_corrections_ = 0;
    } else if (jump_origin_) {
      jump_origin_ = *jump_origin_ + u;
    }
    propagate(u);
    if (probe_.size() > 0) propagate(probe_, u);
  }
  report.predict_ms = msSince(start);
  last_odometry_ = m.odometry;
  ++num_updates_;

  // Correct only after motion: a robot standing still sees the same scene again and again, and
  // counting each view as new evidence would collapse the cloud onto a few particles. An update
  // due by time or count alone reports the quality at the unchanged estimate.
  // One gate for all sources by default; per source, a depth cloud right after a lidar
  // correction is a new view, not the same one again.
  std::optional<mrpt::poses::CPose3D>& corrected_at =
      params_.update.per_source_correction ? source_state.corrected_odometry : last_corrected_odometry_;
  const bool moved = !corrected_at || params_.update.movedEnough(m.odometry - *corrected_at);
  if (!moved) {
    for (const auto& term : terms_) report.terms.push_back(TermReport{term->name()});  // none applied
    report.effective_sample_size = particles_.effectiveSampleSize();
    updateEstimate();
    finishReport(m, report);
    report.particles_after = particles_.size();
    report.update_ms = msSince(start);
    return report;
  }
  corrected_at = m.odometry;
  report.corrected = true;

  // Reweight.
  const auto weighing = std::chrono::steady_clock::now();
  std::vector<double> log_likelihoods;
  reweigh(m, log_likelihoods, &report);
  // Annealing while GLOBAL: the first views are weighed over the whole map, where a corridor
  // and its mirror image, or two similar rooms, fit almost equally; at full strength one of them
  // takes all the weight in the first update. Flattened, the hypotheses survive until views
  // taken while walking tell them apart.
  if (mode_ == Mode::Global && params_.global_tempering != 1.0)
    for (double& l : log_likelihoods) l *= params_.global_tempering;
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
    updateEstimate();
    finishReport(m, report);
  } else {
    // Augmented MCL: short- and long-term averages of the per-beam observation likelihood.
    double w_avg = sumOverParticles(log_likelihoods.size(), params_.threads, [&](size_t i) {
      return std::isfinite(log_likelihoods[i]) ? std::exp(log_likelihoods[i] / beams) : 0.0;
    });
    w_avg /= static_cast<double>(log_likelihoods.size());
    if (w_slow_ == 0) w_slow_ = w_fast_ = w_avg;
    w_slow_ += params_.recovery_alpha_slow * (w_avg - w_slow_);
    w_fast_ += params_.recovery_alpha_fast * (w_avg - w_fast_);

    // Normalise, then the estimate from the weighted particles: before resampling and injection.
    particles_.addLogLikelihoods(log_likelihoods);
    report.effective_sample_size = particles_.effectiveSampleSize();
    updateEstimate();
    finishReport(m, report);

    // Resample. Recovery never touches these particles: alternatives are tried in a separate
    // probe set and replace the cloud only once they explain the scans better, update after update.
    ++updates_since_resampling_;
    if (params_.resample.due(report.effective_sample_size, particles_.size(), updates_since_resampling_)) {
      resample();
      report.resampled = true;
    }
    if (params_.recovery && mode_ != Mode::Global) runProbe(m, best, report);
  }
  updateMode(report);
  // Models that calibrate themselves learn only from scans at a tracked estimate that agrees with
  // the map: a wrong pose would teach them the wrong map.
  const bool tracked = report.corrected && !report.all_unlikely && !report.switched && mode_ == Mode::Tracking &&
                       report.map_agreement >= params_.lost.track_agreement;
  if (tracked) {
    const Pose at = Pose::fromCPose3D(estimate_.estimate.mean);
    for (const auto& term : terms_)
      if (weighs(*term, m)) term->learnAtEstimate(at, m);
  }
  if (report.corrected) learnDrift(m, tracked && !report.odometry_jump && !jump_origin_);
  if (mode_ != Mode::Tracking || report.switched) drift_pending_.clear();
  report.particles_after = particles_.size();
  report.resample_ms = msSince(resampling);
  report.update_ms = msSince(start);
  return report;
}

void Localizer::restoreDrift(const Eigen::Matrix3d& correction, double metres) {
  if (!drift_.params().enabled) return;
  drift_.restore(correction, metres);
  motion_.setDriftCorrection(drift_.correction());
}

void Localizer::learnDrift(const Measurement& m, bool eligible) {
  if (!drift_.params().enabled) return;
  // A pair needs two eligible corrections in a row: the estimate's motion between them against
  // the motion model's (M u', without the learned correction, which is what is being fitted).
  if (eligible && drift_estimate_ && drift_odometry_) {
    const mrpt::poses::CPose3D u = m.odometry - *drift_odometry_;
    const mrpt::poses::CPose3D e = estimate_.estimate.mean - *drift_estimate_;
    drift_pending_.push_back({m.utime, motion_.params().drift_matrix * MotionModel::planarPart(u), MotionModel::planarPart(e)});
  }
  if (eligible) drift_estimate_ = estimate_.estimate.mean, drift_odometry_ = m.odometry;
  else drift_estimate_.reset(), drift_odometry_.reset();
  // A pair is learned once the filter has kept tracking for settle_s after it without starting to
  // doubt the map: after a kidnap the estimate moves with the odometry, not the robot, until the
  // agreement drops, and those pairs would teach a wrong drift.
  const int64_t settled = std::min<int64_t>(m.utime - static_cast<int64_t>(drift_.params().settle_s * 1e6),
                                            disagreeing_since_ >= 0 ? disagreeing_since_ : m.utime);
  bool learned = false;
  while (!drift_pending_.empty() && drift_pending_.front().utime <= settled) {
    drift_.add(drift_pending_.front().predicted, drift_pending_.front().observed);
    drift_pending_.pop_front();
    learned = true;
  }
  if (learned) motion_.setDriftCorrection(drift_.correction());
}

void Localizer::finishReport(const Measurement& m, UpdateReport& report) const {
  report.map_agreement = mapAgreement(m);
  last_map_agreement_ = report.map_agreement;
  report.cluster_weight = estimate_.weight;
  report.hypotheses = estimate_.hypotheses;
  const Matrix6d& c = estimate_.estimate.covariance;
  report.xy_stddev = std::sqrt(std::max(c(0, 0), c(1, 1)));
}

void Localizer::updateMode(const UpdateReport& report) {
  // Disagreement with the map that lasts `lost.after` seconds means lost; a converged cluster that
  // agrees again means tracking (from global localization too). Stand-still updates count: time
  // standing at a wrong pose is time lost.
  // An update that explained no particle at all disagrees as much as one can.
  const bool agrees = !report.all_unlikely &&
                      (report.map_agreement < 0 || report.map_agreement >= params_.lost.min_agreement);
  if (agrees) disagreeing_since_ = -1;
  else if (disagreeing_since_ < 0) disagreeing_since_ = report.utime;
  const bool lost_long = disagreeing_since_ >= 0 &&
                         static_cast<double>(report.utime - disagreeing_since_) * 1e-6 >= params_.lost.after;
  // Odometry that jumped may have been a glitch or real (carried, slipped): the filter cannot know
  // where it is until the scans tell the two apart, so LOST until the glitch hypothesis is gone.
  if (report.odometry_jump && jump_origin_ && mode_ == Mode::Tracking) mode_ = Mode::Lost, lost_since_ = report.utime;
  if (mode_ == Mode::Tracking) {
    if (lost_long) {
      mode_ = Mode::Lost, lost_since_ = report.utime;
    } else if (report.corrected && report.map_agreement >= params_.lost.track_agreement) {
      tracking_agreement_ = tracking_agreement_ < 0 ? report.map_agreement
                                                    : tracking_agreement_ + 0.1 * (report.map_agreement - tracking_agreement_);
    }
    return;
  }
  // GLOBAL or LOST: converged when one compact cluster holds the weight and agrees with the map,
  // over three corrections in a row (right after the first updates the weight may sit on one
  // particle by chance).
  if (!report.corrected) return;
  const bool converged = !jump_origin_ && report.xy_stddev < params_.converged_xy_stddev &&
                         report.cluster_weight >= params_.converged_weight &&
                         (report.map_agreement < 0 || report.map_agreement >= params_.lost.track_agreement);
  const bool relative_applies = mode_ == Mode::Lost && tracking_agreement_ > 0 && report.map_agreement >= 0 &&
                                static_cast<double>(report.utime - lost_since_) * 1e-6 < params_.lost.relative_for;
  const bool back = !relative_applies || report.map_agreement >= params_.lost.relative_agreement * tracking_agreement_;
  converged_streak_ = converged && back ? converged_streak_ + 1 : 0;
  if (converged_streak_ < 3) return;
  converged_streak_ = 0;
  disagreeing_since_ = -1;
  // A fixed-count filter shrinks to its tracking size; KLD-sampling has shrunk already.
  if (mode_ == Mode::Global && !params_.resample.kld.enabled && particles_.size() > params_.num_particles)
    particles_.resample(ResamplingScheme::LowVariance, rng_, params_.num_particles);
  mode_ = Mode::Tracking;
  w_slow_ = w_fast_ = 0;  // the likelihood averages restart from the converged cloud
}

}  // namespace hmcl::localization
