// Forward kinematics on urdfdom chains: a small hand-computed URDF, hmcl's Nao against the
// third-party Nao URDF, and the errors a bad URDF or config gives.
#include "hmcl/kinematics/robot_config.hpp"
#include "hmcl/kinematics/robot_model.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

namespace {

using hmcl::kinematics::JointPositions;
using hmcl::kinematics::KinematicsError;
using hmcl::kinematics::RobotConfig;
using hmcl::kinematics::RobotModel;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// base ─ j_rev (z, at x=1) ─ a ─ j_pri (x, at z=0.5) ─ b ─ j_fix (y=1, yaw 90°) ─ c
//  ├──── j_mim (y axis, at y=-1; = 2·j_rev + 0.1) ─ d ─ j_cont (z, at z=1, roll 90°) ─ e
//  └──── j_mim2 (prismatic z; = 3·j_mim - 0.2 = 6·j_rev + 0.1) ─ f
const char* kTestUrdf = R"(<?xml version="1.0"?>
<robot name="test_robot">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/><link name="f"/>
  <joint name="j_rev" type="revolute">
    <parent link="base"/><child link="a"/><origin xyz="1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="2.5" effort="1" velocity="1"/>
  </joint>
  <joint name="j_pri" type="prismatic">
    <parent link="a"/><child link="b"/><origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="2 0 0"/>
    <limit lower="-0.2" upper="0.3" effort="1" velocity="1"/>
  </joint>
  <joint name="j_fix" type="fixed">
    <parent link="b"/><child link="c"/><origin xyz="0 1 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="j_mim" type="revolute">
    <parent link="base"/><child link="d"/><origin xyz="0 -1 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
    <mimic joint="j_rev" multiplier="2" offset="0.1"/>
  </joint>
  <joint name="j_cont" type="continuous">
    <parent link="d"/><child link="e"/><origin xyz="0 0 1" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="j_mim2" type="prismatic">
    <parent link="base"/><child link="f"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-9" upper="9" effort="1" velocity="1"/>
    <mimic joint="j_mim" multiplier="3" offset="-0.2"/>
  </joint>
</robot>
)";

