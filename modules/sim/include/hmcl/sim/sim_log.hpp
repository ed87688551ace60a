// Writing a simulated run: the LCM log (event timestamps = message utime) and its YAML manifest.
#pragma once

#include "hmcl/core/channels.hpp"
#include "hmcl/core/lcm_log.hpp"
#include "hmcl/sim/simulation.hpp"

#include <map>
#include <string>

namespace hmcl::sim {

class SimLogWriter : public SimSink {
 public:
  SimLogWriter(const std::string& path, Channels channels);
  void groundTruth(int64_t utime, const TruthSample& truth) override;
  void jointState(int64_t utime, const JointSample& joints) override;
  void imu(int64_t utime, const ImuSample& imu) override;
  void footContact(int64_t utime, const ContactSample& contact) override;
  void laserScan(int64_t utime, const LaserScan& scan) override;
  void depthPoints(int64_t utime, const std::vector<Eigen::Vector3f>& points) override;
  void lidarPoints(int64_t utime, const std::vector<Eigen::Vector3f>& points) override;
  // Events written per channel.
  const std::map<std::string, int64_t>& counts() const { return counts_; }

 private:
  template <class Msg>
  void write(const std::string& channel, int64_t utime, const Msg& msg);
  LogWriter log_;
  Channels channels_;
  std::map<std::string, int64_t> counts_;
};

// What a run manifest records (written beside the log as <log>.yaml).
struct RunRecord {
  std::string log_path, world_file, world_name, world_description, path_file, path_name, sim_config_file;
  uint64_t seed = 0;
  SimSummary summary;
  std::map<std::string, int64_t> channel_counts;
  std::map<std::string, std::string> frames;  // channel -> URDF frame it is measured in
  std::string map_path, cloud_path;
};

void writeManifest(const std::string& manifest_path, const RunRecord& run, const SimParams& params);

// "run.lcmlog" -> "run.yaml"
std::string manifestPathFor(const std::string& log_path);

}  // namespace hmcl::sim
