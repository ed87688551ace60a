#include "hmcl/map/occupancy_grid.hpp"

#include <algorithm>
#include <limits>

namespace hmcl::map {

GridGeometry GridGeometry::around(const OccupancyMap& map, int margin_cells) {
  GridGeometry g;
  g.resolution = map.resolution();
  const Eigen::AlignedBox3d b = map.bounds();
  const Eigen::Vector3i lo(int(std::lround(b.min().x() / g.resolution)), int(std::lround(b.min().y() / g.resolution)),
                           int(std::lround(b.min().z() / g.resolution)));
  const Eigen::Vector3i hi(int(std::lround(b.max().x() / g.resolution)), int(std::lround(b.max().y() / g.resolution)),
                           int(std::lround(b.max().z() / g.resolution)));
  g.min_key = lo - Eigen::Vector3i::Constant(margin_cells);
  g.size = hi - lo + Eigen::Vector3i::Constant(2 * margin_cells);
  return g;
}

OccupancyGrid::OccupancyGrid(const OccupancyMap& map, int margin_cells)
    : geometry_(GridGeometry::around(map, margin_cells)) {
  const Eigen::Vector3i& n = geometry_.size;
  bits_.assign(size_t((geometry_.numCells() + 63) / 64), 0);
  brick_size_ = (n.array() + 3) / 4;
  bricks_.assign(size_t((int64_t(brick_size_.x()) * brick_size_.y() * brick_size_.z() + 63) / 64), 0);
  for (const auto& p : map.occupiedPoints()) {
    const Eigen::Vector3i c = geometry_.cellOf(p);
    const int64_t i = geometry_.index(c);
    bits_[size_t(i >> 6)] |= uint64_t(1) << (i & 63);
    const Eigen::Vector3i b = c / 4;
    const int64_t bi = b.x() + int64_t(brick_size_.x()) * (b.y() + int64_t(brick_size_.y()) * b.z());
    bricks_[size_t(bi >> 6)] |= uint64_t(1) << (bi & 63);
  }
}

RayHit OccupancyGrid::castRay(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float max_range) const {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const float inv_res = float(1.0 / geometry_.resolution);
  const Eigen::Vector3i& n = geometry_.size;
  // Ray in grid units (1 = one cell), origin at the grid's minimum corner.
  const Eigen::Vector3f g = origin * inv_res - geometry_.min_key.cast<float>();
  const float t_max = max_range * inv_res;
  const RayHit miss{max_range, false, Eigen::Vector3i::Zero()};

  int step[3];
  float inv_d[3];
  for (int a = 0; a < 3; ++a) {
    step[a] = direction[a] > 0 ? 1 : (direction[a] < 0 ? -1 : 0);
    inv_d[a] = direction[a] != 0 ? 1.0f / direction[a] : kInf;
  }

  // Clip the ray to the grid box (slab method).
  float t = 0;
  float t_exit = t_max;
  for (int a = 0; a < 3; ++a) {
    if (step[a] == 0) {
      if (g[a] < 0 || g[a] >= float(n[a])) return miss;
      continue;
    }
    float t0 = (0 - g[a]) * inv_d[a], t1 = (float(n[a]) - g[a]) * inv_d[a];
    if (t0 > t1) std::swap(t0, t1);
    t = std::max(t, t0);
    t_exit = std::min(t_exit, t1);
  }
  if (t > t_exit) return miss;

  int c[3];
  for (int a = 0; a < 3; ++a) c[a] = std::clamp(int(std::floor(g[a] + t * direction[a])), 0, n[a] - 1);
  const auto boundary_t = [&](int a, int cell) {  // where the ray leaves `cell` along axis a
    return step[a] == 0 ? kInf : (float(cell + (step[a] > 0)) - g[a]) * inv_d[a];
  };
  float t_next[3] = {boundary_t(0, c[0]), boundary_t(1, c[1]), boundary_t(2, c[2])};
  const float t_delta[3] = {std::abs(inv_d[0]), std::abs(inv_d[1]), std::abs(inv_d[2])};
  const int64_t stride_y = n.x(), stride_z = int64_t(n.x()) * n.y();

  while (true) {
    if (!brickOccupied(c[0] >> 2, c[1] >> 2, c[2] >> 2)) {
      // Jump to where the ray leaves this empty 4x4x4 brick.
      int axis = 0;
      float t_leave = kInf;
      for (int a = 0; a < 3; ++a) {
        if (step[a] == 0) continue;
        const int edge = step[a] > 0 ? ((c[a] >> 2) + 1) * 4 : (c[a] >> 2) * 4;
        const float ta = (float(edge) - g[a]) * inv_d[a];
        if (ta < t_leave) t_leave = ta, axis = a;
      }
      t = std::max(t, t_leave);
      if (t > t_max) return miss;
      for (int a = 0; a < 3; ++a) {
        if (a == axis) {
          c[a] = step[a] > 0 ? ((c[a] >> 2) + 1) * 4 : (c[a] >> 2) * 4 - 1;
        } else {
          // Stay inside the brick we are leaving on the other axes (guards against rounding).
          const int lo = (c[a] >> 2) * 4;
          c[a] = std::clamp(int(std::floor(g[a] + t * direction[a])), lo, lo + 3);
        }
        if (c[a] < 0 || c[a] >= n[a]) return miss;
        t_next[a] = boundary_t(a, c[a]);
      }
      continue;
    }
    const int64_t i = c[0] + stride_y * c[1] + stride_z * c[2];
    if ((bits_[size_t(i >> 6)] >> (i & 63)) & 1u) {
      return RayHit{std::min(t * float(geometry_.resolution), max_range), true, Eigen::Vector3i(c[0], c[1], c[2])};
    }
    const int axis = t_next[0] < t_next[1] ? (t_next[0] < t_next[2] ? 0 : 2) : (t_next[1] < t_next[2] ? 1 : 2);
    t = std::max(t, t_next[axis]);
    if (t > t_max) return miss;
    c[axis] += step[axis];
    if (c[axis] < 0 || c[axis] >= n[axis]) return miss;
    t_next[axis] += t_delta[axis];
  }
}

}  // namespace hmcl::map
