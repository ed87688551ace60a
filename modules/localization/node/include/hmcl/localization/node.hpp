// The localizer as an LCM module (hmcl-localize's body): config → map → filter; sensor handlers
// turn messages into beams; MeasurementSync completes scans with odometry, IMU and joints; the
// filter's results go out as POSE_ESTIMATE, LOCALIZATION_STATUS and PARTICLES.
#pragma once

#include "hmcl/core/process.hpp"
#include "hmcl/kinematics/robot_config.hpp"
#include "hmcl/observation/beams.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace hmcl::localization {

// A range sensor's wiring: which channel and message type, which robot frame it is measured in.
// Config `sensors.<name>`: `handler` [name] picks the handler; `channel` and `frame` override the
// handler's defaults; the rest is the sensor's beam selection (observation::BeamFilter).
class SensorHandler {
 public:
  using Sink = std::function<void(int64_t utime, observation::Beams beams)>;
  // A message the handler cannot turn into beams (e.g. NaN/inf angles): counted as rejected input.
  using Reject = std::function<void(const std::string& why)>;
  virtual ~SensorHandler() = default;
  virtual std::string defaultChannel(const Channels& channels) const = 0;
  virtual std::string defaultFrame(const kinematics::RobotConfig& robot) const = 0;
  // Subscribes to `channel`; every message becomes beams through `filter`, then goes to `sink`, or
  // to `reject` when it holds values the filter must not see.
  virtual void subscribe(Bus& bus, const std::string& channel, const observation::BeamFilter& filter, Sink sink,
                         Reject reject) = 0;
};

using SensorHandlerFactory = std::function<std::unique_ptr<SensorHandler>()>;
// Built in: "laser" (planar_lidar_t on channels.scan, robot.laser_frame) and "depth"
// (point_cloud_t on channels.depth_points, robot.depth_frame).
void registerSensorHandler(const std::string& name, SensorHandlerFactory factory);
std::unique_ptr<SensorHandler> makeSensorHandler(const std::string& name);  // ConfigError if unknown

struct LocalizeOptions {
  std::string map_path;
  std::string initial_pose;  // "x,y,z,roll,pitch,yaw" or empty
  bool global = false;
  std::vector<ConfigOverride> overrides;  // --set, to find conflicts with the flags
};

std::unique_ptr<Module> makeLocalizeModule(const ModuleContext& context, const LocalizeOptions& options);

}  // namespace hmcl::localization
