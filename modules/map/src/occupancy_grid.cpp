#include "hmcl/map/occupancy_grid.hpp"

#include <algorithm>
#include <limits>

namespace hmcl::map {
namespace {
constexpr int kBrickShift = 2;  // bricks of 4x4x4 cells
constexpr int kBrick = 1 << kBrickShift;

// Two-pass chamfer transform over the 26-neighbourhood of a grid of n cells: exact chessboard
// distances to the cells that are 0 (others start at 255), capped at 255.
// With `in_layers`, distances are measured within each z layer only (8-neighbourhood).
void chessboardTransform(std::vector<uint8_t>& d, const Eigen::Vector3i& n, bool in_layers = false) {
  const auto index = [&](int x, int y, int z) { return size_t(x + int64_t(n.x()) * (y + int64_t(n.y()) * z)); };
  for (int pass = 0; pass < 2; ++pass) {
    const int dir = pass == 0 ? 1 : -1;
    for (int z = pass == 0 ? 0 : n.z() - 1; z >= 0 && z < n.z(); z += dir)
      for (int y = pass == 0 ? 0 : n.y() - 1; y >= 0 && y < n.y(); y += dir)
        for (int x = pass == 0 ? 0 : n.x() - 1; x >= 0 && x < n.x(); x += dir) {
          uint8_t& v = d[index(x, y, z)];
          if (v == 0) continue;
          for (int dz = in_layers ? 0 : -1; dz <= 0; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                if (dz == 0 && (dy > 0 || (dy == 0 && dx >= 0))) continue;  // only already visited neighbours
                const int qx = x + dir * dx, qy = y + dir * dy, qz = z + dir * dz;
                if (qx < 0 || qy < 0 || qz < 0 || qx >= n.x() || qy >= n.y() || qz >= n.z()) continue;
                const int candidate = d[index(qx, qy, qz)] + 1;
                if (candidate < v) v = uint8_t(candidate);
              }
        }
  }
}

// floor() without the libm call (x86-64 baseline has no SSE4.1 round instruction).
inline int fastFloor(float x) {
  const int i = int(x);
  return i - (x < float(i));
}

// A ray in grid units (1 = one cell, origin at the grid's minimum corner), clipped to the grid:
// the state both 3D-DDA casters start from.
struct DdaRay {
  Eigen::Vector3f g;  // origin
  int step[3];
  float inv_d[3];
  float t, t_max;     // current and last ray parameter
  int c[3];           // current cell
  float t_next[3];    // where the ray leaves c along each axis
  float t_delta[3];   // parameter per cell along each axis
  float boundary(int a, int cell) const {  // where the ray leaves `cell` along axis a
    return step[a] == 0 ? std::numeric_limits<float>::infinity() : (float(cell + (step[a] > 0)) - g[a]) * inv_d[a];
  }
};

// False when the ray is not finite or misses the grid within max_range.
inline bool startRay(const GridGeometry& geometry, const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                     float max_range, DdaRay& r) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  if (!origin.allFinite() || !direction.allFinite()) return false;
  const float inv_res = float(1.0 / geometry.resolution);
  const Eigen::Vector3i& n = geometry.size;
  r.g = origin * inv_res - geometry.min_key.cast<float>();
  r.t_max = max_range * inv_res;
  for (int a = 0; a < 3; ++a) {
    r.step[a] = direction[a] > 0 ? 1 : (direction[a] < 0 ? -1 : 0);
    r.inv_d[a] = direction[a] != 0 ? 1.0f / direction[a] : kInf;
  }
  // Clip the ray to the grid box (slab method).
  r.t = 0;
  float t_exit = r.t_max;
  for (int a = 0; a < 3; ++a) {
    if (r.step[a] == 0) {
      if (r.g[a] < 0 || r.g[a] >= float(n[a])) return false;
      continue;
    }
    float t0 = (0 - r.g[a]) * r.inv_d[a], t1 = (float(n[a]) - r.g[a]) * r.inv_d[a];
    if (t0 > t1) std::swap(t0, t1);
    r.t = std::max(r.t, t0);
    t_exit = std::min(t_exit, t1);
  }
  if (r.t > t_exit) return false;
  for (int a = 0; a < 3; ++a) {
    r.c[a] = std::clamp(fastFloor(r.g[a] + r.t * direction[a]), 0, n[a] - 1);
    r.t_next[a] = r.boundary(a, r.c[a]);
    r.t_delta[a] = std::abs(r.inv_d[a]);
  }
  return true;
}
}  // namespace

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

