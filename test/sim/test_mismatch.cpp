// Worlds that differ from their maps: unmapped and map-only boxes, glass, people, no-return range,
// and the share of beams that hit something the map does not have in the shipped variants.
#include "sim_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace hmcl::sim {
namespace {

using testing::loadWorldFile;
using testing::sourcePath;
using testing::writeTemp;

// testing::kKnownRoomYaml plus a crate.
const std::string kRoom = std::string(testing::kKnownRoomYaml) + R"(  boxes:
    - {name: crate, min: [3.0, 2.0, 0.0], max: [3.5, 2.5, 1.0]}
)";

std::unique_ptr<World> variant(const std::string& body) {
  writeTemp("mismatch_room.yaml", kRoom);
  return loadWorldFile(
      writeTemp("room_variant.yaml", "world:\n  name: room_variant\n  base: mismatch_room.yaml\n" + body));
}

const Eigen::Vector3d kEast(1, 0, 0), kNorth(0, 1, 0);

TEST(MismatchWorld, UnmappedBoxesAreSeenButNotMapped) {
  const auto w = variant("  unmapped:\n    - {name: cabinet, min: [2.0, 0.5, 0.0], max: [2.5, 1.5, 1.2]}\n");
  const auto& m = dynamic_cast<const MismatchWorld&>(*w);
  const Eigen::Vector3d o(1.0, 1.0, 0.5);
  EXPECT_NEAR(w->castRayAt(o, kEast, 10, 0), 1.0, 1e-9);  // the cabinet's west face at x = 2
  EXPECT_NEAR(m.castRayMapped(o, kEast, 10), 3.0, 1e-9);  // the map: the wall at x = 4
  // Not in any exported map: no surface sample inside or on the cabinet.
  for (const auto& p : w->sampleSurfaces(0.05))
    ASSERT_FALSE(p.x() > 1.99 && p.x() < 2.51 && p.y() > 0.49 && p.y() < 1.51 && p.z() > 0.01) << p.transpose();
}

TEST(MismatchWorld, MapOnlyBoxesAreMappedAndRemoveTheWorldsGeometryInside) {
  // A door closed in the map, open in the world: the east wall is cut out between y = 1 and 2.
  const auto w = variant("  map_only:\n    - {name: door, min: [3.9, 1.0, 0.05], max: [4.2, 2.0, 2.0]}\n");
  const auto& m = dynamic_cast<const MismatchWorld&>(*w);
  const Eigen::Vector3d through(1.0, 1.5, 0.5), beside(1.0, 0.5, 0.5);
  EXPECT_EQ(w->castRayAt(through, kEast, 10, 0), kNoHit);   // through the open door, nothing behind
  EXPECT_NEAR(w->castRayAt(beside, kEast, 10, 0), 3.0, 1e-9);  // the wall beside the door stays
  EXPECT_NEAR(m.castRayMapped(through, kEast, 10), 2.9, 1e-9);  // the door slab in the map
  size_t on_door = 0;
  for (const auto& p : w->sampleSurfaces(0.05)) on_door += std::abs(p.x() - 3.9) < 1e-9 && p.y() > 1.0 && p.y() < 2.0;
  EXPECT_GT(on_door, 100u);
}

TEST(MismatchWorld, RemovedBoxesStayInTheMapOnly) {
  const auto w = variant("  removed: [crate]\n");
  const auto& m = dynamic_cast<const MismatchWorld&>(*w);
  const Eigen::Vector3d o(1.0, 2.25, 0.5);
  EXPECT_NEAR(w->castRayAt(o, kEast, 10, 0), 3.0, 1e-9);
  EXPECT_NEAR(m.castRayMapped(o, kEast, 10), 2.0, 1e-9);
  EXPECT_THROW(variant("  removed: [no_such_box]\n"), ConfigError);
}

TEST(MismatchWorld, GlassReturnsNothingToSensorsButIsSolidForWalking) {
  const auto w = variant("  glass:\n    - {name: pane, min: [2.0, 0.0, 0.0], max: [2.05, 3.0, 2.5]}\n");
  const Eigen::Vector3d o(1.0, 1.0, 0.5);
  EXPECT_EQ(w->castRayAt(o, kEast, 10, 0), kNoHit);
  EXPECT_NEAR(w->castRay(o, kEast, 10), 1.0, 1e-9);
  EXPECT_NEAR(dynamic_cast<const MismatchWorld&>(*w).castRayMapped(o, kEast, 10), 1.0, 1e-9);
  EXPECT_NEAR(w->castRayAt(o, -kEast, 10, 0), 1.0, 1e-9);  // the west wall behind is unaffected
}

