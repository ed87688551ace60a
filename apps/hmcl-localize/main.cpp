// hmcl-localize: the 6D particle filter as an LCM process (live or batch). Wiring only: config,
// map and models are built here, the algorithm lives in modules/localization.
#include "hmcl/core/process.hpp"
#include "hmcl/kinematics/robot_config.hpp"
#include "hmcl/localization/input_checks.hpp"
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
#include <memory>
#include <sstream>

namespace {

using hmcl::localization::Localizer;
using hmcl::localization::Matrix6d;
using mrpt::poses::CPose3D;

// "x,y,z,roll,pitch,yaw" -> 6 numbers.
std::vector<double> parseSix(const std::string& text, const std::string& what) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      v.push_back(std::stod(item));
    } catch (const std::exception&) {
      throw std::runtime_error(what + ": '" + text + "' is not six comma-separated numbers x,y,z,roll,pitch,yaw");
    }
  }
  if (v.size() != 6) throw std::runtime_error(what + ": expected x,y,z,roll,pitch,yaw, got '" + text + "'");
  return v;
}

struct Options {
  std::string map_path;
  std::string initial_pose;
  bool global = false;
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

    // Initial pose: command line, else config, else global if asked, else wait for INITIAL_POSE.
    std::optional<std::vector<double>> initial;
    if (!options.initial_pose.empty()) initial = parseSix(options.initial_pose, "--initial-pose");
    else if (loc.has("initial_pose")) initial = loc.getVector("initial_pose", 6);
    const std::vector<double> stddev =
        loc.has("initial_stddev") ? loc.getVector("initial_stddev", 6) : std::vector<double>{0.05, 0.05, 0.02, 0.02, 0.02, 0.05};
    if (initial) initializeAt(*initial, stddev);
    global_pending_ = options.global && !initial;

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
    if (localizer_->numUpdates() > 0) out << " (mean " << total_update_ms_ / localizer_->numUpdates() << " ms)";
    out << ", " << s.scans_in << " scans (" << s.scans_superseded << " superseded, " << s.scans_before_odometry
        << " before odometry), " << unlikely_updates_ << " all-unlikely updates, " << odometry_jumps_
        << " odometry jumps; rejected: " << rejected() << " (" << bus_.decodeErrors() << " undecodable, "
        << invalid_input_.count() << " invalid values, " << s.non_finite << " NaN/inf, " << s.time_backwards
        << " time backwards, " << s.time_jumps << " time jumps, " << s.scans_future << " scans from the future)";
    return out.str();
  }

 private:
  int64_t rejected() const { return bus_.decodeErrors() + invalid_input_.count() + sync_->stats().rejected(); }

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
    const auto pose = hmcl::localization::checkedPose(m.pos, m.orientation);
    const auto cov = hmcl::localization::checkedCovariance(m.covariance);
    if (!pose || !cov) return invalid_input_.report("INITIAL_POSE with NaN/inf, a non-unit quaternion or a covariance "
                                                    "that is not positive definite");
    // An x or y variance of 10^4 m² or more means "anywhere": global localization at the next scan.
    if (m.covariance[0][0] >= kGlobalVariance || m.covariance[1][1] >= kGlobalVariance) {
      global_pending_ = true;
      return;
    }
    localizer_->initializeGaussian(*pose, *cov);
  }

  void onOdometry(const hmcl::odometry_t& m) {
    const auto pose = hmcl::localization::checkedPose(m.pos, m.orientation);
    if (!pose) return invalid_input_.report("odometry with NaN/inf or a non-unit quaternion");
    if (sync_->addOdometry(m.utime, *pose, m.torso_height)) drain();
  }

  void onImu(const hmcl::ins_t& m) {
    const auto rp = hmcl::localization::checkedTorsoRollPitch(m.quat, imu_in_torso_.linear());
    if (!rp) return invalid_input_.report("IMU with NaN/inf or a non-unit quaternion");
    if (sync_->addImu(m.utime, rp->x(), rp->y())) drain();
  }

  void onJoints(const hmcl::joint_state_t& m) {
    const auto& names = sensor_chain_.jointNames();
    if (names.empty()) return;
    const auto q = hmcl::localization::chainJointPositions(names, m.joint_name, m.joint_position);
    if (!q) return invalid_input_.report("joint state without the sensor chain's joints (or NaN/inf there)");
    if (sync_->addJoints(m.utime, *q)) drain();
  }

  void onScan(const hmcl::planar_lidar_t& m) {
    if (!std::isfinite(m.rad0) || !std::isfinite(m.radstep)) return invalid_input_.report("scan with NaN/inf angles");
    if (sync_->addScan(m.utime, hmcl::observation::beamsFromPlanarScan(m.ranges, m.rad0, m.radstep, beam_filter_)))
      drain();
  }

  void onCloud(const hmcl::point_cloud_t& m) {
    std::vector<Eigen::Vector3f> points(static_cast<size_t>(m.num_points));
    for (size_t k = 0; k < points.size(); ++k) points[k] = Eigen::Vector3f(m.points[k][0], m.points[k][1], m.points[k][2]);
    if (sync_->addScan(m.utime, hmcl::observation::beamsFromPoints(points, beam_filter_))) drain();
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
    status.num_rejected = rejected();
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
  bool global_pending_ = false;
  double total_update_ms_ = 0;
  int64_t unlikely_updates_ = 0, odometry_jumps_ = 0;
  hmcl::RateLimitedWarning odometry_jump_warning_{"odometry jump beyond filter.max_odometry_jump"};
  hmcl::RateLimitedWarning invalid_input_{"input skipped"};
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
                                           "start at x,y,z,roll,pitch,yaw (map frame, m and rad)");
  process.cli().add_flag("--global", options.global, "global localization: particles over all free floor space")
      ->excludes(initial);
  return process.run(argc, argv, [&](const hmcl::ModuleContext& ctx) {
    return std::make_unique<LocalizeModule>(ctx, options);
  });
}
