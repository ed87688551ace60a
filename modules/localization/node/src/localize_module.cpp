#include "hmcl/core/exit_codes.hpp"
#include "hmcl/localization/filter_setup.hpp"
#include "hmcl/localization/input_checks.hpp"
#include "hmcl/localization/measurement_sync.hpp"
#include "hmcl/localization/node.hpp"
#include "hmcl/localization/odometry_restart.hpp"
#include "hmcl/localization/pose_conversions.hpp"
#include "hmcl/localization/resume_state.hpp"
#include "hmcl/map/occupancy_map.hpp"

#include <hmcl/ins_t.hpp>
#include <hmcl/joint_state_t.hpp>
#include <hmcl/localization_status_t.hpp>
#include <hmcl/odometry_t.hpp>
#include <hmcl/particle_cloud_t.hpp>
#include <hmcl/pose_cov_t.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace hmcl::localization {
namespace {

using mrpt::poses::CPose3D;

// "x,y,z,roll,pitch,yaw" -> 6 numbers (m, rad); an angle may say "deg" ("0,0,90deg").
std::vector<double> parseSix(const std::string& text, const std::string& what) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const bool degrees = v.size() >= 3 && item.size() > 3 && item.compare(item.size() - 3, 3, "deg") == 0;
    if (degrees) item.resize(item.size() - 3);
    size_t used = 0;
    try {
      v.push_back(std::stod(item, &used));
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size())
      throw UsageError(what + ": '" + text + "' is not six comma-separated numbers x,y,z,roll,pitch,yaw");
    if (degrees) v.back() *= M_PI / 180.0;
  }
  if (v.size() != 6) throw UsageError(what + ": expected x,y,z,roll,pitch,yaw, got '" + text + "'");
  return v;
}

// Radians are easily mistaken for degrees: |angle| > 2π is refused with a word on units.
void requireRadians(const std::vector<double>& pose, const std::string& what) {
  const char* names[] = {"roll", "pitch", "yaw"};
  for (int k = 0; k < 3; ++k) {
    if (std::abs(pose[3 + k]) > 2 * M_PI) {
      std::ostringstream msg;
      msg << what << ": " << names[k] << " " << pose[3 + k]
          << " is outside [-2π, 2π]: angles are in radians (for degrees write e.g. " << pose[3 + k]
          << "deg on the command line, or convert: " << pose[3 + k] << "° = " << pose[3 + k] * M_PI / 180 << " rad)";
      throw UsageError(msg.str());
    }
  }
}

class LocalizeModule : public Module {
 public:
  static constexpr double kGlobalVariance = 1e4;  // [m²]

