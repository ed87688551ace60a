// Writes the seed corpora of test/fuzz/corpus/ from a localization result log (hmcl-sim ->
// hmcl-odometry -> hmcl-localize: `scripts/fuzz.sh --make-seeds` runs them) and a cut of its map:
//   hmcl_fuzz_make_seeds RESULT.lcmlog MAP.bt OUT_DIR      (writes OUT_DIR/corpus/<harness>/)
//   hmcl_fuzz_make_seeds --initial-pose SIM.lcmlog   (prints the first ground-truth pose)
// Seeds are kept small: a few messages per type, clouds cut to a few dozen points.
#include "hmcl/core/lcm_log.hpp"
#include "hmcl/map/occupancy_map.hpp"

#include <hmcl/foot_contact_t.hpp>
#include <hmcl/ins_t.hpp>
#include <hmcl/joint_state_t.hpp>
#include <hmcl/localization_status_t.hpp>
#include <hmcl/odometry_t.hpp>
#include <hmcl/particle_cloud_t.hpp>
#include <hmcl/planar_lidar_t.hpp>
#include <hmcl/point_cloud_t.hpp>
#include <hmcl/pose_cov_t.hpp>
#include <hmcl/pose_t.hpp>

#include <octomap/OcTree.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

namespace fs = std::filesystem;

namespace {

struct Record {
  std::string channel;
  int64_t timestamp;
  std::vector<uint8_t> bytes;
};

template <class Msg>
std::vector<uint8_t> encode(const Msg& m) {
  std::vector<uint8_t> out(static_cast<size_t>(m.getEncodedSize()));
  m.encode(out.data(), 0, static_cast<int>(out.size()));
  return out;
}

// Re-encodes clouds with at most `keep` elements so every record fits a u16 length.
std::vector<uint8_t> shrink(const std::string& channel, const std::vector<uint8_t>& bytes, size_t keep) {
  const int n = static_cast<int>(bytes.size());
  if (channel == "DEPTH_POINTS") {
    hmcl::point_cloud_t m;
    m.decode(bytes.data(), 0, n);
    const size_t step = std::max<size_t>(1, m.points.size() / keep);
    std::vector<std::vector<float>> points;
    for (size_t k = 0; k < m.points.size() && points.size() < keep; k += step) points.push_back(m.points[k]);
    m.points = points;
    m.num_points = static_cast<int32_t>(points.size());
    return encode(m);
  }
  if (channel == "PARTICLES") {
    hmcl::particle_cloud_t m;
    m.decode(bytes.data(), 0, n);
    const size_t count = std::min(keep, m.pos.size());
    m.pos.resize(count), m.orientation.resize(count), m.log_weight.resize(count);
    m.num_particles = static_cast<int32_t>(count);
    return encode(m);
  }
  return bytes;
}

void writeRecords(const fs::path& file, const std::vector<const Record*>& records, bool with_channel,
                  const std::map<std::string, uint8_t>& channel_index) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary);
  for (const Record* r : records) {
    if (with_channel) out.put(static_cast<char>(channel_index.at(r->channel)));
    const size_t n = std::min<size_t>(r->bytes.size(), 65535);
    out.put(static_cast<char>(n & 0xff)).put(static_cast<char>(n >> 8));
    out.write(reinterpret_cast<const char*>(r->bytes.data()), static_cast<std::streamsize>(n));
  }
}

