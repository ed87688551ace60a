// hmcl-map-export: the occupied cell centres of a map (OctoMap .bt/.ot, point cloud .pcd/.ply) as a
// binary little-endian PLY, exactly as the localizer loads them (hmcl::map::OccupancyMap), so other
// tools (hmcl-view, CloudCompare, MeshLab) show what the filter sees without parsing .bt themselves.
#include "hmcl/core/config_overrides.hpp"
#include "hmcl/core/exit_codes.hpp"
#include "hmcl/core/output_file.hpp"
#include "hmcl/map/occupancy_map.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

int main(int argc, char** argv) {
  CLI::App app{"Occupied cell centres of a map (map frame, metres) as a binary PLY with the resolution in a comment"};
  std::string map_path, out_path = "-", config_path;
  std::vector<std::string> sets;
  double point_cloud_resolution = 0.05;
  app.add_option("--map", map_path, "map: OctoMap .bt/.ot or point cloud .pcd/.ply")->required()->check(CLI::ExistingFile);
  app.add_option("--out", out_path, "output .ply file, '-' for stdout")->capture_default_str();
  app.add_option("--point-cloud-resolution", point_cloud_resolution, "voxel size for .pcd/.ply maps [m]")
      ->capture_default_str();
  app.add_option("--config", config_path, "YAML file with map.point_cloud_resolution (optional)")
      ->check(CLI::ExistingFile);
  hmcl::addSetOption(app, sets);
  if (const std::optional<int> ended = hmcl::parseCommandLine(app, argc, argv)) return *ended;

  try {
    // The flag wins over the file; the flag and --set of its key together are a usage error.
    const std::vector<hmcl::ConfigOverride> overrides = hmcl::parseCommandLineOverrides(
        app, sets, {{"--point-cloud-resolution", "map.point_cloud_resolution"}});
    const hmcl::Config config = hmcl::loadConfig(config_path, overrides);
    const double configured = config.getInRange<double>("map.point_cloud_resolution", 1e-4, 100.0, point_cloud_resolution);
    if (app.count("--point-cloud-resolution") == 0) point_cloud_resolution = configured;
    config.requireAllKeysUsed();
    if (out_path != "-") hmcl::refuseOutputOverInputs(out_path, {map_path, config_path});
    const hmcl::map::OccupancyMap map = hmcl::map::OccupancyMap::load(map_path, point_cloud_resolution);
    const auto& points = map.occupiedPoints();
    std::ostringstream header;
    header << "ply\nformat binary_little_endian 1.0\n"
           << "comment hmcl occupied cell centres of " << map_path << "\n"
           << "comment resolution " << map.resolution() << "\n"
           << "element vertex " << points.size() << "\n"
           << "property float x\nproperty float y\nproperty float z\nend_header\n";
    // A file output goes to a temporary file renamed on success: a failed export leaves the old file.
    std::optional<hmcl::OutputFile> output;
    std::ofstream file;
    if (out_path != "-") {
      output.emplace(out_path);
      file.open(output->tempPath(), std::ios::binary);
      if (!file) throw std::runtime_error(out_path + ": cannot open for writing");
    }
    std::ostream& out = out_path == "-" ? std::cout : file;
    out << header.str();
    static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "packed x y z floats");
    out.write(reinterpret_cast<const char*>(points.data()), static_cast<std::streamsize>(points.size() * sizeof(Eigen::Vector3f)));
    out.flush();
    if (!out) throw std::runtime_error((out_path == "-" ? std::string("stdout") : out_path) + ": write failed");
    if (output) {
      file.close();
      if (!file) throw std::runtime_error(out_path + ": write failed");
      output->commit();
    }
    std::cerr << "hmcl-map-export: " << points.size() << " occupied cells at " << map.resolution() << " m from "
              << map_path << "\n";
  } catch (const std::exception& e) {
    std::cerr << "hmcl-map-export: " << e.what() << "\n";
    return hmcl::exitCodeOf(e);
  }
  return hmcl::kExitOk;
}