  LocalizeModule(const ModuleContext& ctx, const LocalizeOptions& options)
      : bus_(ctx.bus), channels_(ctx.channels), robot_(kinematics::RobotConfig::fromConfig(ctx.config)) {
    const Config& config = ctx.config;
    const Config loc = config.sectionOrEmpty("localization");
    particles_every_ = loc.getInRange<int>("publish_particles_every", 0, 1000000, 5);
    particles_max_ = static_cast<size_t>(loc.getInRange<int>("publish_particles_max", 1, 10000000, 1000));

    map_ = std::make_unique<map::OccupancyMap>(map::OccupancyMap::load(options.map_path));
    setup_ = buildFilter(config, map_.get());
    if (setup_.terms.empty()) throw ConfigError(config.file() + ": 'observation:' lists no term; the filter would only dead-reckon");
    localizer_ = setup_.makeLocalizer();

    robot_model_ = std::make_unique<kinematics::RobotModel>(robot_.loadModel());
    if (!robot_.imu_frame.empty())
      imu_in_torso_ = robot_model_->chain(robot_.torso_link, robot_.imu_frame).pose(kinematics::JointPositions{});
    for (const SensorConfig& s : setup_.sensors) addSensor(config, s);
    sync_ = std::make_unique<MeasurementSync>(!joint_names_.empty(), !robot_.imu_frame.empty());

    // Initial pose: a command-line flag wins over the config file (--global included); two
    // command-line sources for it are an error. Else the config's, else wait for INITIAL_POSE.
    const bool set_pose = isOverridden(options.overrides, "localization.initial_pose");
    if (set_pose && (!options.initial_pose.empty() || options.global))
      throw UsageError(std::string("--set localization.initial_pose and ") +
                       (options.global ? "--global" : "--initial-pose") + " conflict: give one");
    std::optional<std::vector<double>> initial;
    if (!options.initial_pose.empty()) {
      initial = parseSix(options.initial_pose, "--initial-pose");
      requireRadians(*initial, "--initial-pose");
      if (loc.has("initial_pose")) {
        loc.markUsed("initial_pose");
        std::fprintf(stderr, "hmcl-localize: --initial-pose: not starting from localization.initial_pose of %s\n",
                     config.file().c_str());
      }
    } else if (loc.has("initial_pose")) {
      const std::vector<double> from_config = loc.getVector("initial_pose", 6);
      if (options.global) {
        std::fprintf(stderr, "hmcl-localize: --global: not starting from localization.initial_pose of %s\n",
                     config.file().c_str());
      } else {
        initial = from_config;
        requireRadians(*initial, set_pose ? std::string("--set localization.initial_pose")
                                          : config.file() + ": key 'localization.initial_pose'");
      }
    }
    const std::vector<double> stddev =
        loc.has("initial_stddev") ? loc.getVector("initial_stddev", 6) : std::vector<double>{0.05, 0.05, 0.02, 0.02, 0.02, 0.05};
    if (initial) initializeAt(*initial, stddev);
    global_pending_ = options.global;
    asked_global_ = options.global;

    // Warm start: a state file left by an earlier run (killed or restarted) is used at the first
    // scan if its estimate is at most resume_max_age older than that scan (message time).
    state_file_ = loc.get<std::string>("state_file", "");
    resume_max_age_s_ = loc.getInRange<double>("resume_max_age", 0.0, 1e6, 10.0);
    if (!state_file_.empty()) {
      std::string why;
      resume_ = readResumeState(state_file_, &why);
      if (!why.empty()) std::fprintf(stderr, "hmcl-localize: warning: not resuming: %s\n", why.c_str());
      if (resume_)
        std::fprintf(stderr, "hmcl-localize: %s: estimate of utime %lld found; resuming from it at the first scan "
                     "if that is at most %g s later\n", state_file_.c_str(), static_cast<long long>(resume_->utime),
                     resume_max_age_s_);
    }

    bus_.subscribe<odometry_t>(channels_.odometry, [this](const odometry_t& m) { onOdometry(m); });
    if (!joint_names_.empty())
      bus_.subscribe<joint_state_t>(channels_.joint_state, [this](const joint_state_t& m) { onJoints(m); });
    if (!robot_.imu_frame.empty()) bus_.subscribe<ins_t>(channels_.imu, [this](const ins_t& m) { onImu(m); });
    bus_.subscribe<pose_cov_t>(channels_.initial_pose, [this](const pose_cov_t& m) { onInitialPose(m); });
  }

  std::string summary() const override {
    const auto& s = sync_->stats();
    std::ostringstream out;
    out << localizer_->numUpdates() << " filter updates";
    if (localizer_->numUpdates() > 0) {
      char mean[32];
      std::snprintf(mean, sizeof mean, "%.1f", total_update_ms_ / localizer_->numUpdates());
      out << " (mean " << mean << " ms)";
    }
    out << ", " << s.scans_in << " scans (" << s.scans_superseded << " superseded, " << s.scans_before_odometry
        << " before odometry), " << unlikely_updates_ << " all-unlikely updates, " << odometry_jumps_
        << " odometry jumps, " << odometry_restarts_.restarts() << " odometry restarts; rejected: " << rejected()
        << " (" << bus_.decodeErrors() << " undecodable, " << invalid_input_.count() << " invalid values, "
        << s.non_finite << " NaN/inf, " << s.time_backwards << " time backwards, " << s.time_jumps << " time jumps, "
        << s.scans_future << " scans from the future, " << odometry_restarts_.dropped()
        << " unconfirmed odometry restarts)";
    if (resumes_ > 0) out << "; warm start from " << state_file_;
    for (const auto& term : localizer_->terms())
      if (const std::string learned = term->learnedSummary(); !learned.empty()) out << "; " << term->name() << ": " << learned;
    if (const std::string drift = localizer_->driftLearner().summary(); !drift.empty()) out << "; " << drift;
    return out.str();
  }

