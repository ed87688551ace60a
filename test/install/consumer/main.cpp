// Uses hmcl's installed headers, libraries and configs: the localization's motion model from the
// installed common.yaml, a --set style override, and one prediction step.
#include "hmcl/core/config_overrides.hpp"
#include "hmcl/localization/motion_model.hpp"

#include <cstdio>

int main() {
  const hmcl::Config config = hmcl::loadConfig(std::string(HMCL_DATA) + "/config/localization/common.yaml",
                                               hmcl::parseOverrides({"motion.z_noise_per_m=0.07"}));
  const auto params = hmcl::localization::MotionModelParams::fromConfig(config.section("motion"));
  std::printf("noise_matrix[0][0] %.2f z_noise_per_m %.2f\n", params.noise_matrix(0, 0), params.z_noise_per_m);
  return 0;
}
