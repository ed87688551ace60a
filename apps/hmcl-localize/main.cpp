// hmcl-localize: the 6D particle filter as an LCM process (live or batch). Wiring only: the module
// (config, map, filter, sensor handlers) lives in modules/localization (hmcl::localization_node).
#include "hmcl/core/process.hpp"
#include "hmcl/localization/node.hpp"

int main(int argc, char** argv) {
  hmcl::ModuleProcess process("hmcl-localize",
                              "6D Monte Carlo localization: ODOMETRY + SCAN and/or DEPTH_POINTS + IMU + JOINT_STATE "
                              "-> POSE_ESTIMATE, PARTICLES, LOCALIZATION_STATUS");
  hmcl::localization::LocalizeOptions options;
  process.cli().add_option("--map", options.map_path, "map: OctoMap .bt/.ot or point cloud .pcd/.ply")
      ->required()
      ->check(CLI::ExistingFile);
  auto* initial = process.cli().add_option("--initial-pose", options.initial_pose,
                                           "start at x,y,z,roll,pitch,yaw (map frame, m and rad; an angle "
                                           "may end in deg: 0,0,90deg); overrides localization.initial_pose");
  process.cli().add_flag("--global", options.global,
                         "global localization: particles over all free floor space (overrides localization.initial_pose)")
      ->excludes(initial);
  process.protectInput(options.map_path);
  return process.run(argc, argv, [&](const hmcl::ModuleContext& ctx) {
    options.overrides = process.overrides();
    return hmcl::localization::makeLocalizeModule(ctx, options);
  });
}
