// hmcl's 6D Monte Carlo localization as steps with policies (the shape of beluga's MCL):
//   propagate (motion model per particle) → reweight (sum of the observation terms, log space) →
//   normalise → estimate (the heaviest cluster) → resample (when the resampling policy says so;
//   fixed count or KLD-adaptive) → recover (a probe set of alternatives, never in the estimate);
//   the update policy decides when a measurement runs these steps, and only motion makes one
//   correct. Plus initialization (pose or global), localization quality and LOST.
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/localization/kld.hpp"
#include "hmcl/localization/drift_learner.hpp"

#include <deque>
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
  // An update corrects (weighs, resamples) only when the robot moved min_distance or turned
  // min_rotation since the last correction; one due by max_interval or every_n alone reports the
  // quality at the unchanged estimate. With both motion triggers off every update corrects.
  double min_distance = 0.05;  // [m] walked (odometry, xy) since the last update; < 0: off
  double min_rotation = 0.1;   // [rad] turned since the last update; < 0: off
  double max_interval = 2.0;   // [s] since the last update; < 0: off
  int every_n = 0;             // every n-th measurement since the last update; 0: off (1: every one)
  // The correction's motion gate per source (each range sensor after its own last correction)
  // instead of one for all: sensors then no longer take turns by arrival order. Off by default.
  bool per_source_correction = false;
  // Whether the robot moved enough for a correction (min_distance or min_rotation).
  bool movedEnough(const mrpt::poses::CPose3D& increment) const;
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

// When the filter says it is lost, and when it is back (docs/localization.md, "Knowing when it is
// lost"). The figure is the map agreement at the estimate: the share of the range terms' beams
// that read what the map predicts there (within 3 σ of each model's hit part).
struct LostPolicy {
  double min_agreement = 0.25;  // below this for `after` seconds: LOST
  double after = 4.0;           // [s]
  double track_agreement = 0.4; // LOST/GLOBAL -> TRACKING needs at least this (and a converged cluster)
  // Recovery never replaces a cloud that agrees with the map (at least track_agreement), except
  // right after an odometry jump by a pose near where the jump would put it had it been a glitch
  // that agrees by at least this much more (the cloud may sit where a cluttered room half agrees).
  double switch_margin = 0.25;
  // LOST -> TRACKING also needs at least this share of the agreement the cloud had while it
  // tracked (an average over the updates that agreed at least track_agreement), for the first
  // `relative_for` seconds of LOST: a search that converges onto a pose which half explains the
  // scans (parallel walls 2 m off) is not back. After that the world may have changed (moved
  // furniture, a crowd) and track_agreement alone decides. 0: off.
  double relative_agreement = 0.8;
  double relative_for = 30.0;  // [s]
  static LostPolicy fromConfig(const Config& lost_section);
};