  // What an empty run lacked, and what to run instead.
  std::vector<Problem> runProblems(const std::string& source) const override {
    if (localizer_->numUpdates() > 0) return {};
    const auto& in = bus_.receivedCounts();
    const auto count = [&](const std::string& c) { return in.count(c) ? in.at(c) : int64_t{0}; };
    std::vector<Problem> problems;
    if (count(channels_.odometry) == 0)
      problems.push_back({true, "no " + channels_.odometry + " in " + source + " — run hmcl-odometry first (hmcl-odometry "
                                "--config config/robots/nao/odometry.yaml --log IN --out WITH_ODOMETRY.lcmlog)"});
    std::string ranges;  // the sensors' channels, for the messages below
    bool any_range = false;
    for (const Sensor& sensor : sensors_) {
      ranges += (ranges.empty() ? "" : " or ") + sensor.channel;
      any_range = any_range || count(sensor.channel) > 0;
    }
    if (!any_range)
      problems.push_back({true, "no " + ranges + " in " + source + " — the filter needs its sensors' messages (config "
                                "'sensors:' lists which channels it reads)"});
    if (!localizer_->initialized() && !asked_global_ && count(channels_.initial_pose) == 0)
      problems.push_back({true, "no initial pose: give --initial-pose x,y,z,roll,pitch,yaw, --global, "
                                "localization.initial_pose in the config, or an " + channels_.initial_pose + " message"});
    if (problems.empty())
      problems.push_back({false, "0 filter updates: no " + ranges + " was matched with " + channels_.odometry +
                                     " (do their utimes overlap?)"});
    return problems;
  }

 private:
  // Every input message the filter did not see, all reasons (LOCALIZATION_STATUS.num_rejected).
  int64_t rejected() const {
    return bus_.decodeErrors() + invalid_input_.count() + sync_->stats().rejected() + odometry_restarts_.dropped();
  }

  struct Sensor {
    std::string name;
    std::string channel;
    std::unique_ptr<SensorHandler> handler;
    kinematics::KinematicChain chain;
    std::vector<size_t> joint_index;  // chain joint j is joint_names_[joint_index[j]]
  };

  void addSensor(const Config& config, const SensorConfig& s) {
    const Config section = config.section("sensors." + s.name);
    Sensor sensor;
    sensor.name = s.name;
    try {
      sensor.handler = makeSensorHandler(section.get<std::string>("handler", s.name));
    } catch (const ConfigError& e) {
      throw ConfigError(config.file() + ": sensors." + s.name + ": " + e.what() +
                        " (set sensors." + s.name + ".handler)");
    }
    const std::string frame = section.get<std::string>("frame", sensor.handler->defaultFrame(robot_));
    if (frame.empty())
      throw ConfigError(config.file() + ": sensors." + s.name + ": no frame (set robot." + s.name +
                        "_frame or sensors." + s.name + ".frame)");
    const std::string channel = section.get<std::string>("channel", sensor.handler->defaultChannel(channels_));
    sensor.channel = channel;
    sensor.chain = robot_model_->chain(robot_.torso_link, frame);
    for (const std::string& joint : sensor.chain.jointNames()) {
      auto it = std::find(joint_names_.begin(), joint_names_.end(), joint);
      if (it == joint_names_.end()) it = joint_names_.insert(joint_names_.end(), joint);
      sensor.joint_index.push_back(static_cast<size_t>(it - joint_names_.begin()));
    }
    const std::string name = s.name;
    sensor.handler->subscribe(
        bus_, channel, s.beams,
        [this, name](int64_t utime, observation::Beams beams) {
          if (sync_->addScan(name, utime, std::move(beams))) drain();
        },
        [this](const std::string& why) { invalid_input_.report(why); });
    sensors_.push_back(std::move(sensor));
  }

