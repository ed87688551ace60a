// A small analytic test world for filter tests: axis-aligned boxes (floor, walls, furniture),
// exact ray casting against them, a surface-sampled map, and a planar laser.
#pragma once

#include "hmcl/map/occupancy_map.hpp"

#include <mrpt/poses/CPose3D.h>
#include <mrpt/random/RandomGenerators.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace hmcl::testing {

struct Box {
  Eigen::Vector3d min, max;
};

// Box faces lie on voxel centres of a 5 cm map (k·0.05 + 0.025), so that the map built from
// surface samples has no half-voxel offset against the true geometry.
constexpr double kFaceOffset = 0.025;

// An 8 m × 6 m room, 2.5 m high, with a table, a cabinet and a pillar, floor top at z = kFaceOffset.
inline std::vector<Box> officeRoom() {
  std::vector<Box> boxes = {
      {{-0.1, -0.1, -0.1}, {8.1, 6.1, 0.0}},  // floor
      {{-0.1, -0.1, 0.0}, {0.0, 6.1, 2.5}},   // walls
      {{8.0, -0.1, 0.0}, {8.1, 6.1, 2.5}},
      {{-0.1, -0.1, 0.0}, {8.1, 0.0, 2.5}},
      {{-0.1, 6.0, 0.0}, {8.1, 6.1, 2.5}},
      {{2.0, 4.0, 0.0}, {3.5, 4.8, 0.75}},    // table
      {{6.5, 0.0, 0.0}, {8.0, 0.6, 1.8}},     // cabinet
      {{5.0, 3.0, 0.0}, {5.4, 3.4, 2.5}},     // pillar
      {{0.0, 2.0, 0.0}, {0.5, 3.5, 1.0}},     // shelf
  };
  for (Box& b : boxes) {
    b.min.array() += kFaceOffset;
    b.max.array() += kFaceOffset;
  }
  return boxes;
}

// Distance along the ray to the first box surface, or +inf.
inline double castRay(const std::vector<Box>& boxes, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (const Box& b : boxes) {
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    bool hit = true;
    for (int k = 0; k < 3 && hit; ++k) {
      if (std::abs(d(k)) < 1e-12) {
        hit = o(k) >= b.min(k) && o(k) <= b.max(k);
        continue;
      }
      double a = (b.min(k) - o(k)) / d(k), c = (b.max(k) - o(k)) / d(k);
      if (a > c) std::swap(a, c);
      t0 = std::max(t0, a);
      t1 = std::min(t1, c);
      hit = t0 <= t1;
    }
    if (hit && t0 < best) best = t0;
  }
  return best;
}

// Points on every box face, `spacing` apart: what a survey of the surfaces would give.
inline std::vector<Eigen::Vector3f> surfaceSamples(const std::vector<Box>& boxes, double spacing) {
  std::vector<Eigen::Vector3f> points;
  for (const Box& b : boxes) {
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (double side : {b.min(axis), b.max(axis)}) {
        for (double s = b.min(u); s <= b.max(u) + 1e-9; s += spacing)
          for (double t = b.min(v); t <= b.max(v) + 1e-9; t += spacing) {
            Eigen::Vector3d p;
            p(axis) = side;
            p(u) = s;
            p(v) = t;
            points.push_back(p.cast<float>());
          }
      }
    }
  }
  return points;
}

struct PlanarLaser {
  int beams = 683;
  double fov = 240.0 * M_PI / 180.0;
  double max_range = 5.6;
  double noise = 0.01;
  double rad0() const { return -0.5 * fov; }
  double radstep() const { return fov / (beams - 1); }
  // Ranges measured from a sensor pose in the map (max_range + 1 where nothing is hit).
  std::vector<float> scan(const std::vector<Box>& world, const Eigen::Isometry3d& sensor_in_map,
                          mrpt::random::CRandomGenerator& rng) const {
    std::vector<float> ranges(beams);
    for (int i = 0; i < beams; ++i) {
      const double a = rad0() + i * radstep();
      const Eigen::Vector3d d = sensor_in_map.linear() * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
      const double r = castRay(world, sensor_in_map.translation(), d);
      ranges[i] = r > max_range ? static_cast<float>(max_range + 1.0)
                                : static_cast<float>(r + noise * rng.drawGaussian1D_normalized());
    }
    return ranges;
  }
};

}  // namespace hmcl::testing