void copyFile(const fs::path& from, const fs::path& to) {
  fs::create_directories(to.parent_path());
  fs::copy_file(from, to, fs::copy_options::overwrite_existing);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--initial-pose") {  // x,y,z,roll,pitch,yaw of the first GROUND_TRUTH
    const auto gt = hmcl::readChannel<hmcl::pose_t>(argv[2], "GROUND_TRUTH");
    if (gt.empty()) return 1;
    const auto& q = gt.front().orientation;
    const double roll = std::atan2(2 * (q[0] * q[1] + q[2] * q[3]), 1 - 2 * (q[1] * q[1] + q[2] * q[2]));
    const double pitch = std::asin(std::clamp(2 * (q[0] * q[2] - q[3] * q[1]), -1.0, 1.0));
    const double yaw = std::atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
    std::cout << gt.front().pos[0] << "," << gt.front().pos[1] << "," << gt.front().pos[2] << "," << roll << ","
              << pitch << "," << yaw << "\n";
    return 0;
  }
  if (argc != 4) {
    std::cerr << "usage: hmcl_fuzz_make_seeds RESULT.lcmlog MAP.bt OUT_DIR\n";
    return 2;
  }
  const fs::path out = argv[3];
  std::vector<Record> records;
  {
    hmcl::LogReader reader(argv[1]);
    while (const lcm::LogEvent* e = reader.next()) {
      const auto* d = static_cast<const uint8_t*>(e->data);
      records.push_back({e->channel, e->timestamp, shrink(e->channel, std::vector<uint8_t>(d, d + e->datalen), 40)});
    }
  }
  // Per message type: a few messages from the middle of the walk (steps, scans, updates under way).
  const std::map<std::string, std::string> harness_of = {
      {"JOINT_STATE", "joint_state"}, {"IMU", "ins"},           {"FOOT_CONTACT", "foot_contact"},
      {"SCAN", "planar_lidar"},       {"DEPTH_POINTS", "point_cloud"}, {"ODOMETRY", "odometry"},
      {"POSE_ESTIMATE", "pose_cov"},  {"GROUND_TRUTH", "pose"}, {"PARTICLES", "particle_cloud"},
      {"LOCALIZATION_STATUS", "localization_status"}};
  const int64_t t0 = records.front().timestamp, middle = t0 + 20000000;
  for (const auto& [channel, harness] : harness_of) {
    std::vector<const Record*> picked;
    for (const Record& r : records)
      if (r.channel == channel && r.timestamp >= middle && picked.size() < 4) picked.push_back(&r);
    writeRecords(out / "corpus" / harness / "walk", picked, false, {});
  }
  // Mixed stream: 0.4 s of every input channel in log order (with scans; odometry loops back).
  const std::vector<std::string> inputs = {"JOINT_STATE", "IMU", "FOOT_CONTACT", "SCAN", "DEPTH_POINTS", "ODOMETRY",
                                           "INITIAL_POSE"};
  std::map<std::string, uint8_t> index;
  for (size_t k = 0; k < inputs.size(); ++k) index[inputs[k]] = static_cast<uint8_t>(k);
  std::vector<const Record*> stream, log_events;
  for (const Record& r : records) {
    if (r.timestamp < middle || r.timestamp > middle + 400000) continue;
    if (index.count(r.channel) && r.channel != "DEPTH_POINTS" && r.channel != "ODOMETRY") stream.push_back(&r);
    if (log_events.size() < 60) log_events.push_back(&r);
  }
  writeRecords(out / "corpus" / "bus_stream" / "walk", stream, true, index);
  {
    fs::create_directories(out / "corpus" / "lcm_log");
    hmcl::LogWriter writer((out / "corpus" / "lcm_log" / "walk").string());
    for (const Record* r : log_events) writer.writeRaw(r->channel, r->timestamp, r->bytes.data(), int(r->bytes.size()));
  }
  // Maps: a cut of the simulated office (a corner, so the files stay a few kB).
  const hmcl::map::OccupancyMap map = hmcl::map::OccupancyMap::load(argv[2]);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (const Eigen::Vector3f& p : map.occupiedPoints())
    if (p.x() < 0.5f && p.y() < 0.5f && p.z() < 0.3f) cloud.push_back({p.x(), p.y(), p.z()});
  fs::create_directories(out / "corpus" / "map_pcd");
  fs::create_directories(out / "corpus" / "map_ply");
  fs::create_directories(out / "corpus" / "map_bt");
  pcl::io::savePCDFileASCII((out / "corpus" / "map_pcd" / "corner_ascii.pcd").string(), cloud);
  pcl::io::savePCDFileBinary((out / "corpus" / "map_pcd" / "corner_binary.pcd").string(), cloud);
  pcl::io::savePLYFileASCII((out / "corpus" / "map_ply" / "corner_ascii.ply").string(), cloud);
  pcl::io::savePLYFileBinary((out / "corpus" / "map_ply" / "corner_binary.ply").string(), cloud);
  std::vector<Eigen::Vector3f> corner;
  for (const auto& p : cloud) corner.emplace_back(p.x, p.y, p.z);
  hmcl::map::OccupancyMap::fromPoints(corner, map.resolution()).toOcTree()->writeBinary(
      (out / "corpus" / "map_bt" / "corner.bt").string());
  std::cout << "seeds written under " << out << "\n";
  return 0;
}
