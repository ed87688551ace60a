// hmcl's 6D Monte Carlo localization as composable steps: predict (motion model per particle),
// correct (range model × torso height × IMU roll/pitch, in log space), resample (low variance
// when N_eff is low), estimate; plus initialization (pose or global) and kidnapped-robot recovery.
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/localization/motion_model.hpp"
#include "hmcl/localization/particle_set.hpp"

#include "hmcl/observation/observation.hpp"

#include <mrpt/poses/CPose3D.h>
#include <mrpt/random/RandomGenerators.h>

#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <vector>

namespace hmcl::localization {

enum class Mode { Tracking = 0, Global = 1, Lost = 2, Uninitialized = 3 };  // = localization_status_t

struct LocalizerParams {
  size_t num_particles = 500;             // J while tracking
  size_t global_num_particles = 20000;    // J for global localization (reduced to J once converged)
  double resample_threshold = 0.5;        // resample when N_eff < threshold · J
  ResamplingMethod resampling = ResamplingMethod::LowVariance;
  double update_min_distance = 0.05;      // [m] walked since the last update
  double update_min_rotation = 0.1;       // [rad] turned since the last update
  double update_max_interval = 2.0;       // [s] since the last update
  int threads = 2;                        // weighting threads (results identical for any count)
  uint32_t seed = 1;
  bool use_height = true;
  bool use_attitude = true;
  double max_odometry_jump = 0.5;         // [m] odometry increment per update beyond which it is reported
  double converged_xy_stddev = 0.15;      // [m] global -> tracking when the xy std dev drops below
  double global_cell_spacing = 0.1;       // [m] grid of standable cells for global localization
  // Kidnapped-robot recovery (augmented MCL, Thrun et al. Table 8.3) on the per-beam likelihood.
  bool recovery = true;
  double recovery_alpha_slow = 0.01;
  double recovery_alpha_fast = 0.3;
  double recovery_max_fraction = 0.25;    // at most this fraction of particles injected per update
  // Below this best per-beam mean log-likelihood an update is "everything unlikely": the filter
  // keeps its particles and weights and reports it.
  double min_log_likelihood_per_beam = -20.0;

  static LocalizerParams fromConfig(const Config& filter_section);
};

// One synchronized measurement set at `utime`.
struct Measurement {
  int64_t utime = 0;
  mrpt::poses::CPose3D odometry;                   // torso in odom at utime
  Eigen::Isometry3d sensor_in_torso = Eigen::Isometry3d::Identity();
  const observation::Beams* beams = nullptr;       // range data in the sensor frame (may be empty)
  std::optional<double> torso_height;              // [m] from kinematics
  std::optional<Eigen::Vector2d> roll_pitch;       // [rad] from the IMU
};

struct UpdateReport {
  int64_t utime = 0;
  double effective_sample_size = 0;   // before resampling
  bool resampled = false;
  size_t injected = 0;                // particles injected by recovery
  bool all_unlikely = false;          // the observation explained no particle; weights kept
  bool odometry_jump = false;         // the odometry increment exceeded max_odometry_jump
  double best_log_likelihood_per_beam = 0;
  double update_ms = 0;               // wall clock of this update, and of its steps:
  double predict_ms = 0, weight_ms = 0, resample_ms = 0;
};

class Localizer {
 public:
  // The models must outlive the localizer; `range_model` may be null (no range correction).
  Localizer(const LocalizerParams& params, const MotionModel& motion, const observation::RangeModel* range_model,
            const observation::HeightModel* height_model, const observation::AttitudeModel* attitude_model);

  // Particles ~ N(mean, covariance of x, y, z, roll, pitch, yaw).
  void initializeGaussian(const mrpt::poses::CPose3D& mean, const Matrix6d& covariance);
  // Particles spread over every standable cell of the map (all levels), yaw uniform, roll/pitch
  // and torso height as measured. Throws std::runtime_error when the map has no standable cell.
  void initializeGlobal(double torso_height, double roll, double pitch);

  // Runs predict → correct → resample once the robot moved/turned enough or enough time passed
  // since the last update; nullopt otherwise (and before initialization).
  std::optional<UpdateReport> update(const Measurement& measurement);

  bool initialized() const { return mode_ != Mode::Uninitialized; }
  Mode mode() const { return mode_; }
  int64_t numUpdates() const { return num_updates_; }
  const ParticleSet& particles() const { return particles_; }
  PoseEstimate estimate() const { return estimatePose(particles_, params_.threads); }
  const LocalizerParams& params() const { return params_; }

  // Steps, public for tests and benchmarks.
  void predict(const mrpt::poses::CPose3D& odometry_increment);
  // Per-particle log-likelihood of a measurement (range beams + height + attitude).
  void computeLogLikelihoods(const Measurement& measurement, std::vector<double>& out);

 private:
  mrpt::poses::CPose3D randomStandablePose(double torso_height, double roll, double pitch);
  size_t injectRandomParticles(const Measurement& m, double fraction);
  const std::vector<Eigen::Vector3d>& standableCells();

  LocalizerParams params_;
  MotionModel motion_;
  const observation::RangeModel* range_model_;
  const observation::HeightModel* height_model_;
  const observation::AttitudeModel* attitude_model_;
  ParticleSet particles_;
  mrpt::random::CRandomGenerator rng_;
  static constexpr size_t kPredictChunk = 4096;
  std::vector<mrpt::random::CRandomGenerator> chunk_rngs_;
  Mode mode_ = Mode::Uninitialized;
  int64_t num_updates_ = 0;
  std::optional<mrpt::poses::CPose3D> last_odometry_;
  int64_t last_update_utime_ = 0;
  double w_slow_ = 0, w_fast_ = 0;
  int converged_streak_ = 0;
  std::vector<Eigen::Vector3d> standable_cells_;
  std::vector<Eigen::Isometry3f> sensor_poses_;  // scratch
};

}  // namespace hmcl::localization
