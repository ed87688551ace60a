// The built-in range sensor handlers: planar lidar and depth cloud.
#include "hmcl/localization/node.hpp"

#include <hmcl/planar_lidar_t.hpp>
#include <hmcl/point_cloud_t.hpp>

#include <cmath>
#include <map>
#include <mutex>

namespace hmcl::localization {
namespace {

class LaserHandler : public SensorHandler {
 public:
  std::string defaultChannel(const Channels& channels) const override { return channels.scan; }
  std::string defaultFrame(const kinematics::RobotConfig& robot) const override { return robot.laser_frame; }
  void subscribe(Bus& bus, const std::string& channel, const observation::BeamFilter& filter, Sink sink,
                 Reject reject) override {
    bus.subscribe<planar_lidar_t>(channel, [filter, sink, reject](const planar_lidar_t& m) {
      if (!std::isfinite(m.rad0) || !std::isfinite(m.radstep)) return reject("scan with NaN/inf angles");
      sink(m.utime, observation::beamsFromPlanarScan(m.ranges, m.rad0, m.radstep, filter));
    });
  }
};

class DepthHandler : public SensorHandler {
 public:
  std::string defaultChannel(const Channels& channels) const override { return channels.depth_points; }
  std::string defaultFrame(const kinematics::RobotConfig& robot) const override { return robot.depth_frame; }
  void subscribe(Bus& bus, const std::string& channel, const observation::BeamFilter& filter, Sink sink,
                 Reject /*reject*/) override {
    // Non-finite points are dropped by beamsFromPoints; nothing else in a decoded cloud can hurt.
    bus.subscribe<point_cloud_t>(channel, [filter, sink](const point_cloud_t& m) {
      std::vector<Eigen::Vector3f> points(static_cast<size_t>(m.num_points));
      for (size_t k = 0; k < points.size(); ++k) points[k] = Eigen::Vector3f(m.points[k][0], m.points[k][1], m.points[k][2]);
      sink(m.utime, observation::beamsFromPoints(points, filter));
    });
  }
};

struct HandlerRegistry {
  std::mutex mutex;
  std::map<std::string, SensorHandlerFactory> factories{
      {"laser", [] { return std::make_unique<LaserHandler>(); }},
      {"depth", [] { return std::make_unique<DepthHandler>(); }},
  };
};

HandlerRegistry& handlers() {
  static HandlerRegistry r;
  return r;
}

}  // namespace

void registerSensorHandler(const std::string& name, SensorHandlerFactory factory) {
  HandlerRegistry& r = handlers();
  std::lock_guard<std::mutex> lock(r.mutex);
  if (!r.factories.emplace(name, std::move(factory)).second)
    throw std::invalid_argument("sensor handler '" + name + "' is already registered");
}

std::unique_ptr<SensorHandler> makeSensorHandler(const std::string& name) {
  HandlerRegistry& r = handlers();
  std::lock_guard<std::mutex> lock(r.mutex);
  const auto it = r.factories.find(name);
  if (it == r.factories.end()) {
    std::string known;
    for (const auto& [n, f] : r.factories) known += (known.empty() ? "" : ", ") + n;
    throw ConfigError("unknown sensor handler '" + name + "' (known: " + known + ")");
  }
  return it->second();
}

}  // namespace hmcl::localization
