// Shared setup for the simulator tests: the project's robot, default sim parameters, worlds and
// paths from config/, temporary files.
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/kinematics/robot_config.hpp"
#include "hmcl/sim/footsteps.hpp"
#include "hmcl/sim/simulation.hpp"
#include "hmcl/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include <unistd.h>

namespace hmcl::sim::testing {

inline std::string sourcePath(const std::string& relative) { return std::string(HMCL_SOURCE_DIR) + "/" + relative; }

// Per process (ctest runs every test as its own process, possibly in parallel), removed at exit.
struct TempDir {
  std::filesystem::path path = std::filesystem::temp_directory_path() / ("hmcl_test_sim_" + std::to_string(::getpid()));
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};
inline TempDir temp_dir;

inline std::string tempPath(const std::string& name) {
  const auto& dir = temp_dir.path;
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

inline std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = tempPath(name);
  std::ofstream(path) << text;
  return path;
}

struct Robot {
  kinematics::RobotConfig config;
  std::optional<kinematics::RobotModel> model;
  Robot() {
    config = kinematics::RobotConfig::fromConfig(Config::load(sourcePath("config/robots/nao/robot.yaml")));
    model.emplace(config.loadModel());
  }
};

inline SimParams defaultParams() { return SimParams::fromConfig(Config::load(sourcePath("config/sim/default.yaml"))); }

// A 4 m x 3 m room (inner faces at x = 0, 4 and y = 0, 3), walls 0.1 m thick, floor top at z = 0.
inline constexpr const char* kKnownRoomYaml = R"(
world:
  name: room
  floors:
    - {min: [-1, -1], max: [5, 4], z: 0.0, thickness: 0.1}
  walls:
    - {from: [-0.05, -0.05], to: [4.05, -0.05]}
    - {from: [4.05, -0.05], to: [4.05, 3.05]}
    - {from: [4.05, 3.05], to: [-0.05, 3.05]}
    - {from: [-0.05, 3.05], to: [-0.05, -0.05]}
)";

// Distance of a point to the nearest surface of a box world's boxes [m] (a point on a face: 0).
inline double distanceToSurface(const BoxWorld& world, const Eigen::Vector3d& p) {
  double best = 1e9;
  for (const Box& b : world.boxes()) {
    const double c = std::cos(b.yaw), s = std::sin(b.yaw);
    const Eigen::Vector3d d = p - b.center;
    const Eigen::Vector3d q =
        Eigen::Vector3d(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z()).cwiseAbs() - b.half_size;
    best = std::min(best, std::abs(q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0)));
  }
  return best;
}

inline std::unique_ptr<World> loadWorldFile(const std::string& path) { return loadWorld(Config::load(path)); }

inline FootstepPlan planFile(const std::string& path, const World& world, const SimParams& params, uint64_t seed = 1) {
  return planFootsteps(Config::load(path), params.gait, world, seed);
}

}  // namespace hmcl::sim::testing
