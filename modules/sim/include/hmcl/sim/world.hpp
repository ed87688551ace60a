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

// Reads the `world:` section of a world file (see docs/simulator.md). Throws ConfigError naming
// the file and key at fault.
std::unique_ptr<World> loadWorld(const Config& world_file);

}  // namespace hmcl::sim