  void initializeAt(const std::vector<double>& p, const std::vector<double>& stddev) {
    const Eigen::AlignedBox3d bounds = map_->bounds();
    if (!bounds.contains(Eigen::Vector3d(p[0], p[1], std::clamp(p[2], bounds.min().z(), bounds.max().z())))) {
      std::ostringstream msg;
      msg << "initial pose (" << p[0] << ", " << p[1] << ", " << p[2] << ") is outside the map's bounds ["
          << bounds.min().transpose() << "] .. [" << bounds.max().transpose() << "]";
      throw std::runtime_error(msg.str());
    }
    Matrix6d cov = Matrix6d::Zero();
    for (int k = 0; k < 6; ++k) cov(k, k) = stddev[k] * stddev[k];
    localizer_->initializeGaussian(CPose3D(p[0], p[1], p[2], p[5], p[4], p[3]), cov);
  }

  void onInitialPose(const pose_cov_t& m) {
    const auto pose = checkedPose(m.pos, m.orientation);
    const auto cov = checkedCovariance(m.covariance);
    if (!pose || !cov)
      return invalid_input_.report("INITIAL_POSE with NaN/inf, a non-unit quaternion or a covariance that is not "
                                   "positive definite");
    // An x or y variance of 10^4 m² or more means "anywhere": global localization at the next scan.
    resume_.reset();  // a pose given now wins over the one saved before a restart
    if (m.covariance[0][0] >= kGlobalVariance || m.covariance[1][1] >= kGlobalVariance) {
      global_pending_ = true;
      return;
    }
    localizer_->initializeGaussian(*pose, *cov);
  }

  void onOdometry(const odometry_t& m) {
    const auto pose = checkedPose(m.pos, m.orientation);
    if (!pose) return invalid_input_.report("odometry with NaN/inf or a non-unit quaternion");
    if (!std::isfinite(m.torso_height)) return void(sync_->addOdometry(m.utime, *pose, m.torso_height));  // counted there
    // A restarted hmcl-odometry's new frame comes out mapped into the followed one.
    for (const OdometryInput& o : odometry_restarts_.add({m.utime, *pose, m.torso_height, m.step_count}))
      if (sync_->addOdometry(o.utime, o.pose, o.torso_height)) drain();
    if (const auto& restart = odometry_restarts_.justRestarted())
      std::fprintf(stderr, "hmcl-localize: %s restarted at utime %lld (step_count %lld -> %lld after %.3f s without "
                   "odometry): a new odometry frame, followed on from the estimate; the gap bridged by %.3f m of "
                   "walking at the velocity before it\n", channels_.odometry.c_str(),
                   static_cast<long long>(restart->utime), static_cast<long long>(restart->step_count_before),
                   static_cast<long long>(restart->step_count_after), restart->gap_s,
                   std::hypot(restart->bridged.x(), restart->bridged.y()));
  }

  void onImu(const ins_t& m) {
    const auto rp = checkedTorsoRollPitch(m.quat, imu_in_torso_.linear());
    if (!rp) return invalid_input_.report("IMU with NaN/inf or a non-unit quaternion");
    if (sync_->addImu(m.utime, rp->x(), rp->y())) drain();
  }

  void onJoints(const joint_state_t& m) {
    const auto q = chainJointPositions(joint_names_, m.joint_name, m.joint_position);
    if (!q) return invalid_input_.report("joint state without the sensor chains' joints (or NaN/inf there)");
    if (sync_->addJoints(m.utime, *q)) drain();
  }

  void drain() {
    while (auto scan = sync_->takeReady()) process(*scan);
  }

