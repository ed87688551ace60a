// Bytes as YAML configuration with includes: up to three files a.yaml, b.yaml, c.yaml (the input
// split at NUL bytes) in one directory, a.yaml loaded, then read by every parameter parser the apps
// use. hmcl::ConfigError is the only accepted failure.
#include "../harness.hpp"

#include "hmcl/core/channels.hpp"
#include "hmcl/core/config.hpp"
#include "hmcl/localization/localizer.hpp"
#include "hmcl/localization/motion_model.hpp"
#include "hmcl/observation/attitude_model.hpp"
#include "hmcl/observation/beams.hpp"
#include "hmcl/observation/endpoint_model.hpp"
#include "hmcl/observation/height_model.hpp"
#include "hmcl/observation/raycast_model.hpp"
#include "hmcl/odometry/walking_odometry.hpp"

#include <algorithm>

namespace hmcl::fuzz {

int config(const uint8_t* data, size_t size) {
  const char* names[] = {"a.yaml", "b.yaml", "c.yaml"};
  const uint8_t* begin = data;
  const uint8_t* end = data + size;
  for (int k = 0; k < 3; ++k) {
    const uint8_t* cut = k < 2 ? std::find(begin, end, uint8_t(0)) : end;
    scratchFile(names[k], begin, static_cast<size_t>(cut - begin));
    begin = cut == end ? end : cut + 1;
  }
  try {
    const Config c = Config::load(scratchDir() + "/a.yaml");
    Channels::fromConfig(c);
    odometry::OdometryConfig::fromConfig(c);
    localization::LocalizerParams::fromConfig(c.sectionOrEmpty("filter"));
    localization::MotionModelParams::fromConfig(c.sectionOrEmpty("motion"));
    observation::BeamFilter::fromConfig(c.sectionOrEmpty("beams"));
    observation::RaycastParams::fromConfig(c.sectionOrEmpty("raycast"));
    observation::EndpointParams::fromConfig(c.sectionOrEmpty("endpoint"));
    observation::HeightParams::fromConfig(c.sectionOrEmpty("height"));
    observation::AttitudeParams::fromConfig(c.sectionOrEmpty("attitude"));
    if (c.has("localization.initial_pose")) c.getVector("localization.initial_pose", 6);
    if (c.has("robot.urdf")) c.getPath("robot.urdf");
    c.unknownKeys();
    c.requireAllKeysUsed();
  } catch (const ConfigError&) {
  }
  return 0;
}

}  // namespace hmcl::fuzz
