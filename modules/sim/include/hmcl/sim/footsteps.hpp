// Footstep plans along a path: straight lines, arcs, turns in place, side steps, waypoints or a
// random walk through free space, with the foot heights taken from the world (stairs).
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/sim/world.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace hmcl::sim {

enum class Foot { Left = 0, Right = 1 };
inline Foot otherFoot(Foot f) { return f == Foot::Left ? Foot::Right : Foot::Left; }
inline const char* footName(Foot f) { return f == Foot::Left ? "left" : "right"; }

// A planar pose (x, y, yaw) on the ground.
struct Pose2 {
  double x = 0, y = 0, yaw = 0;
  Pose2 compose(const Pose2& d) const;   // this ⊕ d
  Pose2 between(const Pose2& to) const;  // this⁻¹ ⊕ to
};

struct GaitParams {
  double step_length = 0.10;    // swing foot travel per step, walking forward [m]
  double step_width = 0.10;     // lateral distance between the sole origins [m]
  double turn_step_deg = 16.0;  // swing foot yaw change per step when turning [deg]
  double side_step = 0.05;      // swing foot travel per side step [m]
  double step_duration = 0.45;  // one step: double support + swing [s]
  double double_support_fraction = 0.25;
  double swing_height = 0.02;     // foot clearance at mid-swing above the higher of start/end [m]
  double torso_height = 0.29;     // torso origin above the mean sole height [m]
  double sway = 0.015;            // lateral torso sway towards the support foot [m]
  double bob = 0.004;             // vertical torso bob (peak to peak / 2) [m]
  double torso_roll_deg = 1.0;    // torso roll wobble with the sway [deg]
  double torso_pitch_deg = 2.0;   // constant forward lean [deg]
  double stand_time = 1.0;        // standing still before the first and after the last step [s]
  double max_step_height = 0.05;  // larger height changes between footsteps are errors [m]
  double body_radius = 0.1;       // no obstacle this close to the walking frame, 10-45 cm up [m] (0: unchecked)
  // The sole's footprint about its frame (it must rest on one flat surface) [m].
  double sole_back = 0.045, sole_front = 0.085, sole_half_width = 0.035;

  // Overrides from a `gait:` section (all keys optional).
  void read(const Config& gait);
};

struct Footstep {
  Foot foot = Foot::Left;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // sole origin on the ground, map frame
  double yaw = 0.0;
  Eigen::Isometry3d pose() const;
};

struct FootstepPlan {
  std::string name;  // the path's name
  Footstep initial_left, initial_right;
  std::vector<Footstep> steps;  // in order; the foot of each alternates or repeats (step-to)
  GaitParams gait;
  double length = 0.0;  // distance travelled by the walking frame [m]
  double turned = 0.0;  // total |yaw| turned [rad]
};

// Plans the footsteps of a path file (see docs/simulator.md): `path.start`, `path.gait`, and
// one of `path.segments`, `path.waypoints` or `path.random`. Foot heights come from the world;
// a footstep straddling an edge or stepping higher than gait.max_step_height is a ConfigError
// naming the path file. `seed` drives `path.random`.
FootstepPlan planFootsteps(const Config& path_file, const GaitParams& defaults, const World& world, uint64_t seed);

}  // namespace hmcl::sim