OccupancyGrid::OccupancyGrid(const OccupancyMap& map, int margin_cells, int64_t cell_distance_max_cells)
    : geometry_(GridGeometry::around(map, margin_cells)) {
  const Eigen::Vector3i& n = geometry_.size;
  bits_.assign(size_t((geometry_.numCells() + 63) / 64), 0);
  brick_size_ = (n.array() + kBrick - 1) / kBrick;
  const Eigen::Vector3i& nb = brick_size_;
  brick_distance_.assign(size_t(int64_t(nb.x()) * nb.y() * nb.z()), 255);
  const bool per_cell = geometry_.numCells() <= cell_distance_max_cells;
  if (per_cell) cell_distance_.assign(size_t(geometry_.numCells()), 255);
  for (const auto& p : map.occupiedPoints()) {
    const Eigen::Vector3i c = geometry_.cellOf(p);
    const int64_t i = geometry_.index(c);
    bits_[size_t(i >> 6)] |= uint64_t(1) << (i & 63);
    const Eigen::Vector3i b = c / kBrick;
    brick_distance_[size_t(b.x() + int64_t(nb.x()) * (b.y() + int64_t(nb.y()) * b.z()))] = 0;
    if (per_cell) cell_distance_[size_t(i)] = 0;
  }
  chessboardTransform(brick_distance_, nb);
  if (per_cell) {
    std::vector<uint8_t> layer = cell_distance_;
    chessboardTransform(cell_distance_, n);
    chessboardTransform(layer, n, true);
    // One byte per cell: 3D distance low, layer distance high nibble, both capped at 15; stored
    // brick by brick, so the 4x4x4 cells around a ray's position share one 64-byte cache line.
    std::vector<uint8_t> packed(size_t(int64_t(nb.x()) * nb.y() * nb.z()) * 64, 0x11);  // padding: "1 away"
    for (int z = 0; z < n.z(); ++z)
      for (int y = 0; y < n.y(); ++y)
        for (int x = 0; x < n.x(); ++x) {
          const size_t i = size_t(geometry_.index(Eigen::Vector3i(x, y, z)));
          packed[brickedIndex(x, y, z)] =
              uint8_t(std::min<int>(cell_distance_[i], 15) | (std::min<int>(layer[i], 15) << 4));
        }
    cell_distance_.swap(packed);
  }
}