  // At the first scan after a (re)start with a saved state: start from the saved estimate moved by
  // the odometry since, instead of the initial pose or global localization, if it is recent enough.
  void resumeAt(const SyncedScan& scan) {
    const double age_s = static_cast<double>(scan.utime - resume_->utime) * 1e-6;
    if (age_s < 0 || age_s > resume_max_age_s_) {
      std::fprintf(stderr, "hmcl-localize: not resuming from %s: its estimate is %.3f s %s the first scan "
                   "(localization.resume_max_age: %g s)\n", state_file_.c_str(), std::abs(age_s),
                   age_s < 0 ? "newer than" : "older than", resume_max_age_s_);
      resume_.reset();
      return;
    }
    // The saved belief, then the motion model's prediction for the walk since (its noise grows
    // with the distance, as it would have over the updates the filter missed).
    const CPose3D pose = resumedPose(*resume_, scan.odometry);
    const CPose3D moved = scan.odometry - resume_->odometry;
    localizer_->initializeGaussian(resume_->pose, resume_->covariance);
    localizer_->restoreDrift(resume_->drift_correction, resume_->drift_metres);
    localizer_->propagate(moved);
    global_pending_ = false;
    ++resumes_;
    std::fprintf(stderr, "hmcl-localize: resumed from %s: (%.3f, %.3f, %.3f) m, yaw %.1f deg, xy stddev %.3f m; its "
                 "estimate is %.3f s old, odometry moved %.3f m since\n", state_file_.c_str(), pose.x(), pose.y(),
                 pose.z(), pose.yaw() * 180 / M_PI,
                 std::sqrt(std::max(0.0, resume_->covariance(0, 0) + resume_->covariance(1, 1))), age_s,
                 std::hypot(moved.x(), moved.y()));
    if (resume_->drift_metres > 0 && localizer_->driftLearner().params().enabled)
      std::fprintf(stderr, "hmcl-localize: resumed the odometry drift learned over %.1f m\n", resume_->drift_metres);
    resume_.reset();
  }

  void process(SyncedScan& scan) {
    if (resume_) resumeAt(scan);
    if (global_pending_) {
      const Eigen::Vector2d rp = scan.roll_pitch.value_or(Eigen::Vector2d::Zero());
      localizer_->initializeGlobal(scan.torso_height, rp.x(), rp.y());
      global_pending_ = false;
      std::fprintf(stderr, "hmcl-localize: global localization: %zu particles over %.1f m² of standable floor\n",
                   localizer_->particles().size(), localizer_->standableArea());
      publishParticles(scan.utime);  // the initial spread, before the first update concentrates it
    }
    const Sensor& sensor = *std::find_if(sensors_.begin(), sensors_.end(), [&](const Sensor& s) { return s.name == scan.sensor; });
    std::vector<double> q(sensor.joint_index.size());
    for (size_t j = 0; j < q.size(); ++j) q[j] = scan.joints.empty() ? 0.0 : scan.joints[sensor.joint_index[j]];
    Measurement m;
    m.utime = scan.utime;
    m.odometry = scan.odometry;
    m.ranges.push_back({scan.sensor, sensor.chain.pose(q), std::move(scan.beams)});
    m.torso_height = scan.torso_height;
    m.roll_pitch = scan.roll_pitch;
    const auto report = localizer_->update(m);
    if (!report) return;
    total_update_ms_ += report->update_ms;
    unlikely_updates_ += report->all_unlikely;
    if (report->odometry_jump) {
      ++odometry_jumps_;
      odometry_jump_warning_.report("at utime " + std::to_string(scan.utime));
    }
    publish(*report, scan.odometry);
  }

  void publish(const UpdateReport& report, const CPose3D& odometry) {
    const auto estimate = localizer_->estimate();
    // The odometry as hmcl-odometry publishes it now: a restarted hmcl-localize has not followed its restarts.
    if (!state_file_.empty()) saveState(report.utime, estimate, odometry_restarts_.toCurrentFrame(odometry));
    pose_cov_t pose{};
    pose.utime = report.utime;
    toArrays(estimate.mean, pose.pos, pose.orientation);
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) pose.covariance[r][c] = estimate.covariance(r, c);
    bus_.publish(channels_.pose_estimate, pose);

