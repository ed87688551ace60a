// hmcl-sim: a walking humanoid in a 3D world, written to an LCM log with ground truth, plus the
// maps (OctoMap, point cloud) the localizer gets.
#include "hmcl/core/channels.hpp"
#include "hmcl/core/config.hpp"
#include "hmcl/core/config_overrides.hpp"
#include "hmcl/core/data_paths.hpp"
#include "hmcl/core/exit_codes.hpp"
#include "hmcl/core/output_file.hpp"
#include "hmcl/core/diagnostics.hpp"
#include "hmcl/kinematics/robot_config.hpp"
#include "hmcl/sim/footsteps.hpp"
#include "hmcl/sim/map_export.hpp"
#include "hmcl/sim/sim_log.hpp"
#include "hmcl/sim/simulation.hpp"
#include "hmcl/sim/world.hpp"

#include <octomap/OcTree.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

namespace {

std::string runLogPath(const std::string& out, int run, int runs) {
  if (runs == 1) return out;
  std::filesystem::path p(out);
  char suffix[16];
  std::snprintf(suffix, sizeof suffix, "_%02d", run);
  return (p.parent_path() / (p.stem().string() + suffix + p.extension().string())).string();
}

// Forwards to the log and keeps the ground-truth track for pictures.
class TrackingSink : public hmcl::sim::SimSink {
 public:
  explicit TrackingSink(hmcl::sim::SimSink& inner) : inner_(inner) {}
  void groundTruth(int64_t utime, const hmcl::sim::TruthSample& truth) override {
    if (count_++ % 10 == 0) track.push_back(truth.torso.translation());
    inner_.groundTruth(utime, truth);
  }
  void jointState(int64_t utime, const hmcl::sim::JointSample& j) override { inner_.jointState(utime, j); }
  void imu(int64_t utime, const hmcl::sim::ImuSample& i) override { inner_.imu(utime, i); }
  void footContact(int64_t utime, const hmcl::sim::ContactSample& c) override { inner_.footContact(utime, c); }
  void laserScan(int64_t utime, const hmcl::sim::LaserScan& s) override { inner_.laserScan(utime, s); }
  void depthPoints(int64_t utime, const std::vector<Eigen::Vector3f>& p) override { inner_.depthPoints(utime, p); }
  void lidarPoints(int64_t utime, const std::vector<Eigen::Vector3f>& p) override { inner_.lidarPoints(utime, p); }
  std::vector<Eigen::Vector3d> track;