struct LocalizerParams {
  size_t num_particles = 500;           // J while tracking (the initial count from a pose)
  size_t global_num_particles = 20000;  // J for global localization
  // > 0: global localization starts with at least this many particles per m² of standable floor
  // (the cells × global_cell_spacing²), so that a larger map is searched as densely as a small one.
  double global_particles_per_m2 = 0;
  UpdatePolicy update;
  ResamplePolicy resample;
  LostPolicy lost;
  ClusterParams cluster;                // hypotheses for the estimate
  int threads = 2;                      // weighting threads (results identical for any count)
  uint32_t seed = 1;
  // A planar robot (wheeled base, fixed laser): z, roll and pitch never change by sampling, and
  // recovery and global localization keep them (z: the map's main floor at start).
  bool planar = false;
  double max_odometry_jump = 0.5;       // [m] odometry increment per update beyond which it is reported
  double converged_xy_stddev = 0.15;    // [m] global -> tracking when the xy std dev stays below
  double converged_weight = 0.9;        // ... and the heaviest cluster holds this share of the weight
  double global_cell_spacing = 0.1;     // [m] grid of standable cells for global localization
  double global_tempering = 0.1;        // log-likelihoods × this while GLOBAL (annealing; 1: off)
  // The map's own error, which no particle spread represents: a mapped surface lies anywhere
  // inside its voxel (uniform over the resolution r: std dev r / √12), and every beam of every scan
  // sees the same voxels, so no amount of evidence averages it away. Added to the reported x and y
  // variance (and z unless planar) of the estimate. < 0: r / √24 of the map (buildFilter: a position
  // is fixed by at least two surfaces, each quantized independently); 0: off. [m]
  double map_sigma = -1;
  // Kidnapped-robot recovery (augmented MCL, Thrun et al. Table 8.3) on the per-beam likelihood:
  // while tracking, particles are injected around the estimate (local); once LOST, anywhere.
  bool recovery = true;
  double recovery_alpha_slow = 0.01;
  double recovery_alpha_fast = 0.3;
  double recovery_max_fraction = 0.25;  // the probe set's size, relative to num_particles
  double recovery_local_xy = 0.5;       // [m] std dev of local injection around the estimate
  double recovery_local_yaw = 0.5;      // [rad]
  // Recovery tries alternatives (recovery_max_fraction × num_particles poses, half around the
  // estimate, half anywhere; all anywhere once LOST) in a probe set of its own, weighed with every
  // correction; the cloud is replaced by the probe when the probe's best pose beat the cloud's best
  // in `recovery_switch_updates` corrections in a row and either the filter is LOST or the summed
  // advantage reached `recovery_switch_evidence` (log-likelihood, as weighed: tempering applied).
  // The estimate never sees a probe particle.
  int recovery_switch_updates = 5;
  double recovery_switch_evidence = 150;
  // ... and over that streak the robot must have walked `recovery_switch_distance` or turned
  // `recovery_switch_rotation` (odometry): a few scans of one view that fit elsewhere (a pose beside
  // an unmapped cabinet that lines it up with a wall) are one piece of evidence, not many; a right
  // alternative keeps winning as new views come in.
  double recovery_switch_distance = 1.0;  // [m]
  double recovery_switch_rotation = 1.5;  // [rad]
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
  bool corrected = false;             // weighed (and maybe resampled); false: no motion since the last
                                      // correction, so the same view is not counted again
  size_t injected = 0;                // fresh alternatives drawn into recovery's probe set
  bool switched = false;              // the probe beat the cloud and replaced it (after the estimate)
  bool all_unlikely = false;          // the observation explained no particle; weights kept
  bool odometry_jump = false;         // the odometry increment exceeded max_odometry_jump
  double best_log_likelihood_per_beam = 0;
  // Localization quality at the estimate: share of beams agreeing with the map (-1: no term judges),
  // the heaviest cluster's weight share, the number of hypotheses, and the cluster's xy spread.
  double map_agreement = -1;
  double cluster_weight = 1;
  size_t hypotheses = 1;
  double xy_stddev = 0;               // [m] sqrt of the larger of var x, var y
  int threads_used = 1;               // threads that actually ran the reweighting
  std::vector<TermReport> terms;
  double update_ms = 0;               // wall clock of this update, and of its steps:
  double predict_ms = 0, weight_ms = 0, resample_ms = 0;
};

class Localizer {
 public:
  // `ground` (may be null) gives the standable cells for global localization and recovery.
  // `drift` (default: off) learns the odometry's systematic drift while tracking (DriftLearner).
  Localizer(const LocalizerParams& params, const MotionModel& motion,
            std::vector<std::shared_ptr<const ObservationTerm>> terms,
            std::shared_ptr<const observation::HeightModel> ground = nullptr, const DriftLearningParams& drift = {});

  // Particles ~ N(mean, covariance of x, y, z, roll, pitch, yaw).
  void initializeGaussian(const mrpt::poses::CPose3D& mean, const Matrix6d& covariance);
  // Particles spread over every standable cell of the map (all levels), yaw uniform, roll/pitch
  // and torso height as measured. Throws std::runtime_error when the map has no standable cell.
  // Their count: global_num_particles (KLD-sampling: its max_particles), at least
  // global_particles_per_m2 × standableArea().
  void initializeGlobal(double torso_height, double roll, double pitch);
  // [m²] standable floor of the map (all levels; a planar robot: its floor), as global localization
  // spreads the particles over it. Throws std::runtime_error when the map has no standable cell.
  double standableArea();

  // Runs the steps when the update policy says so; nullopt otherwise (and before initialization).
  std::optional<UpdateReport> update(const Measurement& measurement);

