// The calibration's YAML is read by the localization's motion model exactly as written, and the
// calibrated localization config picks it over common.yaml's uncalibrated motion section.
#include "hmcl/calibration/report.hpp"
#include "hmcl/core/config.hpp"
#include "hmcl/localization/motion_model.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace {

using hmcl::Config;
using hmcl::localization::MotionModelParams;

const std::string kConfigDir = HMCL_SOURCE_DIR "/config/";

TEST(CalibrationOutput, MotionModelReadsEveryValueAndNoOtherKeys) {
  hmcl::calibration::CalibrationResult r;
  r.drift_matrix << 0.9163, -0.0012, 0.0004, 0.0231, 0.9671, -0.0002, 0.0441, 0.0131, 0.9544;
  r.noise_matrix << 0.0323, 0.0368, 0.0076, 0.0302, 0.0336, 0.0076, 0.0511, 0.0579, 0.0255;
  r.z_noise_per_m = 0.0394;
  r.roll_noise_per_m = 0.0986;
  r.pitch_noise_per_m = 0.1128;
  r.covariance_ok = true;
  r.drift_stddev.setConstant(0.002);
  r.identifiability.messages.push_back("unidentifiable: a note that must stay a comment");
  const std::string text = hmcl::calibration::motionYaml(r, {"fitted on a.lcmlog"});
  const Config config = Config::fromString(text, "calib.yaml");
  const MotionModelParams p = MotionModelParams::fromConfig(config.section("motion"));
  EXPECT_EQ(p.drift_matrix, r.drift_matrix);
  EXPECT_EQ(p.noise_matrix, r.noise_matrix);
  EXPECT_EQ(p.z_noise_per_m, r.z_noise_per_m);
  EXPECT_EQ(p.roll_noise_per_m, r.roll_noise_per_m);
  EXPECT_EQ(p.pitch_noise_per_m, r.pitch_noise_per_m);
  EXPECT_NO_THROW(config.requireAllKeysUsed()) << text;
}

TEST(CalibrationOutput, CalibratedLaserConfigUsesNaoSimOverCommon) {
  const std::string calibrated = kConfigDir + "localization/nao_laser_calibrated.yaml";
  const std::string calibration = kConfigDir + "calibration/nao_sim.yaml";
  ASSERT_TRUE(std::filesystem::exists(calibrated));
  ASSERT_TRUE(std::filesystem::exists(calibration));
  const MotionModelParams used = MotionModelParams::fromConfig(Config::load(calibrated).section("motion"));
  const MotionModelParams file = MotionModelParams::fromConfig(Config::load(calibration).section("motion"));
  const MotionModelParams common =
      MotionModelParams::fromConfig(Config::load(kConfigDir + "localization/common.yaml").section("motion"));
  EXPECT_EQ(used.drift_matrix, file.drift_matrix);
  EXPECT_EQ(used.noise_matrix, file.noise_matrix);
  EXPECT_EQ(used.z_noise_per_m, file.z_noise_per_m);
  EXPECT_EQ(used.pitch_noise_per_m, file.pitch_noise_per_m);
  EXPECT_NE(used.drift_matrix, common.drift_matrix);  // common.yaml's is the identity
  // nao_sim.yaml was fitted on simulated sessions with the default slip (8 % short in x).
  EXPECT_NEAR(file.drift_matrix(0, 0), 0.92, 0.02);
}

}  // namespace
