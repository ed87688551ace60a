// hmcl-localize: the 6D particle filter as an LCM process (live or batch). Wiring only: config,
// map and models are built here, the algorithm lives in modules/localization.
#include "hmcl/core/exit_codes.hpp"
#include "hmcl/core/process.hpp"
#include "hmcl/kinematics/robot_config.hpp"
#include "hmcl/localization/localizer.hpp"
#include "hmcl/localization/measurement_sync.hpp"
#include "hmcl/localization/pose_conversions.hpp"
#include "hmcl/map/occupancy_map.hpp"

#include <hmcl/ins_t.hpp>
#include <hmcl/joint_state_t.hpp>
#include <hmcl/localization_status_t.hpp>
#include <hmcl/odometry_t.hpp>
#include <hmcl/particle_cloud_t.hpp>
#include <hmcl/planar_lidar_t.hpp>
#include <hmcl/point_cloud_t.hpp>
#include <hmcl/pose_cov_t.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

namespace {

using hmcl::localization::Localizer;
using hmcl::localization::Matrix6d;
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
      throw hmcl::UsageError(what + ": '" + text + "' is not six comma-separated numbers x,y,z,roll,pitch,yaw");
    if (degrees) v.back() *= M_PI / 180.0;
  }
  if (v.size() != 6) throw hmcl::UsageError(what + ": expected x,y,z,roll,pitch,yaw, got '" + text + "'");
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
      throw hmcl::UsageError(msg.str());
    }
  }
}

struct Options {
  std::string map_path;
  std::string initial_pose;
  bool global = false;
  std::vector<hmcl::ConfigOverride> overrides;  // --set, to find conflicts with the flags
};

class LocalizeModule : public hmcl::Module {
 public:
  static constexpr double kGlobalVariance = 1e4;  // [m²]

  LocalizeModule(const hmcl::ModuleContext& ctx, const Options& options)
      : bus_(ctx.bus), channels_(ctx.channels), robot_(hmcl::kinematics::RobotConfig::fromConfig(ctx.config)) {
    const hmcl::Config& config = ctx.config;
    const hmcl::Config loc = config.section("localization");
    sensor_ = loc.getChoice("sensor", {"laser", "depth"}, "laser");
    const std::string model = loc.getChoice("model", {"endpoint", "raycasting"}, "raycasting");
    particles_every_ = loc.getInRange<int>("publish_particles_every", 0, 1000000, 5);
    particles_max_ = static_cast<size_t>(loc.getInRange<int>("publish_particles_max", 1, 10000000, 1000));

    robot_model_ = std::make_unique<hmcl::kinematics::RobotModel>(robot_.loadModel());
    const std::string& sensor_frame = sensor_ == "laser" ? robot_.laser_frame : robot_.depth_frame;
    if (sensor_frame.empty()) throw hmcl::ConfigError(config.file() + ": robot." + sensor_ + "_frame is not set");
    sensor_chain_ = robot_model_->chain(robot_.torso_link, sensor_frame);
    if (!robot_.imu_frame.empty())
      imu_in_torso_ = robot_model_->chain(robot_.torso_link, robot_.imu_frame).pose(hmcl::kinematics::JointPositions{});

    map_ = std::make_unique<hmcl::map::OccupancyMap>(hmcl::map::OccupancyMap::load(options.map_path));
    beam_filter_ = hmcl::observation::BeamFilter::fromConfig(config.sectionOrEmpty("beams"));
    if (model == "endpoint") {
      range_model_ = std::make_unique<hmcl::observation::EndpointModel>(
          *map_, hmcl::observation::EndpointParams::fromConfig(config.sectionOrEmpty("endpoint")));
    } else {
      range_model_ = std::make_unique<hmcl::observation::RaycastModel>(
          *map_, hmcl::observation::RaycastParams::fromConfig(config.sectionOrEmpty("raycast")));
    }
    height_model_ = std::make_unique<hmcl::observation::HeightModel>(
        *map_, hmcl::observation::HeightParams::fromConfig(config.sectionOrEmpty("height")));
    attitude_model_ = std::make_unique<hmcl::observation::AttitudeModel>(
        hmcl::observation::AttitudeParams::fromConfig(config.sectionOrEmpty("attitude")));
    localizer_ = std::make_unique<Localizer>(
        hmcl::localization::LocalizerParams::fromConfig(config.sectionOrEmpty("filter")),
        hmcl::localization::MotionModel(
            hmcl::localization::MotionModelParams::fromConfig(config.sectionOrEmpty("motion"))),
        range_model_.get(), height_model_.get(), attitude_model_.get());
    sync_ = std::make_unique<hmcl::localization::MeasurementSync>(!sensor_chain_.jointNames().empty(),
                                                                   !robot_.imu_frame.empty());

    // Initial pose: a command-line flag wins over the config file (--global included); two
    // command-line sources for it are an error. Else the config's, else wait for INITIAL_POSE.
    const bool set_pose = hmcl::isOverridden(options.overrides, "localization.initial_pose");
    if (set_pose && (!options.initial_pose.empty() || options.global))
      throw hmcl::UsageError(std::string("--set localization.initial_pose and ") +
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

    bus_.subscribe<hmcl::odometry_t>(channels_.odometry, [this](const hmcl::odometry_t& m) { onOdometry(m); });
    bus_.subscribe<hmcl::joint_state_t>(channels_.joint_state, [this](const hmcl::joint_state_t& m) { onJoints(m); });
    if (!robot_.imu_frame.empty())
      bus_.subscribe<hmcl::ins_t>(channels_.imu, [this](const hmcl::ins_t& m) { onImu(m); });
    if (sensor_ == "laser")
      bus_.subscribe<hmcl::planar_lidar_t>(channels_.scan, [this](const hmcl::planar_lidar_t& m) { onScan(m); });
    else
      bus_.subscribe<hmcl::point_cloud_t>(channels_.depth_points, [this](const hmcl::point_cloud_t& m) { onCloud(m); });
    bus_.subscribe<hmcl::pose_cov_t>(channels_.initial_pose, [this](const hmcl::pose_cov_t& m) { onInitialPose(m); });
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
        << " odometry jumps";
    return out.str();
  }

  // What an empty run lacked, and what to run instead.
  std::vector<Problem> runProblems(const std::string& source) const override {
    if (localizer_->numUpdates() > 0) return {};
    const auto& in = bus_.receivedCounts();
    const auto count = [&](const std::string& c) { return in.count(c) ? in.at(c) : int64_t{0}; };
    const std::string& range = sensor_ == "laser" ? channels_.scan : channels_.depth_points;
    std::vector<Problem> problems;
    if (count(channels_.odometry) == 0)
      problems.push_back({true, "no " + channels_.odometry + " in " + source + " — run hmcl-odometry first (hmcl-odometry "
                                "--config config/robots/nao/odometry.yaml --log IN --out WITH_ODOMETRY.lcmlog)"});
    if (count(range) == 0)
      problems.push_back({true, "no " + range + " in " + source + " — localization.sensor is '" + sensor_ +
                                    "': the filter needs its " + range + " messages"});
    if (!localizer_->initialized() && !asked_global_ && count(channels_.initial_pose) == 0)
      problems.push_back({true, "no initial pose: give --initial-pose x,y,z,roll,pitch,yaw, --global, "
                                "localization.initial_pose in the config, or an " + channels_.initial_pose + " message"});
    if (problems.empty())
      problems.push_back({false, "0 filter updates: no " + range + " was matched with " + channels_.odometry +
                                     " (do their utimes overlap?)"});
    return problems;
  }

 private:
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

  void onInitialPose(const hmcl::pose_cov_t& m) {
    // An x or y variance of 10^4 m² or more means "anywhere": global localization at the next scan.
    if (m.covariance[0][0] >= kGlobalVariance || m.covariance[1][1] >= kGlobalVariance) {
      global_pending_ = true;
      return;
    }
    Matrix6d cov;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) cov(r, c) = m.covariance[r][c];
    localizer_->initializeGaussian(hmcl::localization::toPose(m.pos, m.orientation), cov);
  }