  bool initialized() const { return mode_ != Mode::Uninitialized; }
  Mode mode() const { return mode_; }
  int64_t numUpdates() const { return num_updates_; }
  const ParticleSet& particles() const { return particles_; }
  // The estimate of the last update (the heaviest cluster's; before any injection of that update).
  const PoseEstimate& estimate() const { return estimate_.estimate; }
  const ClusteredEstimate& clusteredEstimate() const { return estimate_; }
  const LocalizerParams& params() const { return params_; }
  const std::vector<std::shared_ptr<const ObservationTerm>>& terms() const { return terms_; }
  const DriftLearner& driftLearner() const { return drift_; }
  // A warm start's drift (ResumeState): the learner goes on from it (no-op while learning is off).
  void restoreDrift(const Eigen::Matrix3d& correction, double metres);
  const MotionModel& motionModel() const { return motion_; }

  // Steps, public for tests and benchmarks.
  void propagate(const mrpt::poses::CPose3D& odometry_increment);
  // Per-particle log-likelihood of a measurement (sum of the terms); fills `report`'s term
  // entries and threads_used when given.
  void reweigh(const Measurement& measurement, std::vector<double>& out, UpdateReport* report = nullptr);
  void propagate(ParticleSet& set, const mrpt::poses::CPose3D& odometry_increment);
  void reweigh(const ParticleSet& set, const Measurement& measurement, std::vector<double>& out,
               UpdateReport* report = nullptr);

 private:
  Pose randomStandablePose(double torso_height, double roll, double pitch);
  Pose poseNear(const mrpt::poses::CPose3D& center);
  Pose alternativePose(const Measurement& m, bool global);
  void runProbe(const Measurement& m, double main_best, UpdateReport& report);
  void stopProbe();
  // Whether `term` weighs `m` now: it applies to `m` and its `when` admits the current mode.
  bool weighs(const ObservationTerm& term, const Measurement& m) const;
  void updateEstimate();
  double mapAgreement(const Measurement& m) const;  // at the estimate
  double mapAgreement(const Measurement& m, const Pose& at) const;
  void updateMode(const UpdateReport& report);
  void finishReport(const Measurement& m, UpdateReport& report) const;
  void resetRunState();
  const std::vector<Eigen::Vector3d>& standableCells();
  void resample();
  void learnDrift(const Measurement& m, bool eligible);

  LocalizerParams params_;
  MotionModel motion_;
  DriftLearner drift_;
  // The tracked estimate and the odometry at the last correction the drift learner may use.
  std::optional<mrpt::poses::CPose3D> drift_estimate_, drift_odometry_;
  // Pairs (utime, M u', estimate increment) wait learn_drift.settle_s before the learner takes
  // them: a filter that doubts the map, goes LOST or is replaced by recovery drops what it saw meanwhile.
  struct DriftPair {
    int64_t utime;
    Eigen::Vector3d predicted, observed;
  };
  std::deque<DriftPair> drift_pending_;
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
    // At this source's last correction (UpdatePolicy::per_source_correction).
    std::optional<mrpt::poses::CPose3D> corrected_odometry;
  };
  std::map<std::string, SourceState> sources_;
  double w_slow_ = 0, w_fast_ = 0;
  int converged_streak_ = 0;
  mutable double last_map_agreement_ = -1;  // the last report's map agreement at the estimate (-1: none)
  int64_t disagreeing_since_ = -1;
  double tracking_agreement_ = -1;  // average map agreement while tracking (LostPolicy::relative_agreement)
  int64_t lost_since_ = -1;         // utime the filter went LOST      // utime since which the agreement stays below lost.min_agreement
  std::optional<mrpt::poses::CPose3D> last_corrected_odometry_;
  double planar_z_ = 0;                 // planar robots' z for global localization
  ClusteredEstimate estimate_;
  ParticleSet probe_;                   // recovery's alternatives (empty while evidence is good)
  int probe_wins_ = 0, probe_quiet_ = 0;
  double probe_evidence_ = 0;           // Σ (probe best − cloud best) over the current winning streak
  double probe_walked_ = 0, probe_turned_ = 0;  // [m], [rad] odometry over the current winning streak
  std::optional<mrpt::poses::CPose3D> probe_odometry_;  // at the probe's last correction
  // After an odometry jump: where the estimate would be had the jump been a glitch (the estimate
  // before it, moved by the increments since); recovery tries poses around it for a while.
  std::optional<mrpt::poses::CPose3D> jump_origin_;
  int jump_corrections_ = 0;            // probe corrections since the jump
  std::vector<Eigen::Vector3d> standable_cells_;
  std::vector<std::vector<double>> term_values_;  // scratch: per term, per particle
  std::vector<TermScratch> thread_scratch_;
};

}  // namespace hmcl::localization
