// The simulated 3D world: exact geometry the sensors are ray cast against. Either a set of solid
// boxes (floors, walls, furniture, stair steps) read from YAML, or an existing OctoMap.
#pragma once

#include "hmcl/core/config.hpp"

#include <Eigen/Geometry>

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace hmcl::sim {

constexpr double kNoHit = std::numeric_limits<double>::infinity();

class World {
 public:
  virtual ~World() = default;
  // Distance along the unit vector `direction` from `origin` to the first surface, if it lies
  // within `max_range`; kNoHit otherwise.
  virtual double castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range) const = 0;
  // Points on every surface, about `spacing` apart (deterministic, no points inside solids).
  virtual std::vector<Eigen::Vector3d> sampleSurfaces(double spacing) const = 0;
  // Axis-aligned bounds of all geometry.
  virtual Eigen::AlignedBox3d bounds() const = 0;
  // What the world is ("12 boxes from office.yaml", "OctoMap geb079.bt (8 cm)").
  virtual std::string description() const = 0;
  // Name for manifests.
  virtual std::string name() const = 0;

  // Height of the first surface below (x, y), searching down from z_from by at most max_drop.
  virtual std::optional<double> groundHeight(double x, double y, double z_from, double max_drop = 3.0) const;
  // castRay at time `time_s` of a run: worlds with moving occluders (people) override it; castRay
  // itself is the static world (what footstep planning avoids).
  virtual double castRayAt(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range,
                           double /*time_s*/) const {
    return castRay(origin, direction, max_range);
  }
};

// A world frozen at one time of a run: castRay is the world's castRayAt(time). What the sensors see.
class WorldAt : public World {
 public:
  WorldAt(const World& world, double time_s) : world_(world), time_s_(time_s) {}
  double castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range) const override {
    return world_.castRayAt(origin, direction, max_range, time_s_);
  }
  std::vector<Eigen::Vector3d> sampleSurfaces(double spacing) const override { return world_.sampleSurfaces(spacing); }
  Eigen::AlignedBox3d bounds() const override { return world_.bounds(); }
  std::string description() const override { return world_.description(); }
  std::string name() const override { return world_.name(); }
  std::optional<double> groundHeight(double x, double y, double z_from, double max_drop = 3.0) const override {
    return world_.groundHeight(x, y, z_from, max_drop);
  }

 private:
  const World& world_;
  double time_s_;
};

// A solid box: center, half extents along its own axes, rotated by yaw about z.
struct Box {
  std::string name;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_size = Eigen::Vector3d::Zero();
  double yaw = 0.0;

  Eigen::AlignedBox3d aabb() const;
  bool contains(const Eigen::Vector3d& p, double margin = 0.0) const;
  // Entry distance of the ray into the box in [0, max_range], or kNoHit (ray starting inside: 0).
  double intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range) const;
};

// Boxes with a bounding volume hierarchy for fast exact ray casting.
class BoxWorld : public World {
 public:
  BoxWorld(std::string name, std::vector<Box> boxes, std::string origin = "");

  double castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range) const override;
  std::vector<Eigen::Vector3d> sampleSurfaces(double spacing) const override;
  Eigen::AlignedBox3d bounds() const override;
  std::string description() const override;
  std::string name() const override { return name_; }

  const std::vector<Box>& boxes() const { return boxes_; }
  // True if p lies strictly inside some box (by more than margin).
  bool insideSolid(const Eigen::Vector3d& p, double margin) const;

 private:
  struct Node {
    Eigen::AlignedBox3d bounds;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int first = 0, count = 0;   // leaf: range in order_
  };
  int build(int first, int count);

  std::string name_, origin_;
  std::vector<Box> boxes_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

// An existing OctoMap as the world: rays end on the faces of occupied voxels.
class OctoMapWorld : public World {
 public:
  // floor_z: the known height of a flat floor (NaN: none). Real maps have voxel noise and holes
  // in the floor; with floor_z set, ground found within a voxel or two of it (or none at all
  // below it) is that floor, so footsteps stay on the plane the robot really walks on.
  explicit OctoMapWorld(const std::string& bt_path, double floor_z = std::numeric_limits<double>::quiet_NaN());
  ~OctoMapWorld() override;

  double castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range) const override;
  std::vector<Eigen::Vector3d> sampleSurfaces(double spacing) const override;
  Eigen::AlignedBox3d bounds() const override;
  std::string description() const override;
  std::string name() const override { return name_; }
  std::optional<double> groundHeight(double x, double y, double z_from, double max_drop = 3.0) const override;
  const octomap::OcTree& tree() const { return *tree_; }

 private:
  std::string path_, name_;
  double floor_z_;
  std::unique_ptr<octomap::OcTree> tree_;
};

// A person (or anything moving) walking back and forth along a polyline at constant speed: a box
// of `size` facing its direction of travel, standing on z = 0 of its path points.
struct Pedestrian {
  std::string name;
  Eigen::Vector3d size = Eigen::Vector3d(0.45, 0.3, 1.75);  // along travel, across, height [m]
  std::vector<Eigen::Vector3d> path;                        // x, y, floor z of each point [m]
  double speed = 0.8;                                       // [m/s]
  double start_offset = 0;                                  // [m] along the path at t = 0
  Box at(double time_s) const;
};

// What differs between the world the sensors see and the map the localizer gets (docs/simulator.md,
// "Worlds that differ from their maps").
struct Mismatch {
  std::vector<Box> unmapped;  // in the world, not in the map (furniture added, a door closed now)
  std::vector<Box> map_only;  // solid in the map, empty in the world: the world's own geometry inside is removed too
  std::vector<Box> glass;     // in the map and in the world, but a beam reaching it returns nothing
  std::vector<Pedestrian> people; // in the world at their time, never in the map
  double no_return_beyond = 0;  // [m] surfaces farther than this return nothing (dark, grazing); 0: off
};

// A world whose map differs from it. The sensors see `world` changed by the mismatch (castRayAt);
// sampleSurfaces (and so every exported map) is `map` plus map_only and glass boxes.
class MismatchWorld : public World {
 public:
  // `world` and `map` may be the same object (an OctoMap world), or the base with and without
  // the boxes named in a variant's `removed:` list.
  MismatchWorld(std::string name, std::shared_ptr<const World> world, std::shared_ptr<const World> map,
                Mismatch mismatch);

  double castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range) const override;
  double castRayAt(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range,
                   double time_s) const override;
  // The same ray against what the map holds (map, map_only and glass boxes as solids).
  double castRayMapped(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range) const;
  std::vector<Eigen::Vector3d> sampleSurfaces(double spacing) const override;
  Eigen::AlignedBox3d bounds() const override;
  std::string description() const override;
  std::string name() const override { return name_; }
  // The ground of the base world: nobody stands on people or unmapped furniture.
  std::optional<double> groundHeight(double x, double y, double z_from, double max_drop = 3.0) const override;
  const Mismatch& mismatch() const { return mismatch_; }

 private:
  double castStatic(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range,
                    bool& is_glass) const;

  std::string name_;
  std::shared_ptr<const World> world_, map_;
  Mismatch mismatch_;
  std::unique_ptr<BoxWorld> map_extra_;  // map_only and glass boxes, for sampling and castRayMapped
};

// Reads the `world:` section of a world file (see docs/simulator.md). Throws ConfigError naming
// the file and key at fault.
std::unique_ptr<World> loadWorld(const Config& world_file);

}  // namespace hmcl::sim
