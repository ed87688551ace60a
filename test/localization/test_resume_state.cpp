// hmcl-localize's warm-start state file: exact round trip, atomic replacement, and every damaged
// file refused with a reason (a restart must never start from a half-written or foreign file).
#include "hmcl/localization/resume_state.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

namespace fs = std::filesystem;
using hmcl::localization::readResumeState;
using hmcl::localization::ResumeState;
using hmcl::localization::resumedPose;
using hmcl::localization::writeResumeState;
using mrpt::poses::CPose3D;

class ResumeStateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hmcl_resume_state_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    path_ = (dir_ / "localize.state").string();
    state_.utime = 1'700'000'123'456'789;
    state_.pose = CPose3D(1.25, -3.5, 0.31, 2.9, 0.02, -0.01);
    state_.odometry = CPose3D(0.125, 0.0625, 0.3, -0.4, 0.0, 0.0);
    for (int k = 0; k < 6; ++k) state_.covariance(k, k) = 1e-4 * (k + 1);
    state_.covariance(0, 1) = state_.covariance(1, 0) = 2e-5;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string text() const {
    std::ifstream in(path_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  void write(const std::string& content) const { std::ofstream(path_) << content; }
  std::string whyRefused() const {
    std::string why;
    EXPECT_FALSE(readResumeState(path_, &why));
    return why;
  }

  fs::path dir_;
  std::string path_;
  ResumeState state_;
};

TEST_F(ResumeStateTest, RoundTripIsExactAndLeavesNoTemporaryFile) {
  ASSERT_EQ(writeResumeState(path_, state_), "");
  EXPECT_FALSE(fs::exists(path_ + ".tmp"));
  std::string why;
  const auto back = readResumeState(path_, &why);
  ASSERT_TRUE(back) << why;
  EXPECT_EQ(why, "");
  EXPECT_EQ(back->utime, state_.utime);
  EXPECT_TRUE(back->covariance == state_.covariance);
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(back->pose[k], state_.pose[k], 1e-12) << k;
    EXPECT_NEAR(back->odometry[k], state_.odometry[k], 1e-12) << k;
  }
  // A second write replaces the first.
  state_.utime += 100'000;
  ASSERT_EQ(writeResumeState(path_, state_), "");
  EXPECT_EQ(readResumeState(path_, &why)->utime, state_.utime);
}

// The learned odometry drift goes with the estimate; a state written without it (no drift learned,
// or by an older hmcl-localize) reads back as the identity.
TEST_F(ResumeStateTest, TheLearnedDriftRoundTripsAndIsOptional) {
  std::string why;
  ASSERT_EQ(writeResumeState(path_, state_), "");
  EXPECT_EQ(text().find("drift"), std::string::npos);
  auto back = readResumeState(path_, &why);
  ASSERT_TRUE(back) << why;
  EXPECT_TRUE(back->drift_correction.isIdentity());
  EXPECT_EQ(back->drift_metres, 0.0);
  state_.drift_correction << 0.92, 0.001, -0.002, 0.02, 0.99, 0.0, 0.05, 0.01, 0.95;
  state_.drift_metres = 37.5;
  ASSERT_EQ(writeResumeState(path_, state_), "");
  back = readResumeState(path_, &why);
  ASSERT_TRUE(back) << why;
  EXPECT_TRUE(back->drift_correction == state_.drift_correction);
  EXPECT_EQ(back->drift_metres, 37.5);
  const std::string good = text();
  write(good.substr(0, good.size() - 8) + "\n");  // the drift line cut short
  EXPECT_NE(whyRefused().find("malformed drift line"), std::string::npos);
  write(good.substr(0, good.find("drift")) + "drift nan 0 0 0 1 0 0 0 1 5\n");
  EXPECT_NE(whyRefused().find("NaN/inf in the drift line"), std::string::npos);
}

TEST_F(ResumeStateTest, NoFileIsAFirstStartNotAnError) {
  std::string why = "x";
  EXPECT_FALSE(readResumeState(path_, &why));
  EXPECT_EQ(why, "");
}

TEST_F(ResumeStateTest, DamagedFilesAreRefusedWithTheirName) {
  ASSERT_EQ(writeResumeState(path_, state_), "");
  const std::string good = text();
  write(good.substr(0, good.size() / 2));  // cut short
  EXPECT_EQ(whyRefused(), path_ + ": truncated or malformed (expected lines utime, pose, odometry, covariance)");
  write("");
  EXPECT_NE(whyRefused().find("not an hmcl-localize state file"), std::string::npos);
  write("utime 5\n");
  EXPECT_NE(whyRefused().find("not an hmcl-localize state file"), std::string::npos);
  std::string extra = good;
  extra.insert(good.find("\nodometry"), " 7");  // eight numbers on the pose line
  write(extra);
  EXPECT_NE(whyRefused().find("truncated or malformed"), std::string::npos);

  ResumeState bad = state_;
  bad.covariance(2, 2) = -1e-3;
  ASSERT_EQ(writeResumeState(path_, bad), "");
  EXPECT_NE(whyRefused().find("not positive definite"), std::string::npos);
  bad = state_;
  bad.covariance(0, 0) = std::nan("");
  ASSERT_EQ(writeResumeState(path_, bad), "");
  EXPECT_NE(whyRefused().find("NaN/inf"), std::string::npos);
  bad = state_;
  bad.utime = -5;
  ASSERT_EQ(writeResumeState(path_, bad), "");
  EXPECT_NE(whyRefused().find("NaN/inf"), std::string::npos);
}

TEST_F(ResumeStateTest, AnUnwritableDirectoryIsAnErrorMessageNotAnException) {
  const std::string error = writeResumeState((dir_ / "no_such_dir" / "s").string(), state_);
  EXPECT_NE(error.find("no_such_dir/s.tmp: cannot write"), std::string::npos) << error;
}

TEST_F(ResumeStateTest, ResumedPoseAddsTheOdometrySinceTheSavedUpdate) {
  // Odometry frame rotated against the map: 0.5 m forward in the torso frame is 0.5 m along the
  // saved estimate's heading in the map, whatever the odometry's own heading.
  const CPose3D forward(0.5, 0, 0, 0, 0, 0);
  const CPose3D now = state_.odometry + forward;
  const CPose3D p = resumedPose(state_, now);
  EXPECT_NEAR(p.x(), state_.pose.x() + 0.5 * std::cos(state_.pose.yaw()), 5e-4);  // pitch, roll: 0.02, -0.01
  EXPECT_NEAR(p.y(), state_.pose.y() + 0.5 * std::sin(state_.pose.yaw()), 5e-4);
  EXPECT_NEAR(p.yaw(), state_.pose.yaw(), 1e-9);
  const CPose3D same = resumedPose(state_, state_.odometry);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(same[k], state_.pose[k], 1e-9);
}

}  // namespace
