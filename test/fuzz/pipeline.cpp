#include "pipeline.hpp"

#include "hmcl/core/config.hpp"
#include "hmcl/core/process.hpp"
#include "hmcl/kinematics/robot_config.hpp"
#include "hmcl/localization/filter_setup.hpp"
#include "hmcl/localization/input_checks.hpp"
#include "hmcl/localization/measurement_sync.hpp"
#include "hmcl/localization/node.hpp"
#include "hmcl/map/occupancy_map.hpp"
#include "hmcl/odometry/odometry_module.hpp"

#include <hmcl/ins_t.hpp>
#include <hmcl/joint_state_t.hpp>
#include <hmcl/odometry_t.hpp>
#include <hmcl/pose_cov_t.hpp>

#include <cmath>

namespace hmcl::fuzz {
namespace {

// An empty 4 m x 3 m x 2 m room (floor and walls), 10 cm cells: small, so each input is fast.
std::vector<Eigen::Vector3f> roomPoints() {
  std::vector<Eigen::Vector3f> points;
  for (float x = 0; x <= 4.f; x += 0.1f)
    for (float y = 0; y <= 3.f; y += 0.1f) points.emplace_back(x, y, 0.f);
  for (float z = 0; z <= 2.f; z += 0.1f) {
    for (float x = 0; x <= 4.f; x += 0.1f) points.emplace_back(x, 0.f, z), points.emplace_back(x, 3.f, z);
    for (float y = 0; y <= 3.f; y += 0.1f) points.emplace_back(0.f, y, z), points.emplace_back(4.f, y, z);
  }
  return points;
}

// Built once per process: loading the URDF and the map's distance data is the slow part.
struct Shared {
  Config odometry_config = Config::load(HMCL_SOURCE_DIR "/config/robots/nao/odometry.yaml");
  Config localize_config = Config::load(HMCL_SOURCE_DIR "/config/localization/nao_laser.yaml");
  Channels channels = Channels::fromConfig(localize_config);
  kinematics::RobotConfig robot = kinematics::RobotConfig::fromConfig(localize_config);
  kinematics::RobotModel robot_model = robot.loadModel();
  kinematics::KinematicChain sensor_chain = robot_model.chain(robot.torso_link, robot.laser_frame);
  Eigen::Isometry3d imu_in_torso =
      robot_model.chain(robot.torso_link, robot.imu_frame).pose(kinematics::JointPositions{});
  map::OccupancyMap map = map::OccupancyMap::fromPoints(roomPoints(), 0.1);
  // The config's filter (its `observation:` terms on `sensors:`), small and single-threaded.
  localization::FilterSetup filter = [this] {
    localization::FilterSetup f = localization::buildFilter(localize_config, &map);
    f.params.num_particles = 32;
    f.params.global_num_particles = 64;
    f.params.threads = 1;
    return f;
  }();
  const localization::SensorConfig& laser = *filter.sensor("laser");
  std::vector<std::string> channel_list = {channels.joint_state, channels.imu,         channels.foot_contact,
                                           channels.scan,        channels.depth_points, channels.odometry,
                                           channels.initial_pose};
};

Shared& shared() {
  static Shared s;
  return s;
}

}  // namespace

struct Pipeline::Impl {
  Shared& s = shared();
  Bus bus;
  ModuleContext context{s.odometry_config, s.channels, bus};
  std::unique_ptr<Module> odometry_module = odometry::makeOdometryModuleWithModel(context, s.robot_model);
  localization::MeasurementSync sync{!s.sensor_chain.jointNames().empty(), true};
  std::unique_ptr<localization::Localizer> localizer = s.filter.makeLocalizer();
  // hmcl-localize's own range sensor handlers (hmcl::localization_node), both on the laser's chain.
  std::unique_ptr<localization::SensorHandler> laser = localization::makeSensorHandler("laser");
  std::unique_ptr<localization::SensorHandler> depth = localization::makeSensorHandler("depth");
  int64_t invalid = 0, updates = 0;
  bool global_pending = false;
  std::vector<uint8_t> loop_buffer;