  void onOdometry(const hmcl::odometry_t& m) {
    sync_->addOdometry(m.utime, hmcl::localization::toPose(m.pos, m.orientation), m.torso_height);
    drain();
  }

  void onImu(const hmcl::ins_t& m) {
    const Eigen::Matrix3d world_torso = Eigen::Quaterniond(m.quat[0], m.quat[1], m.quat[2], m.quat[3]).normalized() *
                                        imu_in_torso_.linear().transpose();
    const Eigen::Vector2d rp = hmcl::localization::rollPitch(world_torso);
    sync_->addImu(m.utime, rp.x(), rp.y());
    drain();
  }

  void onJoints(const hmcl::joint_state_t& m) {
    const auto& names = sensor_chain_.jointNames();
    if (names.empty()) return;
    std::vector<double> q(names.size(), NAN);
    for (int k = 0; k < m.num_joints; ++k)
      for (size_t j = 0; j < names.size(); ++j)
        if (m.joint_name[k] == names[j]) q[j] = m.joint_position[k];
    for (double v : q)
      if (!std::isfinite(v)) return;  // the sensor chain's joints are missing or invalid here
    sync_->addJoints(m.utime, q);
    drain();
  }

  void onScan(const hmcl::planar_lidar_t& m) {
    sync_->addScan(m.utime, hmcl::observation::beamsFromPlanarScan(m.ranges, m.rad0, m.radstep, beam_filter_));
    drain();
  }

  void onCloud(const hmcl::point_cloud_t& m) {
    std::vector<Eigen::Vector3f> points(static_cast<size_t>(m.num_points));
    for (size_t k = 0; k < points.size(); ++k) points[k] = Eigen::Vector3f(m.points[k][0], m.points[k][1], m.points[k][2]);
    sync_->addScan(m.utime, hmcl::observation::beamsFromPoints(points, beam_filter_));
    drain();
  }

  void drain() {
    while (auto scan = sync_->takeReady()) process(*scan);
  }