 private:
  hmcl::sim::SimSink& inner_;
  int64_t count_ = 0;
};

// Data files and a gnuplot script drawing the world from above with the walked path.
void writeRender(const std::string& prefix, const hmcl::sim::World& world, const std::vector<Eigen::Vector3d>& track,
                 const std::vector<Eigen::Isometry3d>& steps, const std::string& title) {
  const auto box = world.bounds();
  const double cell = std::max(0.025, std::max(box.sizes().x(), box.sizes().y()) / 800.0);
  hmcl::sim::writeHeightMap(hmcl::sim::topView(world, cell, std::min(box.max().z() - 0.05, 2.2)),
                            prefix + "_height.dat");
  std::ofstream path(prefix + "_path.dat");
  for (const auto& p : track) path << p.x() << ' ' << p.y() << '\n';
  std::ofstream feet(prefix + "_steps.dat");
  for (const auto& s : steps) {
    const Eigen::Vector3d f = s.linear().col(0) * 0.06;
    feet << s.translation().x() << ' ' << s.translation().y() << ' ' << f.x() << ' ' << f.y() << '\n';
  }
  const std::string name = std::filesystem::path(prefix).filename().string();
  std::ofstream gp(prefix + ".gp");
  const double aspect = box.sizes().y() / box.sizes().x();
  gp << "# gnuplot " << name << ".gp (run in its folder) -> " << name << ".png\n"
     << "set terminal pngcairo size 1200," << static_cast<int>(std::clamp(1200 * aspect, 300.0, 1200.0) + 60)
     << " font 'Sans,11'\n"
     << "set output '" << name << ".png'\nset size ratio -1\nset title '" << title << "' noenhanced\n"
     << "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset cblabel 'surface height below 2.2 m [m]'\n"
     << "set palette defined (0 '#f4f4f4', 0.05 '#d8d8d8', 0.4 '#8fb3d9', 1.0 '#375a8c', 2.5 '#1a1a1a')\n"
     << "set xrange [" << box.min().x() << ":" << box.max().x() << "]\nset yrange [" << box.min().y() << ":"
     << box.max().y() << "]\n"
     << "plot '" << name << "_height.dat' using 1:2:3 with image notitle";
  if (!track.empty()) {
    gp << ", '" << name << "_steps.dat' using 1:2:3:4 with vectors lc rgb '#2ca02c' lw 1 notitle"
       << ", '" << name << "_path.dat' using 1:2 with lines lc rgb '#d62728' lw 2 title 'torso (ground truth)'";
  }
  gp << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hmcl-sim: simulate a walking humanoid in a 3D world; writes an LCM log with sensors and ground truth"};
  std::string world_path, path_path, out, map_out, cloud_out;
  std::string config_path;
  std::vector<std::string> sets;
  uint64_t seed = 0;
  int runs = 1;
  double map_resolution = 0.0;
  bool quiet = false;
  std::string render;
  app.add_option("--world", world_path, "world file (config/worlds/*.yaml)")->required()->check(CLI::ExistingFile);
  app.add_option("--path", path_path, "path file (config/paths/*.yaml)")->check(CLI::ExistingFile);
  app.add_option("--seed", seed, "random seed (same seed, same log)");
  app.add_option("--out", out, "output LCM log; a manifest <out>.yaml is written beside it");
  app.add_option("--map-out", map_out, "write the world's OctoMap (.bt) built from surface samples");
  app.add_option("--cloud-out", cloud_out, "write a point cloud (.pcd) sampled on the world's surfaces");
  app.add_option("--map-resolution", map_resolution, "OctoMap resolution [m] (default: sim.map.resolution)");
  app.add_option("--config", config_path, "simulation config: robot, noise, gait defaults (default: config/sim/default.yaml of the installed data)")
      ->check(CLI::ExistingFile);
  hmcl::addSetOption(app, sets);
  app.add_option("--runs", runs,
                 "N runs with seeds seed..seed+N-1, written as <out>_00 ... (random paths differ per seed)")
      ->check(CLI::Range(1, 1000));
  app.add_flag("--quiet", quiet, "no progress bar");
  app.add_option("--render", render,
                 "write PREFIX.gp + data: a top view of the world (and the walked path); run gnuplot on it");
  if (const std::optional<int> ended = hmcl::parseCommandLine(app, argc, argv)) return *ended;

  try {
    if (config_path.empty()) config_path = hmcl::dataFile("config/sim/default.yaml");
    if (out.empty() && map_out.empty() && cloud_out.empty() && render.empty()) {
      throw CLI::ValidationError("give --out, --map-out, --cloud-out or --render");
    }
    if (!out.empty() && path_path.empty()) throw CLI::ValidationError("--out needs --path");
    const std::vector<hmcl::ConfigOverride> overrides =
        hmcl::parseCommandLineOverrides(app, sets, {{"--map-resolution", "sim.map.resolution"}});
    const hmcl::Config config = hmcl::loadConfig(config_path, overrides);
    const hmcl::sim::SimParams params = hmcl::sim::SimParams::fromConfig(config);
    const hmcl::Channels channels = hmcl::Channels::fromConfig(config);
    config.requireAllKeysUsed();
    const std::vector<std::string> inputs{world_path, path_path, config_path, params.robot_config_path};
    for (const std::string& output : {out, map_out, cloud_out, out.empty() ? "" : hmcl::sim::manifestPathFor(out)})
      hmcl::refuseOutputOverInputs(output, inputs);
    const hmcl::Config world_config = hmcl::Config::load(world_path);
    const auto world = hmcl::sim::loadWorld(world_config);
    std::cerr << "world: " << world->name() << " (" << world->description() << ")\n";

    if (!map_out.empty()) {
      const double resolution = map_resolution > 0 ? map_resolution : params.map_resolution;
      const auto tree = hmcl::sim::buildOctoMap(*world, resolution);
      hmcl::OutputFile file(map_out);
      hmcl::sim::writeOctoMap(*tree, file.tempPath());
      file.commit();
      std::cerr << "map: " << map_out << " (" << tree->getNumLeafNodes() << " leaves at " << resolution << " m)\n";
    }
    if (!cloud_out.empty()) {
      hmcl::OutputFile file(cloud_out);
      const size_t n = hmcl::sim::writeSurfaceCloud(*world, params.cloud_spacing, file.tempPath());
      file.commit();
      std::cerr << "cloud: " << cloud_out << " (" << n << " points, " << params.cloud_spacing << " m spacing)\n";
    }
    if (out.empty()) {
      if (!render.empty()) writeRender(render, *world, {}, {}, world->name());
      return 0;
    }

    const hmcl::Config robot_file = hmcl::Config::load(params.robot_config_path);
    const auto robot = hmcl::kinematics::RobotConfig::fromConfig(robot_file);
    const auto model = robot.loadModel();
    robot_file.markUsed("channels");

    for (int run = 0; run < runs; ++run) {
      const uint64_t run_seed = seed + static_cast<uint64_t>(run);
      const std::string log_path = runLogPath(out, run, runs);
      const auto wall_start = std::chrono::steady_clock::now();
      const hmcl::Config path_config = hmcl::Config::load(path_path);
      hmcl::sim::FootstepPlan plan = hmcl::sim::planFootsteps(path_config, params.gait, *world, run_seed);
      const std::string path_name = plan.name;
      hmcl::sim::Simulation simulation(*world, model, robot, std::move(plan), params, run_seed);
      hmcl::OutputFile log_file(log_path);
      auto writer = std::make_unique<hmcl::sim::SimLogWriter>(log_file.tempPath(), channels);
      TrackingSink sink(*writer);
      hmcl::sim::SimSummary summary;
      {
        hmcl::Progress progress("hmcl-sim " + log_path, 1.0);
        summary = simulation.run(sink, [&](double f) {
          if (!quiet) progress.update(f);
        });
        progress.finish();
      }
      const auto channel_counts = writer->counts();
      writer.reset();  // closes the log before it takes its name
      log_file.commit();
      hmcl::sim::RunRecord record;
      record.log_path = log_path;
      record.world_file = world_path;
      record.world_name = world->name();
      record.world_description = world->description();
      record.path_file = path_path;
      record.path_name = path_name;
      record.sim_config_file = config_path;
      record.seed = run_seed;
      record.summary = summary;
      record.channel_counts = channel_counts;
      record.frames = {{channels.ground_truth, robot.torso_link},
                       {channels.scan, robot.laser_frame},
                       {channels.depth_points, robot.depth_frame},
                       {channels.imu, robot.imu_frame}};
      if (params.lidar.enabled) record.frames[channels.lidar_points] = robot.lidar_frame;
      record.map_path = map_out;
      record.cloud_path = cloud_out;
      hmcl::OutputFile manifest(hmcl::sim::manifestPathFor(log_path));
      hmcl::sim::writeManifest(manifest.tempPath(), record, params);
      manifest.commit();
      if (!render.empty()) {
        writeRender(runs == 1 ? render : runLogPath(render, run, runs), *world, sink.track,
                    simulation.walker().touchdowns(),
                    world->name() + ": " + path_name + " (seed " + std::to_string(run_seed) + ")");
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
      std::fprintf(stderr,
                   "hmcl-sim: %s: %s, seed %llu, %d steps, %.2f m planned, %.1f s simulated in %.1f s (%lld scans, "
                   "%lld depth frames, %lld lidar frames)\n",
                   log_path.c_str(), path_name.c_str(), static_cast<unsigned long long>(run_seed), summary.steps,
                   summary.path_length, summary.duration_s, wall, static_cast<long long>(summary.scans),
                   static_cast<long long>(summary.depth_frames), static_cast<long long>(summary.lidar_frames));
    }
    return 0;
  } catch (const CLI::Error& e) {
    app.exit(e);
    return hmcl::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "hmcl-sim: error: " << e.what() << "\n";
    return hmcl::exitCodeOf(e);
  }
}