  Impl() {
    localizer->initializeGaussian(mrpt::poses::CPose3D(2.0, 1.5, 0.3, 0, 0, 0),
                                  localization::Matrix6d::Identity() * 0.01);
    // Published messages go back onto the bus, as over LCM (ODOMETRY reaches the localizer).
    bus.setSink([this](const std::string& channel, const void* data, int size) {
      loop_buffer.assign(static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + size);
      const std::vector<uint8_t> copy = loop_buffer;
      bus.dispatch(channel, copy.data(), static_cast<int>(copy.size()));
    });
    // The checks of hmcl-localize's module (modules/localization/node), in the same order.
    bus.subscribe<odometry_t>(s.channels.odometry, [this](const odometry_t& m) {
      const auto pose = localization::checkedPose(m.pos, m.orientation);
      if (!pose) return void(++invalid);
      if (sync.addOdometry(m.utime, *pose, m.torso_height)) drain();
    });
    bus.subscribe<joint_state_t>(s.channels.joint_state, [this](const joint_state_t& m) {
      const auto q = localization::chainJointPositions(s.sensor_chain.jointNames(), m.joint_name, m.joint_position);
      if (!q) return void(++invalid);
      if (sync.addJoints(m.utime, *q)) drain();
    });
    bus.subscribe<ins_t>(s.channels.imu, [this](const ins_t& m) {
      const auto rp = localization::checkedTorsoRollPitch(m.quat, s.imu_in_torso.linear());
      if (!rp) return void(++invalid);
      if (sync.addImu(m.utime, rp->x(), rp->y())) drain();
    });
    const auto reject = [this](const std::string&) { ++invalid; };
    for (const auto& [handler, channel] : {std::pair{laser.get(), s.channels.scan}, std::pair{depth.get(), s.channels.depth_points}})
      handler->subscribe(
          bus, channel, s.laser.beams,
          [this](int64_t utime, observation::Beams beams) {
            if (sync.addScan(s.laser.name, utime, std::move(beams))) drain();
          },
          reject);
    bus.subscribe<pose_cov_t>(s.channels.initial_pose, [this](const pose_cov_t& m) {
      const auto pose = localization::checkedPose(m.pos, m.orientation);
      const auto cov = localization::checkedCovariance(m.covariance);
      if (!pose || !cov) return void(++invalid);
      if ((*cov)(0, 0) >= 1e4 || (*cov)(1, 1) >= 1e4) global_pending = true;
      else localizer->initializeGaussian(*pose, *cov);
    });
  }

  void drain() {
    while (auto scan = sync.takeReady()) {
      if (global_pending) {
        const Eigen::Vector2d rp = scan->roll_pitch.value_or(Eigen::Vector2d::Zero());
        localizer->initializeGlobal(scan->torso_height, rp.x(), rp.y());
        global_pending = false;
      }
      localization::Measurement m;
      m.utime = scan->utime;
      m.odometry = scan->odometry;
      m.ranges.push_back({scan->sensor, s.sensor_chain.pose(scan->joints), std::move(scan->beams)});
      m.torso_height = scan->torso_height;
      m.roll_pitch = scan->roll_pitch;
      if (localizer->update(m)) {
        ++updates;
        const auto estimate = localizer->estimate();
        if (!estimate.covariance.allFinite()) __builtin_trap();  // a corrupted filter is a finding
      }
    }
  }
};

Pipeline::Pipeline() : impl_(std::make_unique<Impl>()) {}
Pipeline::~Pipeline() = default;

const std::string& Pipeline::channelAt(uint8_t index) const {
  return impl_->s.channel_list[index % impl_->s.channel_list.size()];
}
void Pipeline::dispatch(const std::string& channel, Bytes bytes) {
  impl_->bus.dispatch(channel, bytes.data, static_cast<int>(bytes.size));
}
int64_t Pipeline::rejected() const {
  return impl_->bus.decodeErrors() + impl_->invalid + impl_->sync.stats().rejected();
}
int64_t Pipeline::updates() const { return impl_->updates; }

int dispatchRecords(const std::string& channel, const uint8_t* data, size_t size) {
  Pipeline pipeline;
  for (const Bytes& record : splitRecords(data, size)) pipeline.dispatch(channel, record);
  return 0;
}

}  // namespace hmcl::fuzz