  void process(const hmcl::localization::SyncedScan& scan) {
    if (global_pending_) {
      const Eigen::Vector2d rp = scan.roll_pitch.value_or(Eigen::Vector2d::Zero());
      localizer_->initializeGlobal(scan.torso_height, rp.x(), rp.y());
      global_pending_ = false;
      publishParticles(scan.utime);  // the initial spread, before the first update concentrates it
    }
    hmcl::localization::Measurement m;
    m.utime = scan.utime;
    m.odometry = scan.odometry;
    m.sensor_in_torso = sensor_chain_.pose(scan.joints);
    m.beams = &scan.beams;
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
    publish(*report);
  }

  void publish(const hmcl::localization::UpdateReport& report) {
    const auto estimate = localizer_->estimate();
    hmcl::pose_cov_t pose{};
    pose.utime = report.utime;
    hmcl::localization::toArrays(estimate.mean, pose.pos, pose.orientation);
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) pose.covariance[r][c] = estimate.covariance(r, c);
    bus_.publish(channels_.pose_estimate, pose);

    hmcl::localization_status_t status{};
    status.utime = report.utime;
    status.num_particles = static_cast<int32_t>(localizer_->particles().size());
    status.effective_sample_size = static_cast<float>(report.effective_sample_size);
    status.update_ms = static_cast<float>(report.update_ms);
    status.mode = static_cast<int8_t>(localizer_->mode());
    status.num_updates = localizer_->numUpdates();
    bus_.publish(channels_.localization_status, status);

    if (particles_every_ > 0 && localizer_->numUpdates() % particles_every_ == 1 % particles_every_) {
      publishParticles(report.utime);
    }
  }

  void publishParticles(int64_t utime) {
    const auto& set = localizer_->particles();
    const size_t n = set.size(), count = std::min(n, particles_max_);
    hmcl::particle_cloud_t cloud;
    cloud.utime = utime;
    cloud.num_particles = static_cast<int32_t>(count);
    cloud.pos.resize(count);
    cloud.orientation.resize(count);
    cloud.log_weight.resize(count);
    for (size_t k = 0; k < count; ++k) {
      const size_t i = k * n / count;  // evenly spaced subsample
      double pos[3], q[4];
      hmcl::localization::toArrays(set.pose(i), pos, q);
      cloud.pos[k] = {static_cast<float>(pos[0]), static_cast<float>(pos[1]), static_cast<float>(pos[2])};
      cloud.orientation[k] = {static_cast<float>(q[0]), static_cast<float>(q[1]), static_cast<float>(q[2]),
                              static_cast<float>(q[3])};
      cloud.log_weight[k] = static_cast<float>(set.logWeight(i));
    }
    bus_.publish(channels_.particles, cloud);
  }

  hmcl::Bus& bus_;
  const hmcl::Channels& channels_;
  hmcl::kinematics::RobotConfig robot_;
  std::unique_ptr<hmcl::kinematics::RobotModel> robot_model_;
  hmcl::kinematics::KinematicChain sensor_chain_;
  Eigen::Isometry3d imu_in_torso_ = Eigen::Isometry3d::Identity();
  std::string sensor_;
  int particles_every_ = 5;
  size_t particles_max_ = 1000;
  std::unique_ptr<hmcl::map::OccupancyMap> map_;
  hmcl::observation::BeamFilter beam_filter_;
  std::unique_ptr<hmcl::observation::RangeModel> range_model_;
  std::unique_ptr<hmcl::observation::HeightModel> height_model_;
  std::unique_ptr<hmcl::observation::AttitudeModel> attitude_model_;
  std::unique_ptr<Localizer> localizer_;
  std::unique_ptr<hmcl::localization::MeasurementSync> sync_;
  bool global_pending_ = false, asked_global_ = false;
  double total_update_ms_ = 0;
  int64_t unlikely_updates_ = 0, odometry_jumps_ = 0;
  hmcl::RateLimitedWarning odometry_jump_warning_{"odometry jump beyond filter.max_odometry_jump"};
};

}  // namespace

int main(int argc, char** argv) {
  hmcl::ModuleProcess process("hmcl-localize",
                              "6D Monte Carlo localization: ODOMETRY + SCAN or DEPTH_POINTS + IMU + JOINT_STATE "
                              "-> POSE_ESTIMATE, PARTICLES, LOCALIZATION_STATUS");
  Options options;
  process.cli().add_option("--map", options.map_path, "map: OctoMap .bt/.ot or point cloud .pcd/.ply")
      ->required()
      ->check(CLI::ExistingFile);
  auto* initial = process.cli().add_option("--initial-pose", options.initial_pose,
                                           "start at x,y,z,roll,pitch,yaw (map frame, m and rad; an angle "
                                           "may end in deg: 0,0,90deg); overrides localization.initial_pose");
  process.cli().add_flag("--global", options.global,
                         "global localization: particles over all free floor space (overrides localization.initial_pose)")
      ->excludes(initial);
  process.protectInput(options.map_path);
  return process.run(argc, argv, [&](const hmcl::ModuleContext& ctx) {
    options.overrides = process.overrides();
    return std::make_unique<LocalizeModule>(ctx, options);
  });
}