Eigen::Matrix3d rotX(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d rotY(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d rotZ(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

void expectPoseNear(const Eigen::Isometry3d& actual, const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation,
                    double tol = 1e-12) {
  EXPECT_LT((actual.translation() - position).norm(), tol) << actual.translation().transpose() << " vs "
                                                            << position.transpose();
  EXPECT_LT((actual.linear() - rotation).norm(), tol) << actual.linear() << "\nvs\n" << rotation;
}

class TestUrdf : public ::testing::Test {
 protected:
  RobotModel model_ = RobotModel::fromUrdfString(kTestUrdf, "test_robot.urdf");
  const double theta_ = 0.3, s_ = 0.2, phi_ = -0.7;
  JointPositions q_{{"j_rev", theta_}, {"j_pri", s_}, {"j_cont", phi_}};
};

TEST_F(TestUrdf, RevolutePrismaticAndFixedJointsDownTheTree) {
  const auto chain = model_.chain("base", "c");
  EXPECT_THAT(chain.jointNames(), ElementsAre("j_rev", "j_pri"));
  // Trans(1,0,0) Rz(θ) Trans(0,0,0.5) Trans(s,0,0) Trans(0,1,0) Rz(π/2)
  const Eigen::Vector3d p(1 + s_ * std::cos(theta_) - std::sin(theta_), s_ * std::sin(theta_) + std::cos(theta_), 0.5);
  expectPoseNear(chain.pose(q_), p, rotZ(theta_ + M_PI / 2));
  const double fast[] = {theta_, s_};
  expectPoseNear(chain.pose(fast), p, rotZ(theta_ + M_PI / 2));
}

TEST_F(TestUrdf, MimicAndContinuousJoints) {
  const auto chain = model_.chain("base", "e");
  EXPECT_THAT(chain.jointNames(), ElementsAre("j_rev", "j_cont"));  // j_mim resolved to its source
  const double alpha = 2 * theta_ + 0.1;
  // Trans(0,-1,0) Ry(α) Trans(0,0,1) Rx(π/2) Rz(φ)
  expectPoseNear(chain.pose(q_), Eigen::Vector3d(std::sin(alpha), -1, std::cos(alpha)),
                 rotY(alpha) * rotX(M_PI / 2) * rotZ(phi_));
}

TEST_F(TestUrdf, MimicOfAMimicResolvesToTheIndependentJoint) {
  const auto chain = model_.chain("base", "f");
  EXPECT_THAT(chain.jointNames(), ElementsAre("j_rev"));
  expectPoseNear(chain.pose(q_), Eigen::Vector3d(0, 0, 6 * theta_ + 0.1), Eigen::Matrix3d::Identity());
  const auto mimics = model_.mimicJoints();
  ASSERT_EQ(mimics.size(), 2u);
  EXPECT_EQ(mimics[1].joint, "j_mim2");
  EXPECT_EQ(mimics[1].source, "j_rev");
  EXPECT_DOUBLE_EQ(mimics[1].multiplier, 6.0);
  EXPECT_NEAR(mimics[1].offset, 0.1, 1e-15);
  const JointPositions full = model_.withMimicJoints(q_);
  EXPECT_NEAR(full.at("j_mim"), 2 * theta_ + 0.1, 1e-15);
  EXPECT_NEAR(full.at("j_mim2"), 6 * theta_ + 0.1, 1e-15);
}

TEST_F(TestUrdf, ChainUpAndDownTheTreeIsTheRelativePose) {
  const auto up_down = model_.chain("c", "e");
  EXPECT_THAT(up_down.jointNames(), ElementsAre("j_pri", "j_rev", "j_cont"));
  const Eigen::Isometry3d expected = model_.chain("base", "c").pose(q_).inverse() * model_.chain("base", "e").pose(q_);
  EXPECT_TRUE(up_down.pose(q_).isApprox(expected, 1e-12));
  // Upwards only: the inverse of the downward chain.
  EXPECT_TRUE(model_.chain("e", "base").pose(q_).isApprox(model_.chain("base", "e").pose(q_).inverse(), 1e-12));
  EXPECT_TRUE(model_.chain("d", "d").pose(q_).isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_TRUE(model_.chain("d", "d").jointNames().empty());
}

TEST_F(TestUrdf, ModelQueries) {
  EXPECT_THAT(model_.movableJointNames(), ElementsAre("j_cont", "j_pri", "j_rev"));
  EXPECT_EQ(model_.jointLimits("j_pri"), std::make_pair(-0.2, 0.3));
  EXPECT_EQ(model_.jointLimits("j_mim"), std::make_pair(-3.0, 3.0));
  EXPECT_TRUE(std::isinf(model_.jointLimits("j_cont").second));
  EXPECT_THROW(model_.jointLimits("j_fix"), KinematicsError);
  EXPECT_TRUE(model_.hasLink("e"));
  EXPECT_FALSE(model_.hasLink("g"));
  EXPECT_EQ(model_.rootLink(), "base");
}

TEST_F(TestUrdf, ErrorsNameTheLinkJointOrFile) {
  try {
    model_.chain("base", "no_such_link");
    FAIL() << "expected KinematicsError";
  } catch (const KinematicsError& e) {
    EXPECT_THAT(e.what(), HasSubstr("test_robot.urdf' has no link 'no_such_link'"));
  }
  try {
    model_.chain("c", "e").pose(JointPositions{{"j_rev", 0.1}});
    FAIL() << "expected KinematicsError";
  } catch (const KinematicsError& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing joint positions for j_pri, j_cont"));
  }
  try {
    RobotModel::fromUrdfFile("/nonexistent/robot.urdf");
    FAIL() << "expected KinematicsError";
  } catch (const KinematicsError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot read URDF file '/nonexistent/robot.urdf'"));
  }
  try {
    RobotModel::fromUrdfString("<robot name='x'><link name='a'/><joint name='j' type='revolute'>", "broken.urdf");
    FAIL() << "expected KinematicsError";
  } catch (const KinematicsError& e) {
    EXPECT_THAT(e.what(), HasSubstr("invalid URDF 'broken.urdf'"));
  }
}

const std::string kNaoUrdf = std::string(HMCL_SOURCE_DIR) + "/config/robots/nao/nao.urdf";
const std::string kThirdPartyNaoUrdf = std::string(HMCL_SHARED_DATA_DIR) + "/robots/nao/naoV50.urdf";

TEST(NaoModel, RobotConfigNamesLinksThatExist) {
  const auto config = hmcl::Config::load(std::string(HMCL_SOURCE_DIR) + "/config/robots/nao/robot.yaml");
  const RobotConfig robot = RobotConfig::fromConfig(config);
  EXPECT_EQ(robot.urdf_path, kNaoUrdf);
  EXPECT_EQ(robot.torso_link, "torso");
  EXPECT_EQ(robot.laser_frame, "laser_frame");
  EXPECT_EQ(robot.depth_frame, "depth_camera_frame");
  EXPECT_EQ(robot.imu_frame, "ImuTorsoAccelerometer_frame");
  EXPECT_THAT(robot.head_joints, ElementsAre("HeadYaw", "HeadPitch"));
  const RobotModel model = robot.loadModel();
  EXPECT_EQ(model.chain("torso", "l_sole").jointNames().size(), 6u);
  EXPECT_THAT(model.chain("torso", "laser_frame").jointNames(), ElementsAre("HeadYaw", "HeadPitch"));
  // Legs stretched, all joints zero: the sole is HipOffsetZ + ThighLength + TibiaLength + FootHeight below.
  const auto sole = model.chain("torso", "r_sole").pose(std::vector<double>(6, 0.0));
  EXPECT_NEAR(sole.translation().z(), -(0.085 + 0.1 + 0.1029 + 0.04519), 1e-12);
  EXPECT_NEAR(sole.translation().y(), -0.05, 1e-12);
}

TEST(NaoModel, ConfiguredLinkAbsentFromUrdfIsAnErrorNamingFileAndLink) {
  auto config = hmcl::Config::fromString("robot:\n  urdf: " + kNaoUrdf +
                                         "\n  torso_link: torso\n  left_sole_link: l_sole\n"
                                         "  right_sole_link: r_foot\n");
  const RobotConfig robot = RobotConfig::fromConfig(config);
  try {
    robot.loadModel();
    FAIL() << "expected KinematicsError";
  } catch (const KinematicsError& e) {
    EXPECT_THAT(e.what(), HasSubstr("URDF '" + kNaoUrdf + "' has no link 'r_foot' (robot.right_sole_link)"));
  }
}

// Issue 13 item 7: a robot that only publishes ODOMETRY (the wheeled base of the real recording)
// has no soles; localization loads it, legged odometry names what it lacks.
TEST(RobotConfigSoles, OptionalForLocalizationRequiredByLeggedOdometry) {
  const auto config = hmcl::Config::load(std::string(HMCL_SOURCE_DIR) + "/config/robots/sick_base/robot.yaml");
  const RobotConfig robot = RobotConfig::fromConfig(config);
  EXPECT_TRUE(robot.left_sole_link.empty());
  EXPECT_NO_THROW(robot.loadModel());
  try {
    robot.requireSoles("walking odometry");
    FAIL() << "expected KinematicsError";
  } catch (const KinematicsError& e) {
    EXPECT_THAT(e.what(), HasSubstr("walking odometry needs robot.left_sole_link and robot.right_sole_link"));
  }
}

// hmcl's URDF (from Aldebaran's published dimensions) against the nao_robot package's URDF.
TEST(NaoModel, AgreesWithThirdPartyNaoUrdfOnSoleToTorsoAndHead) {
  if (!std::filesystem::exists(kThirdPartyNaoUrdf)) {
    GTEST_SKIP() << "third-party Nao URDF not found at " << kThirdPartyNaoUrdf << " (../shared/data absent)";
  }
  const RobotModel ours = RobotModel::fromUrdfFile(kNaoUrdf);
  const RobotModel theirs = RobotModel::fromUrdfFile(kThirdPartyNaoUrdf);
  std::mt19937 rng(42);
  const std::vector<std::pair<std::string, std::string>> chains = {
      {"l_sole", "torso"}, {"r_sole", "torso"}, {"l_sole", "r_sole"}, {"torso", "Head"}};
  for (const auto& [from, to] : chains) {
    const auto a = ours.chain(from, to);
    const auto b = theirs.chain(from, to);
    ASSERT_EQ(a.jointNames(), b.jointNames()) << from << " -> " << to;
    double worst_mm = 0, worst_deg = 0;
    for (int trial = 0; trial < 200; ++trial) {
      JointPositions q;
      for (const auto& joint : a.jointNames()) {
        const auto [lower, upper] = ours.jointLimits(joint);
        q[joint] = std::uniform_real_distribution<double>(lower, upper)(rng);
      }
      const Eigen::Isometry3d diff = a.pose(q).inverse() * b.pose(q);
      worst_mm = std::max(worst_mm, 1e3 * diff.translation().norm());
      worst_deg = std::max(worst_deg, Eigen::AngleAxisd(diff.linear()).angle() * 180 / M_PI);
    }
    EXPECT_LT(worst_mm, 1.0) << from << " -> " << to;
    EXPECT_LT(worst_deg, 0.1) << from << " -> " << to;
    std::cout << from << " -> " << to << ": worst difference " << worst_mm << " mm, " << worst_deg << " deg\n";
  }
}

// The Unitree G1 from the unmodified shared URDF: sole frames and a 3D lidar frame by configuration.
const std::string kG1Urdf = std::string(HMCL_SHARED_DATA_DIR) + "/robots/g1/g1_29dof_rev_1_0.urdf";

TEST(G1Model, SoleFramesByConfigurationLeaveTheUrdfUnchanged) {
  if (!std::filesystem::exists(kG1Urdf)) GTEST_SKIP() << "G1 URDF not found at " << kG1Urdf;
  const RobotConfig robot =
      RobotConfig::fromConfig(hmcl::Config::load(std::string(HMCL_SOURCE_DIR) + "/config/robots/g1/robot.yaml"));
  EXPECT_EQ(std::filesystem::canonical(robot.urdf_path), std::filesystem::canonical(kG1Urdf));
  ASSERT_EQ(robot.frames.size(), 2u);
  const RobotModel plain = RobotModel::fromUrdfFile(kG1Urdf);
  EXPECT_FALSE(plain.hasLink("left_sole"));
  const RobotModel model = robot.loadModel();
  EXPECT_TRUE(model.hasLink("left_sole") && model.hasLink("right_sole") && model.hasLink("mid360_link"));
  EXPECT_NEAR(model.totalMass(), 33.34, 0.01);
  EXPECT_EQ(RobotModel::fromUrdfFile(kNaoUrdf).totalMass(), 0.0);  // hmcl's Nao has no inertials
  // The sole is 35 mm below the ankle roll link, in its frame, whatever the ankle angles.
  const auto ankle_to_sole = model.chain("left_ankle_roll_link", "left_sole");
  EXPECT_TRUE(ankle_to_sole.jointNames().empty());
  EXPECT_NEAR((ankle_to_sole.pose(nullptr).translation() - Eigen::Vector3d(0, 0, -0.035)).norm(), 0.0, 1e-15);
  // The legs from the pelvis: hip pitch, roll, yaw, knee, ankle pitch, roll; no waist joint.
  EXPECT_THAT(model.chain("pelvis", "left_sole").jointNames(),
              ElementsAre("left_hip_pitch_joint", "left_hip_roll_joint", "left_hip_yaw_joint", "left_knee_joint",
                          "left_ankle_pitch_joint", "left_ankle_roll_joint"));
  // From torso_link the leg chains run through the waist (the other choice of torso frame).
  EXPECT_EQ(model.chain("torso_link", "left_sole").jointNames().size(), 9u);
  EXPECT_THAT(model.chain("pelvis", "mid360_link").jointNames(),
              ElementsAre("waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint"));
  // All joints zero: hip offsets, the thigh (hip yaw + knee origins) pitched by the hip roll
  // joint's -0.1749 rad, shank, ankle and the configured 35 mm down to the sole.
  const auto sole = model.chain("pelvis", "left_sole").pose(std::vector<double>(6, 0.0));
  const Eigen::Vector3d thigh =
      Eigen::AngleAxisd(-0.1749, Eigen::Vector3d::UnitY()) * Eigen::Vector3d(0.025001 - 0.078273, 0, -0.12412 - 0.17734);
  EXPECT_NEAR(sole.translation().z(), -0.1027 - 0.030465 + thigh.z() - 0.30001 - 0.017558 - 0.035, 1e-9);
}

TEST(G1Model, ConfiguredFrameErrorsNameTheKey) {
  if (!std::filesystem::exists(kG1Urdf)) GTEST_SKIP() << "G1 URDF not found at " << kG1Urdf;
  const std::string head = "robot:\n  urdf: " + kG1Urdf + "\n  torso_link: pelvis\n  left_sole_link: left_sole\n"
                           "  right_sole_link: right_ankle_roll_link\n  frames:\n    left_sole:\n      parent: ";
  try {
    RobotConfig::fromConfig(hmcl::Config::fromString(head + "left_foot\n")).loadModel();
    FAIL() << "expected KinematicsError";
  } catch (const KinematicsError& e) {
    EXPECT_THAT(e.what(), HasSubstr("has no link 'left_foot' (robot.frames.left_sole.parent)"));
  }
  const std::string twice = "robot:\n  urdf: " + kG1Urdf + "\n  torso_link: pelvis\n  left_sole_link: left_ankle_roll_link"
                            "\n  right_sole_link: right_ankle_roll_link\n  frames:\n    left_ankle_roll_link:\n"
                            "      parent: pelvis\n";
  EXPECT_THROW(RobotConfig::fromConfig(hmcl::Config::fromString(twice)).loadModel(), KinematicsError);
  // A frame no configured link names is an unknown key.
  const auto config = hmcl::Config::fromString(head + "left_ankle_roll_link\n    spare:\n      parent: pelvis\n");
  RobotConfig::fromConfig(config).loadModel();
  EXPECT_THAT(config.unknownKeys(), ::testing::Contains(HasSubstr("robot.frames.spare")));
}

}  // namespace