TEST(MismatchWorld, PeopleWalkBackAndForthAndAreSeenAtTheirTime) {
  // From (1, 0.5) to (1, 2.5) at 0.5 m/s, 0.4 m deep along travel, 0.2 m wide.
  const auto w = variant(
      "  people:\n    - {name: p, path: [[1.0, 0.5], [1.0, 2.5]], speed: 0.5, size: [0.4, 0.2, 1.7]}\n");
  const auto& person = dynamic_cast<const MismatchWorld&>(*w).mismatch().people.at(0);
  EXPECT_NEAR(person.at(0).center.y(), 0.5, 1e-9);
  EXPECT_NEAR(person.at(2).center.y(), 1.5, 1e-9);
  EXPECT_NEAR(person.at(4).center.y(), 2.5, 1e-9);
  EXPECT_NEAR(person.at(6).center.y(), 1.5, 1e-9);  // on the way back
  EXPECT_NEAR(person.at(2).center.z(), 0.85, 1e-9);
  const Eigen::Vector3d o(0.2, 1.5, 0.5);
  EXPECT_NEAR(w->castRayAt(o, kEast, 10, 2.0), 0.7, 1e-9);  // faces across travel: half width 0.1
  EXPECT_NEAR(w->castRayAt(o, kEast, 10, 0.0), 3.8, 1e-9);  // not there yet: the east wall
  EXPECT_NEAR(w->castRay(o, kEast, 10), 3.8, 1e-9);         // the static world has no people
  EXPECT_NEAR(WorldAt(*w, 2.0).castRay(o, kEast, 10), 0.7, 1e-9);
}

TEST(MismatchWorld, NothingReturnsBeyondTheNoReturnRange) {
  const auto w = variant("  no_return_beyond: 2.5\n");
  EXPECT_EQ(w->castRayAt(Eigen::Vector3d(1.0, 1.0, 0.5), kEast, 10, 0), kNoHit);  // wall at 3 m
  EXPECT_NEAR(w->castRayAt(Eigen::Vector3d(1.0, 1.0, 0.5), kNorth, 10, 0), 2.0, 1e-9);
}

TEST(MismatchWorld, ErrorsNameTheFileAndKey) {
  try {
    variant("  unmapped:\n    - {name: c, min: [2.0, 0.5, 0.0], max: [2.5, 1.5, 1.2], colour: red}\n");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("room_variant.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("world.unmapped[0].colour"), std::string::npos) << e.what();
  }
  EXPECT_THROW(variant("  people:\n    - {name: p, path: [[1.0, 0.5]]}\n"), ConfigError);
}

// The share of a planar scan's beams whose range in the world differs by more than 0.1 m from the
// range in the map (no return = max range): beams on unmapped objects, through removed ones,
// onto glass, beyond the no-return range.
double unmappedShare(const MismatchWorld& w, const Eigen::Vector3d& origin, double yaw, double time_s) {
  constexpr int kBeams = 240;
  constexpr double kFov = 240 * M_PI / 180, kMaxRange = 5.6;
  int differing = 0;
  for (int k = 0; k < kBeams; ++k) {
    const double a = yaw - kFov / 2 + kFov * k / (kBeams - 1);
    const Eigen::Vector3d d(std::cos(a), std::sin(a), 0);
    const double seen = std::min(w.castRayAt(origin, d, kMaxRange, time_s), kMaxRange);
    const double mapped = std::min(w.castRayMapped(origin, d, kMaxRange), kMaxRange);
    differing += std::abs(seen - mapped) > 0.1;
  }
  return double(differing) / kBeams;
}

// Along a straight walk at 0.1 m/s (about the Nao's pace), laser 0.45 m above the floor.
std::pair<double, double> shareAlongWalk(const MismatchWorld& w, Eigen::Vector2d from, Eigen::Vector2d to) {
  const double length = (to - from).norm(), yaw = std::atan2(to.y() - from.y(), to.x() - from.x());
  double max_share = 0, sum = 0;
  int n = 0;
  for (double s = 0; s <= length; s += 0.1, ++n) {
    const Eigen::Vector2d p = from + (to - from) * (s / length);
    const double share = unmappedShare(w, Eigen::Vector3d(p.x(), p.y(), 0.45), yaw, s / 0.1);
    max_share = std::max(max_share, share), sum += share;
  }
  return {max_share, sum / n};
}

TEST(MismatchWorlds, OfficeVariantHasAQuarterOfTheBeamsOnUnmappedThingsAtTimes) {
  const auto w = loadWorldFile(sourcePath("config/worlds/office_mismatch.yaml"));
  const auto [max_share, mean_share] =
      shareAlongWalk(dynamic_cast<const MismatchWorld&>(*w), {0.9, 2.1}, {4.4, 2.1});  // office_5m's first leg
  std::cout << "office_mismatch: beams differing from the map along office_5m: max " << max_share << ", mean "
            << mean_share << "\n";
  EXPECT_GE(max_share, 0.25);
  EXPECT_GE(mean_share, 0.10);
}

TEST(MismatchWorlds, Geb079VariantHasAQuarterOfTheBeamsOnUnmappedThingsAtTimes) {
  const std::string bt = std::string(HMCL_SHARED_DATA_DIR) + "/maps/geb079.bt";
  if (!std::filesystem::exists(bt)) GTEST_SKIP() << "third-party map " << bt << " not present";
  const auto w = loadWorldFile(sourcePath("config/worlds/geb079_mismatch.yaml"));
  const auto [max_share, mean_share] =
      shareAlongWalk(dynamic_cast<const MismatchWorld&>(*w), {-5.0, -0.6}, {0.0, -0.6});  // geb079_corridor_5m
  std::cout << "geb079_mismatch: beams differing from the map along geb079_corridor_5m: max " << max_share
            << ", mean " << mean_share << "\n";
  EXPECT_GE(max_share, 0.25);
  EXPECT_GE(mean_share, 0.10);
}

}  // namespace
}  // namespace hmcl::sim
