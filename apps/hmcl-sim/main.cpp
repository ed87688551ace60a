// hmcl-sim: a walking humanoid in a 3D world, written to an LCM log with ground truth, plus the
// maps (OctoMap, point cloud) the localizer gets.
#include "hmcl/core/channels.hpp"
#include "hmcl/core/config.hpp"
#include "hmcl/core/diagnostics.hpp"
#include "hmcl/kinematics/robot_config.hpp"
#include "hmcl/sim/footsteps.hpp"
#include "hmcl/sim/map_export.hpp"
#include "hmcl/sim/sim_log.hpp"
#include "hmcl/sim/simulation.hpp"
#include "hmcl/sim/world.hpp"

#include <CLI/CLI.hpp>
#include <octomap/OcTree.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace {

std::string runLogPath(const std::string& out, int run, int runs) {
  if (runs == 1) return out;
  std::filesystem::path p(out);
  char suffix[16];
  std::snprintf(suffix, sizeof suffix, "_%02d", run);
  return (p.parent_path() / (p.stem().string() + suffix + p.extension().string())).string();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hmcl-sim: simulate a walking humanoid in a 3D world; writes an LCM log with sensors and ground truth"};
  std::string world_path, path_path, out, map_out, cloud_out;
  std::string config_path = std::string(HMCL_SOURCE_DIR) + "/config/sim/default.yaml";
  uint64_t seed = 0;
  int runs = 1;
  double map_resolution = 0.0;
  bool quiet = false;
  app.add_option("--world", world_path, "world file (config/worlds/*.yaml)")->required()->check(CLI::ExistingFile);
  app.add_option("--path", path_path, "path file (config/paths/*.yaml)")->check(CLI::ExistingFile);
  app.add_option("--seed", seed, "random seed (same seed, same log)");
  app.add_option("--out", out, "output LCM log; a manifest <out>.yaml is written beside it");
  app.add_option("--map-out", map_out, "write the world's OctoMap (.bt) built from surface samples");
  app.add_option("--cloud-out", cloud_out, "write a point cloud (.pcd) sampled on the world's surfaces");
  app.add_option("--map-resolution", map_resolution, "OctoMap resolution [m] (default: sim.map.resolution)");
  app.add_option("--config", config_path, "simulation config: robot, noise, gait defaults")->capture_default_str();
  app.add_option("--runs", runs, "N runs with seeds seed..seed+N-1, written as <out>_00 ... (random paths differ per seed)")
      ->check(CLI::Range(1, 1000));
  app.add_flag("--quiet", quiet, "no progress bar");
  CLI11_PARSE(app, argc, argv);

  try {
    if (out.empty() && map_out.empty() && cloud_out.empty()) throw CLI::ValidationError("give --out, --map-out or --cloud-out");
    if (!out.empty() && path_path.empty()) throw CLI::ValidationError("--out needs --path");
    const hmcl::Config config = hmcl::Config::load(config_path);
    const hmcl::sim::SimParams params = hmcl::sim::SimParams::fromConfig(config);
    const hmcl::Channels channels = hmcl::Channels::fromConfig(config);
    config.requireAllKeysUsed();
    const hmcl::Config world_config = hmcl::Config::load(world_path);
    const auto world = hmcl::sim::loadWorld(world_config);
    std::cerr << "world: " << world->name() << " (" << world->description() << ")\n";

    if (!map_out.empty()) {
      const double resolution = map_resolution > 0 ? map_resolution : params.map_resolution;
      const auto tree = hmcl::sim::buildOctoMap(*world, resolution);
      hmcl::sim::writeOctoMap(*tree, map_out);
      std::cerr << "map: " << map_out << " (" << tree->getNumLeafNodes() << " leaves at " << resolution << " m)\n";
    }
    if (!cloud_out.empty()) {
      const size_t n = hmcl::sim::writeSurfaceCloud(*world, params.cloud_spacing, cloud_out);
      std::cerr << "cloud: " << cloud_out << " (" << n << " points, " << params.cloud_spacing << " m spacing)\n";
    }
    if (out.empty()) return 0;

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
      hmcl::sim::SimLogWriter writer(log_path, channels);
      hmcl::sim::SimSummary summary;
      {
        hmcl::Progress progress("hmcl-sim " + log_path, 1.0);
        summary = simulation.run(writer, [&](double f) {
          if (!quiet) progress.update(f);
        });
        progress.finish();
      }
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
      record.channel_counts = writer.counts();
      record.frames = {{channels.ground_truth, robot.torso_link},
                       {channels.scan, robot.laser_frame},
                       {channels.depth_points, robot.depth_frame},
                       {channels.imu, robot.imu_frame}};
      record.map_path = map_out;
      record.cloud_path = cloud_out;
      hmcl::sim::writeManifest(hmcl::sim::manifestPathFor(log_path), record, params);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
      std::fprintf(stderr, "hmcl-sim: %s: %s, seed %llu, %d steps, %.2f m planned, %.1f s simulated in %.2f s (%lld scans, %lld depth frames)\n",
                   log_path.c_str(), path_name.c_str(), static_cast<unsigned long long>(run_seed), summary.steps,
                   summary.path_length, summary.duration_s, wall, static_cast<long long>(summary.scans),
                   static_cast<long long>(summary.depth_frames));
    }
    return 0;
  } catch (const CLI::Error& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "hmcl-sim: error: " << e.what() << "\n";
    return 1;
  }
}
