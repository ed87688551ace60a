// hmcl's 6D Monte Carlo localization as steps with policies (the shape of beluga's MCL):
//   propagate (motion model per particle) → reweight (sum of the observation terms, log space) →
//   normalise → resample (when the resampling policy says so; fixed count or KLD-adaptive) →
//   estimate; the update policy decides when a measurement runs these steps at all.
// Plus initialization (pose or global) and kidnapped-robot recovery (augmented MCL).
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/localization/kld.hpp"
#include "hmcl/localization/motion_model.hpp"
#include "hmcl/localization/observation_term.hpp"
#include "hmcl/localization/particle_set.hpp"
#include "hmcl/observation/height_model.hpp"

#include <mrpt/poses/CPose3D.h>
#include <mrpt/random/RandomGenerators.h>

#include <Eigen/Geometry>

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hmcl::localization {

enum class Mode { Tracking = 0, Global = 1, Lost = 2, Uninitialized = 3 };  // = localization_status_t

// When a measurement runs an update: any one trigger suffices (the first measurement always does).
// Counted per source, i.e. per set of range sensors in the measurement: with a laser and a depth
// camera in one filter each sensor's scans update once it moved enough since its own last update.
struct UpdatePolicy {
  double min_distance = 0.05;  // [m] walked (odometry, xy) since the last update; 0: off
  double min_rotation = 0.1;   // [rad] turned since the last update; 0: off
  double max_interval = 2.0;   // [s] since the last update; 0: off
  int every_n = 0;             // every n-th measurement since the last update; 0: off (1: every one)
  // Whether to update, `measurements` measurements and `dt` seconds after the last update.
  bool due(const mrpt::poses::CPose3D& increment, double dt, int64_t measurements) const;
  static UpdatePolicy fromConfig(const Config& update_section);
};

// When to resample after an update, how, and to how many particles.
struct ResamplePolicy {
  enum class When { EffectiveSampleSize, EveryN, Always };
  When when = When::EffectiveSampleSize;
  double n_eff_threshold = 0.5;  // when = n_eff: resample when N_eff < threshold · J
  int every_n = 1;               // when = every_n: every n-th update
  ResamplingScheme scheme = ResamplingScheme::LowVariance;
  KldParams kld;                 // kld.enabled: the particle count adapts (Fox 2003)
  bool due(double effective_sample_size, size_t particles, int64_t updates_since_resampling) const;
  static ResamplePolicy fromConfig(const Config& resample_section);
};

struct LocalizerParams {
  size_t num_particles = 500;           // J while tracking (the initial count from a pose)
  size_t global_num_particles = 20000;  // J for global localization
  UpdatePolicy update;
  ResamplePolicy resample;
  int threads = 2;                      // weighting threads (results identical for any count)
  uint32_t seed = 1;
  double max_odometry_jump = 0.5;       // [m] odometry increment per update beyond which it is reported
  double converged_xy_stddev = 0.15;    // [m] global -> tracking when the xy std dev stays below
  double global_cell_spacing = 0.1;     // [m] grid of standable cells for global localization
  // Kidnapped-robot recovery (augmented MCL, Thrun et al. Table 8.3) on the per-beam likelihood.
  bool recovery = true;
  double recovery_alpha_slow = 0.01;
  double recovery_alpha_fast = 0.3;
  double recovery_max_fraction = 0.25;  // at most this fraction of particles injected per update
  // Below this best per-beam mean log-likelihood an update is "everything unlikely": the filter
  // keeps its particles and weights and reports it.
  double min_log_likelihood_per_beam = -20.0;

  static LocalizerParams fromConfig(const Config& filter_section);
};

// Per observation term and update.
struct TermReport {
  std::string name;
  bool applied = false;       // the measurement had this term's data
  size_t readings = 0;        // beams scored
  double best_log_likelihood = 0, mean_log_likelihood = 0;  // over particles
  double ms = 0;              // wall clock, slowest thread
};

struct UpdateReport {
  int64_t utime = 0;
  size_t particles_before = 0, particles_after = 0;
  double effective_sample_size = 0;   // before resampling
  bool resampled = false;
  size_t injected = 0;                // particles injected by recovery
  bool all_unlikely = false;          // the observation explained no particle; weights kept
  bool odometry_jump = false;         // the odometry increment exceeded max_odometry_jump
  double best_log_likelihood_per_beam = 0;
  int threads_used = 1;               // threads that actually ran the reweighting
  std::vector<TermReport> terms;
  double update_ms = 0;               // wall clock of this update, and of its steps:
  double predict_ms = 0, weight_ms = 0, resample_ms = 0;
};

class Localizer {
 public:
  // `ground` (may be null) gives the standable cells for global localization and recovery.
  Localizer(const LocalizerParams& params, const MotionModel& motion,
            std::vector<std::shared_ptr<const ObservationTerm>> terms,
            std::shared_ptr<const observation::HeightModel> ground = nullptr);

  // Particles ~ N(mean, covariance of x, y, z, roll, pitch, yaw).
  void initializeGaussian(const mrpt::poses::CPose3D& mean, const Matrix6d& covariance);
  // Particles spread over every standable cell of the map (all levels), yaw uniform, roll/pitch
  // and torso height as measured. Throws std::runtime_error when the map has no standable cell.
  void initializeGlobal(double torso_height, double roll, double pitch);

  // Runs the steps when the update policy says so; nullopt otherwise (and before initialization).
  std::optional<UpdateReport> update(const Measurement& measurement);

  bool initialized() const { return mode_ != Mode::Uninitialized; }
  Mode mode() const { return mode_; }
  int64_t numUpdates() const { return num_updates_; }
  const ParticleSet& particles() const { return particles_; }
  PoseEstimate estimate() const { return estimatePose(particles_, params_.threads); }
  const LocalizerParams& params() const { return params_; }
  const std::vector<std::shared_ptr<const ObservationTerm>>& terms() const { return terms_; }

  // Steps, public for tests and benchmarks.
  void propagate(const mrpt::poses::CPose3D& odometry_increment);
  // Per-particle log-likelihood of a measurement (sum of the terms); fills `report`'s term
  // entries and threads_used when given.
  void reweigh(const Measurement& measurement, std::vector<double>& out, UpdateReport* report = nullptr);

 private:
  Pose randomStandablePose(double torso_height, double roll, double pitch);
  size_t injectRandomParticles(const Measurement& m, double fraction);
  const std::vector<Eigen::Vector3d>& standableCells();
  void resample();

  LocalizerParams params_;
  MotionModel motion_;
  std::vector<std::shared_ptr<const ObservationTerm>> terms_;
  std::shared_ptr<const observation::HeightModel> ground_;
  ParticleSet particles_;
  mrpt::random::CRandomGenerator rng_;
  static constexpr size_t kPredictChunk = 4096;
  std::vector<mrpt::random::CRandomGenerator> chunk_rngs_;
  Mode mode_ = Mode::Uninitialized;
  int64_t num_updates_ = 0, updates_since_resampling_ = 0;
  std::optional<mrpt::poses::CPose3D> last_odometry_;  // at the last propagation
  struct SourceState {
    mrpt::poses::CPose3D odometry;  // at this source's last update
    int64_t utime = 0;
    int64_t measurements = 0;       // since then
  };
  std::map<std::string, SourceState> sources_;
  double w_slow_ = 0, w_fast_ = 0;
  int converged_streak_ = 0;
  std::vector<Eigen::Vector3d> standable_cells_;
  std::vector<std::vector<double>> term_values_;  // scratch: per term, per particle
  std::vector<TermScratch> thread_scratch_;
};

}  // namespace hmcl::localization