    localization_status_t status{};
    status.utime = report.utime;
    status.num_particles = static_cast<int32_t>(localizer_->particles().size());
    status.effective_sample_size = static_cast<float>(report.effective_sample_size);
    status.update_ms = static_cast<float>(report.update_ms);
    status.mode = static_cast<int8_t>(localizer_->mode());
    status.num_updates = localizer_->numUpdates();
    status.num_rejected = rejected();
    status.map_agreement = static_cast<float>(report.map_agreement);
    status.cluster_weight = static_cast<float>(report.cluster_weight);
    status.num_hypotheses = static_cast<int32_t>(report.hypotheses);
    status.xy_stddev = static_cast<float>(report.xy_stddev);
    status.corrected = report.corrected ? 1 : 0;
    status.num_injected = static_cast<int32_t>(report.injected);
    status.num_odometry_restarts = static_cast<int32_t>(odometry_restarts_.restarts());
    bus_.publish(channels_.localization_status, status);

    if (particles_every_ > 0 && localizer_->numUpdates() % particles_every_ == 1 % particles_every_) {
      publishParticles(report.utime);
    }
  }

  void saveState(int64_t utime, const PoseEstimate& estimate, const CPose3D& odometry) {
    const DriftLearner& drift = localizer_->driftLearner();
    const std::string error = writeResumeState(
        state_file_, {utime, estimate.mean, estimate.covariance, odometry, drift.correction(), drift.metresLearned()});
    if (!error.empty()) state_write_errors_.report(error);
  }

  void publishParticles(int64_t utime) {
    const ParticleSet& set = localizer_->particles();
    const size_t n = set.size(), count = std::min(n, particles_max_);
    const double log_sum = set.logWeightSum();  // log_weight = log(w / Σw) over the whole set
    particle_cloud_t cloud;
    cloud.utime = utime;
    cloud.num_particles = static_cast<int32_t>(count);
    cloud.pos.resize(count);
    cloud.orientation.resize(count);
    cloud.log_weight.resize(count);
    for (size_t k = 0; k < count; ++k) {
      const size_t i = k * n / count;  // evenly spaced subsample
      const Pose& p = set.pose(i);
      cloud.pos[k] = {static_cast<float>(p.position.x()), static_cast<float>(p.position.y()),
                      static_cast<float>(p.position.z())};
      cloud.orientation[k] = {static_cast<float>(p.rotation.w()), static_cast<float>(p.rotation.x()),
                              static_cast<float>(p.rotation.y()), static_cast<float>(p.rotation.z())};
      cloud.log_weight[k] = static_cast<float>(set.logWeight(i) - log_sum);
    }
    bus_.publish(channels_.particles, cloud);
  }

  Bus& bus_;
  const Channels& channels_;
  kinematics::RobotConfig robot_;
  std::unique_ptr<kinematics::RobotModel> robot_model_;
  Eigen::Isometry3d imu_in_torso_ = Eigen::Isometry3d::Identity();
  int particles_every_ = 5;
  size_t particles_max_ = 1000;
  std::unique_ptr<map::OccupancyMap> map_;
  FilterSetup setup_;
  std::unique_ptr<Localizer> localizer_;
  std::vector<Sensor> sensors_;
  std::vector<std::string> joint_names_;  // union of the sensor chains' joints
  std::unique_ptr<MeasurementSync> sync_;
  OdometryRestarts odometry_restarts_;
  bool global_pending_ = false, asked_global_ = false;
  double total_update_ms_ = 0;
  int64_t unlikely_updates_ = 0, odometry_jumps_ = 0;
  RateLimitedWarning odometry_jump_warning_{"odometry jump beyond filter.max_odometry_jump"};
  RateLimitedWarning invalid_input_{"input skipped"};
  std::string state_file_;  // localization.state_file; empty: no warm start
  double resume_max_age_s_ = 10.0;
  std::optional<ResumeState> resume_;  // read at start, used (or dropped) at the first scan
  int64_t resumes_ = 0;
  RateLimitedWarning state_write_errors_{"localization.state_file not written"};
};

}  // namespace

std::unique_ptr<Module> makeLocalizeModule(const ModuleContext& context, const LocalizeOptions& options) {
  return std::make_unique<LocalizeModule>(context, options);
}

}  // namespace hmcl::localization
