// A small world of axis-aligned boxes with exact (analytic) ray ranges, for tests and benchmarks.
#pragma once

#include "hmcl/map/occupancy_map.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <vector>

namespace hmcl::testing {

struct BoxWorld {
  std::vector<Eigen::AlignedBox3f> boxes;

  // A 6 m x 5 m room, 2.5 m high, with a floor, four walls and some furniture (no symmetry).
  static BoxWorld room() {
    BoxWorld w;
    // Floor and walls one 5 cm cell thick, as a range sensor sees them.
    w.boxes.emplace_back(Eigen::Vector3f(-0.05f, -0.05f, -0.05f), Eigen::Vector3f(6.05f, 5.05f, 0.f));  // floor
    w.boxes.emplace_back(Eigen::Vector3f(-0.05f, -0.05f, 0.f), Eigen::Vector3f(0.f, 5.05f, 2.5f));      // wall x=0
    w.boxes.emplace_back(Eigen::Vector3f(6.f, -0.05f, 0.f), Eigen::Vector3f(6.05f, 5.05f, 2.5f));       // wall x=6
    w.boxes.emplace_back(Eigen::Vector3f(-0.05f, -0.05f, 0.f), Eigen::Vector3f(6.05f, 0.f, 2.5f));      // wall y=0
    w.boxes.emplace_back(Eigen::Vector3f(-0.05f, 5.f, 0.f), Eigen::Vector3f(6.05f, 5.05f, 2.5f));       // wall y=5
    w.boxes.emplace_back(Eigen::Vector3f(1.0f, 3.2f, 0.f), Eigen::Vector3f(2.2f, 4.0f, 0.75f));         // table
    w.boxes.emplace_back(Eigen::Vector3f(4.3f, 0.6f, 0.f), Eigen::Vector3f(4.8f, 1.1f, 1.2f));          // cabinet
    w.boxes.emplace_back(Eigen::Vector3f(3.4f, 3.5f, 0.f), Eigen::Vector3f(3.7f, 3.8f, 0.45f));         // box
    w.boxes.emplace_back(Eigen::Vector3f(0.f, 1.8f, 0.f), Eigen::Vector3f(0.5f, 2.6f, 1.8f));           // shelf
    // Surfaces off the cell boundaries of any grid used in tests, as in real maps.
    for (auto& b : w.boxes) b.translate(Eigen::Vector3f(0.0131f, 0.0217f, 0.0113f));
    return w;
  }

  // Cell centres inside the boxes, at `resolution`; with shell > 0 only those within `shell` of a
  // box face (maps built from range sensors hold surfaces, not solid interiors).
  std::vector<Eigen::Vector3f> cellCentres(double resolution, double shell = 0) const {
    std::vector<Eigen::Vector3f> points;
    for (const auto& b : boxes) {
      const Eigen::Vector3i lo = (b.min().cast<double>() / resolution).array().floor().cast<int>();
      const Eigen::Vector3i hi = (b.max().cast<double>() / resolution).array().ceil().cast<int>();
      for (int z = lo.z(); z < hi.z(); ++z)
        for (int y = lo.y(); y < hi.y(); ++y)
          for (int x = lo.x(); x < hi.x(); ++x) {
            const Eigen::Vector3f c = ((Eigen::Vector3d(x, y, z).array() + 0.5) * resolution).cast<float>();
            if (!b.contains(c)) continue;
            const float to_face = std::min((c - b.min()).minCoeff(), (b.max() - c).minCoeff());
            if (shell <= 0 || to_face < shell) points.push_back(c);
          }
    }
    return points;
  }
  // Points on the box faces, `spacing` apart: what a range sensor sees.
  std::vector<Eigen::Vector3f> surfacePoints(float spacing) const {
    std::vector<Eigen::Vector3f> points;
    for (const auto& b : boxes)
      for (int axis = 0; axis < 3; ++axis)
        for (float face : {b.min()[axis], b.max()[axis]}) {
          const int u = (axis + 1) % 3, v = (axis + 2) % 3;
          for (float a = b.min()[u]; a <= b.max()[u]; a += spacing)
            for (float c = b.min()[v]; c <= b.max()[v]; c += spacing) {
              Eigen::Vector3f p;
              p[axis] = face, p[u] = a, p[v] = c;
              points.push_back(p);
            }
        }
    return points;
  }
  // The map a sensor would build: every cell that holds a piece of surface is occupied.
  map::OccupancyMap surfaceMap(double resolution) const {
    return map::OccupancyMap::fromPoints(surfacePoints(float(resolution / 4)), resolution);
  }
  map::OccupancyMap map(double resolution, double shell = 0) const {
    return map::OccupancyMap::fromPoints(cellCentres(resolution, shell), resolution);
  }

  // Exact range along a unit direction to the first box (slab method); inf if none.
  float range(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction) const {
    float best = std::numeric_limits<float>::infinity();
    for (const auto& b : boxes) {
      float t0 = 0, t1 = best;
      bool hit = true;
      for (int a = 0; a < 3 && hit; ++a) {
        if (std::abs(direction[a]) < 1e-9f) {
          hit = origin[a] >= b.min()[a] && origin[a] <= b.max()[a];
          continue;
        }
        float ta = (b.min()[a] - origin[a]) / direction[a], tb = (b.max()[a] - origin[a]) / direction[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta), t1 = std::min(t1, tb);
        hit = t0 <= t1;
      }
      if (hit) best = std::min(best, t0);
    }
    return best;
  }
};

// Sensor pose from x, y, z, roll, pitch, yaw (rotation Rz(yaw) Ry(pitch) Rx(roll)).
inline Eigen::Isometry3f pose6(float x, float y, float z, float roll, float pitch, float yaw) {
  Eigen::Isometry3f t = Eigen::Isometry3f::Identity();
  t.translation() = Eigen::Vector3f(x, y, z);
  t.linear() = (Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()) * Eigen::AngleAxisf(pitch, Eigen::Vector3f::UnitY()) *
                Eigen::AngleAxisf(roll, Eigen::Vector3f::UnitX()))
                   .toRotationMatrix();
  return t;
}

}  // namespace hmcl::testing