RayHit OccupancyGrid::castRay(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float max_range) const {
  if (!cell_distance_.empty()) return castRayCells(origin, direction, max_range);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const Eigen::Vector3i& n = geometry_.size;
  const RayHit miss{max_range, false, Eigen::Vector3i::Zero()};
  DdaRay ray;
  if (!startRay(geometry_, origin, direction, max_range, ray)) return miss;
  const Eigen::Vector3f& g = ray.g;
  const int(&step)[3] = ray.step;
  const float(&inv_d)[3] = ray.inv_d;
  const float t_max = ray.t_max;
  float& t = ray.t;
  int(&c)[3] = ray.c;
  float(&t_next)[3] = ray.t_next;
  const float(&t_delta)[3] = ray.t_delta;
  const auto boundary_t = [&ray](int a, int cell) { return ray.boundary(a, cell); };
  const int64_t stride_y = n.x(), stride_z = int64_t(n.x()) * n.y();
  const int64_t brick_stride_y = brick_size_.x(), brick_stride_z = int64_t(brick_size_.x()) * brick_size_.y();

  while (true) {
    const int b[3] = {c[0] >> kBrickShift, c[1] >> kBrickShift, c[2] >> kBrickShift};
    const int k = brick_distance_[size_t(b[0] + brick_stride_y * b[1] + brick_stride_z * b[2])];
    if (k > 0) {
      // Every brick within k - 1 of this one is empty: leave that cube in one jump.
      int axis = 0;
      float t_leave = kInf;
      for (int a = 0; a < 3; ++a) {
        if (step[a] == 0) continue;
        const int edge = step[a] > 0 ? (b[a] + k) * kBrick : (b[a] - k + 1) * kBrick;
        const float ta = (float(edge) - g[a]) * inv_d[a];
        if (ta < t_leave) t_leave = ta, axis = a;
      }
      t = std::max(t, t_leave);
      if (t > t_max) return miss;
      for (int a = 0; a < 3; ++a) {
        if (a == axis) {
          c[a] = step[a] > 0 ? (b[a] + k) * kBrick : (b[a] - k + 1) * kBrick - 1;
        } else {
          // Stay inside the cube we are leaving on the other axes (guards against rounding).
          const int lo = (b[a] - k + 1) * kBrick, hi = (b[a] + k) * kBrick - 1;
          c[a] = std::clamp(fastFloor(g[a] + t * direction[a]), lo, hi);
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

RayHit OccupancyGrid::castRayCells(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                                   float max_range) const {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const Eigen::Vector3i& n = geometry_.size;
  const RayHit miss{max_range, false, Eigen::Vector3i::Zero()};
  DdaRay ray;
  if (!startRay(geometry_, origin, direction, max_range, ray)) return miss;
  const Eigen::Vector3f& g = ray.g;
  const int(&step)[3] = ray.step;
  const float(&inv_d)[3] = ray.inv_d;
  const float t_max = ray.t_max;
  float& t = ray.t;
  int(&c)[3] = ray.c;
  float(&t_next)[3] = ray.t_next;
  const float(&t_delta)[3] = ray.t_delta;
  const auto boundary_t = [&ray](int a, int cell) { return ray.boundary(a, cell); };

  while (true) {
    const int packed = cell_distance_[brickedIndex(c[0], c[1], c[2])];
    const int k = packed & 15;
    if (k == 0) {
      return RayHit{std::min(t * float(geometry_.resolution), max_range), true, Eigen::Vector3i(c[0], c[1], c[2])};
    }
    const int k_layer = packed >> 4;
    if (k_layer >= 3) {
      // Free: the cube of radius k - 1 around this cell, and the square of radius k_layer - 1 in
      // its z layer. Leave whichever the ray stays in longer, in one jump.
      int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}, axis = 0;
      float t_leave = -kInf;
      // The cube contains the square when k_layer == k.
      for (int region = k >= 3 ? 0 : 1; region < (k_layer > k ? 2 : 1); ++region) {
        const int r = region == 0 ? k - 1 : k_layer - 1;
        const int rz = region == 0 ? r : 0;
        const int rlo[3] = {c[0] - r, c[1] - r, c[2] - rz}, rhi[3] = {c[0] + r, c[1] + r, c[2] + rz};
        int raxis = 0;
        float rt = kInf;
        for (int a = 0; a < 3; ++a) {
          if (step[a] == 0) continue;
          const float ta = (float(step[a] > 0 ? rhi[a] + 1 : rlo[a]) - g[a]) * inv_d[a];
          if (ta < rt) rt = ta, raxis = a;
        }
        if (rt > t_leave) {
          t_leave = rt, axis = raxis;
          for (int a = 0; a < 3; ++a) lo[a] = rlo[a], hi[a] = rhi[a];
        }
      }
      t = std::max(t, t_leave);
      if (t > t_max) return miss;
      int next[3];
      for (int a = 0; a < 3; ++a) {
        if (a == axis) {
          next[a] = step[a] > 0 ? hi[a] + 1 : lo[a] - 1;
        } else {
          next[a] = std::clamp(fastFloor(g[a] + t * direction[a]), lo[a], hi[a]);
        }
        if (next[a] < 0 || next[a] >= n[a]) return miss;
      }
      for (int a = 0; a < 3; ++a) c[a] = next[a], t_next[a] = boundary_t(a, c[a]);
      continue;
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
