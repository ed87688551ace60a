#include "hmcl/map/occupancy_grid.hpp"

#include <immintrin.h>

#include <algorithm>
#include <limits>

namespace hmcl::map {
namespace {
constexpr int kBrickShift = 2;  // bricks of 4x4x4 cells
constexpr int kBrick = 1 << kBrickShift;
constexpr size_t kGatherPadding = 3;  // 32-bit gathers of byte cells read 3 bytes past the last one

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

// The per-cell caster's state for 8 rays, one per lane (structure of arrays). Cells are kept as
// floats (exact below 2^24), directions' inverses are +inf along axes the ray does not move on.
enum LaneField {
  kGx, kGy, kGz,  // origin, grid units
  kDx, kDy, kDz,  // unit direction
  kIx, kIy, kIz,  // 1 / direction
  kT, kTMax,      // current and last ray parameter, grid units
  kCx, kCy, kCz,  // current cell
  kLaneFields
};
struct alignas(32) RayLanes {
  float f[kLaneFields][8];
  int steps[8];    // iterations so far (a guard against rounding loops)
  int64_t ray[8];  // index of the lane's ray, -1 when idle
};
// Start states of 8 consecutive rays; valid[j] == 0: ray j misses the grid (or is not finite).
struct alignas(32) RayStarts {
  float f[kLaneFields][8];
  int valid[8];
};

struct PacketGrid {
  const uint8_t* cells;  // bricked per-cell distances (low nibble 3D, high nibble z layer)
  int bricks_x, bricks_xy;
  float nx, ny, nz;
  float inv_resolution, min_key[3];
  int max_steps;
  float resolution, max_range;
};

// startRay for the first min(8, count) rays; lanes past `count` get a ray along +x from (0, 0, 0).
__attribute__((target("avx2,fma"))) void startRays(const PacketGrid& grid, const Eigen::Vector3f* origins,
                                                   const Eigen::Vector3f* directions, size_t count, RayStarts& s) {
  alignas(32) float o[3][8], d[3][8];
  for (int j = 0; j < 8; ++j)
    for (int a = 0; a < 3; ++a) {
      o[a][j] = size_t(j) < count ? origins[j][a] : 0.f;
      d[a][j] = size_t(j) < count ? directions[j][a] : float(a == 0);
    }
  const __m256 zero = _mm256_setzero_ps(), inf = _mm256_set1_ps(std::numeric_limits<float>::infinity());
  const __m256 inv_res = _mm256_set1_ps(grid.inv_resolution);
  const float n[3] = {grid.nx, grid.ny, grid.nz};
  __m256 valid = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
  __m256 t = zero, t_exit = _mm256_set1_ps(grid.max_range * grid.inv_resolution);
  __m256 g[3], dir[3];
  for (int a = 0; a < 3; ++a) {
    const __m256 oa = _mm256_load_ps(o[a]);
    dir[a] = _mm256_load_ps(d[a]);
    // x - x is 0 for finite x, NaN for NaN and inf.
    valid = _mm256_and_ps(valid, _mm256_cmp_ps(_mm256_sub_ps(oa, oa), zero, _CMP_EQ_OQ));
    valid = _mm256_and_ps(valid, _mm256_cmp_ps(_mm256_sub_ps(dir[a], dir[a]), zero, _CMP_EQ_OQ));
    g[a] = _mm256_fmsub_ps(oa, inv_res, _mm256_set1_ps(grid.min_key[a]));
    const __m256 still = _mm256_cmp_ps(dir[a], zero, _CMP_EQ_OQ);
    const __m256 inv = _mm256_blendv_ps(_mm256_div_ps(_mm256_set1_ps(1.f), dir[a]), inf, still);
    _mm256_store_ps(s.f[kGx + a], g[a]);
    _mm256_store_ps(s.f[kDx + a], dir[a]);
    _mm256_store_ps(s.f[kIx + a], inv);
    // Clip to the grid box (slab method); a ray not moving along this axis must lie within its slab.
    const __m256 na = _mm256_set1_ps(n[a]);
    const __m256 in_slab = _mm256_and_ps(_mm256_cmp_ps(g[a], zero, _CMP_GE_OQ), _mm256_cmp_ps(g[a], na, _CMP_LT_OQ));
    valid = _mm256_and_ps(valid, _mm256_or_ps(_mm256_cmp_ps(dir[a], zero, _CMP_NEQ_UQ), in_slab));
    const __m256 t0 = _mm256_mul_ps(_mm256_sub_ps(zero, g[a]), inv), t1 = _mm256_mul_ps(_mm256_sub_ps(na, g[a]), inv);
    t = _mm256_blendv_ps(_mm256_max_ps(t, _mm256_min_ps(t0, t1)), t, still);
    t_exit = _mm256_blendv_ps(_mm256_min_ps(t_exit, _mm256_max_ps(t0, t1)), t_exit, still);
  }
  valid = _mm256_and_ps(valid, _mm256_cmp_ps(t, t_exit, _CMP_LE_OQ));
  _mm256_store_ps(s.f[kT], t);
  _mm256_store_ps(s.f[kTMax], _mm256_set1_ps(grid.max_range * grid.inv_resolution));
  for (int a = 0; a < 3; ++a) {
    const __m256 cell = _mm256_floor_ps(_mm256_fmadd_ps(t, dir[a], g[a]));
    _mm256_store_ps(s.f[kCx + a],
                    _mm256_min_ps(_mm256_max_ps(cell, zero), _mm256_set1_ps(n[a] - 1)));  // NaN (invalid) -> 0
  }
  _mm256_store_si256(reinterpret_cast<__m256i*>(s.valid), _mm256_castps_si256(valid));
}

inline void idleLane(RayLanes& l, int lane) {
  for (int f = 0; f < kLaneFields; ++f) l.f[f][lane] = 0;
  l.f[kGx][lane] = l.f[kGy][lane] = l.f[kGz][lane] = 0.5f;
  l.f[kDx][lane] = l.f[kIx][lane] = 1;
  l.f[kIy][lane] = l.f[kIz][lane] = std::numeric_limits<float>::infinity();
  l.steps[lane] = 0;
  l.ray[lane] = -1;
}

// Where the ray leaves the box [c - r, c + r] along one axis, and the cell it enters there.
struct AxisExit {
  __m256 t, cell;
};
__attribute__((target("avx2,fma"))) inline AxisExit axisExit(__m256 c, __m256 r, __m256 g, __m256 inv, __m256 up) {
  const __m256 one = _mm256_set1_ps(1.f);
  // Moving up: the face at c + r + 1, entering cell c + r + 1; down: face c - r, cell c - r - 1.
  const __m256 face = _mm256_blendv_ps(_mm256_sub_ps(c, r), _mm256_add_ps(_mm256_add_ps(c, r), one), up);
  return {_mm256_mul_ps(_mm256_sub_ps(face, g), inv), _mm256_blendv_ps(_mm256_sub_ps(face, one), face, up)};
}

// The cell of the ray at t along one axis, kept inside [c - radius, c + radius]: off the exit axis
// the ray stays inside the region it leaves (guards against rounding).
__attribute__((target("avx2,fma"))) inline __m256 cellInside(__m256 t, __m256 g, __m256 d, __m256 c, __m256 radius) {
  const __m256 cell = _mm256_floor_ps(_mm256_fmadd_ps(t, d, g));
  return _mm256_min_ps(_mm256_max_ps(cell, _mm256_sub_ps(c, radius)), _mm256_add_ps(c, radius));
}

// One step of castRayCells for the 8 rays of a packet with AVX2: leave the empty cube of radius
// k - 1 around the current cell, or the empty square of radius k_layer - 1 in its z layer,
// whichever the ray stays in longer (k = 1: the cell itself, i.e. one DDA step). Returns the
// lanes that hit (bits 0-7) and that missed (bits 8-15); a hit lane keeps its cell and parameter.
__attribute__((target("avx2,fma"))) inline int stepLanes(RayLanes& l, const PacketGrid& grid) {
  const __m256 zero = _mm256_setzero_ps();
  const __m256 n_x = _mm256_set1_ps(grid.nx), n_y = _mm256_set1_ps(grid.ny), n_z = _mm256_set1_ps(grid.nz);
  const __m256i three = _mm256_set1_epi32(3), fifteen = _mm256_set1_epi32(15), byte = _mm256_set1_epi32(0xff);
  const __m256i bricks_x = _mm256_set1_epi32(grid.bricks_x), bricks_xy = _mm256_set1_epi32(grid.bricks_xy);
  const __m256i max_steps = _mm256_set1_epi32(grid.max_steps), one_i = _mm256_set1_epi32(1);
  const __m256 cx = _mm256_load_ps(l.f[kCx]), cy = _mm256_load_ps(l.f[kCy]), cz = _mm256_load_ps(l.f[kCz]);
  const __m256i x = _mm256_cvttps_epi32(cx), y = _mm256_cvttps_epi32(cy), z = _mm256_cvttps_epi32(cz);
  const __m256i brick = _mm256_add_epi32(
      _mm256_srli_epi32(x, 2), _mm256_add_epi32(_mm256_mullo_epi32(_mm256_srli_epi32(y, 2), bricks_x),
                                                _mm256_mullo_epi32(_mm256_srli_epi32(z, 2), bricks_xy)));
  const __m256i local =
      _mm256_or_si256(_mm256_and_si256(x, three), _mm256_or_si256(_mm256_slli_epi32(_mm256_and_si256(y, three), 2),
                                                                  _mm256_slli_epi32(_mm256_and_si256(z, three), 4)));
  const __m256i index = _mm256_or_si256(_mm256_slli_epi32(brick, 6), local);
  const __m256i packed =
      _mm256_and_si256(_mm256_i32gather_epi32(reinterpret_cast<const int*>(grid.cells), index, 1), byte);
  const __m256i k = _mm256_and_si256(packed, fifteen);
  const __m256 hit = _mm256_castsi256_ps(_mm256_cmpeq_epi32(k, _mm256_setzero_si256()));
  const __m256 r = _mm256_cvtepi32_ps(_mm256_sub_epi32(k, one_i));
  const __m256 r_layer = _mm256_cvtepi32_ps(_mm256_sub_epi32(_mm256_srli_epi32(packed, 4), one_i));

  const __m256 gx = _mm256_load_ps(l.f[kGx]), gy = _mm256_load_ps(l.f[kGy]), gz = _mm256_load_ps(l.f[kGz]);
  const __m256 ix = _mm256_load_ps(l.f[kIx]), iy = _mm256_load_ps(l.f[kIy]), iz = _mm256_load_ps(l.f[kIz]);
  const __m256 dx = _mm256_load_ps(l.f[kDx]), dy = _mm256_load_ps(l.f[kDy]), dz = _mm256_load_ps(l.f[kDz]);
  const __m256 up_x = _mm256_cmp_ps(dx, zero, _CMP_GE_OQ), up_y = _mm256_cmp_ps(dy, zero, _CMP_GE_OQ),
               up_z = _mm256_cmp_ps(dz, zero, _CMP_GE_OQ);
  // The cube of radius r and the layer square of radius r_layer (z radius 0).
  const AxisExit cube_x = axisExit(cx, r, gx, ix, up_x), cube_y = axisExit(cy, r, gy, iy, up_y),
                 cube_z = axisExit(cz, r, gz, iz, up_z);
  const AxisExit square_x = axisExit(cx, r_layer, gx, ix, up_x), square_y = axisExit(cy, r_layer, gy, iy, up_y),
                 square_z = axisExit(cz, zero, gz, iz, up_z);
  const __m256 t_cube = _mm256_min_ps(cube_x.t, _mm256_min_ps(cube_y.t, cube_z.t));
  const __m256 t_square = _mm256_min_ps(square_x.t, _mm256_min_ps(square_y.t, square_z.t));
  const __m256 use_square = _mm256_cmp_ps(t_square, t_cube, _CMP_GT_OQ);
  const __m256 leave_x = _mm256_blendv_ps(cube_x.t, square_x.t, use_square);
  const __m256 leave_y = _mm256_blendv_ps(cube_y.t, square_y.t, use_square);
  const __m256 leave_z = _mm256_blendv_ps(cube_z.t, square_z.t, use_square);
  const __m256 t_leave = _mm256_max_ps(t_cube, t_square);
  const __m256 exit_x = _mm256_and_ps(_mm256_cmp_ps(leave_x, leave_y, _CMP_LE_OQ),
                                      _mm256_cmp_ps(leave_x, leave_z, _CMP_LE_OQ));
  const __m256 exit_y = _mm256_andnot_ps(exit_x, _mm256_cmp_ps(leave_y, leave_z, _CMP_LE_OQ));
  const __m256 exit_z = _mm256_andnot_ps(_mm256_or_ps(exit_x, exit_y), _mm256_castsi256_ps(_mm256_set1_epi32(-1)));
  const __m256 radius_xy = _mm256_blendv_ps(r, r_layer, use_square);
  const __m256 radius_z = _mm256_andnot_ps(use_square, r);
  const __m256 t_old = _mm256_load_ps(l.f[kT]);
  const __m256 t = _mm256_max_ps(t_old, t_leave);
  const __m256 next_x = _mm256_blendv_ps(cellInside(t, gx, dx, cx, radius_xy),
                                         _mm256_blendv_ps(cube_x.cell, square_x.cell, use_square), exit_x);
  const __m256 next_y = _mm256_blendv_ps(cellInside(t, gy, dy, cy, radius_xy),
                                         _mm256_blendv_ps(cube_y.cell, square_y.cell, use_square), exit_y);
  const __m256 next_z = _mm256_blendv_ps(cellInside(t, gz, dz, cz, radius_z),
                                         _mm256_blendv_ps(cube_z.cell, square_z.cell, use_square), exit_z);
  const __m256 outside = _mm256_or_ps(
      _mm256_or_ps(_mm256_or_ps(_mm256_cmp_ps(next_x, zero, _CMP_LT_OQ), _mm256_cmp_ps(next_x, n_x, _CMP_GE_OQ)),
                   _mm256_or_ps(_mm256_cmp_ps(next_y, zero, _CMP_LT_OQ), _mm256_cmp_ps(next_y, n_y, _CMP_GE_OQ))),
      _mm256_or_ps(_mm256_or_ps(_mm256_cmp_ps(next_z, zero, _CMP_LT_OQ), _mm256_cmp_ps(next_z, n_z, _CMP_GE_OQ)),
                   _mm256_cmp_ps(t, _mm256_load_ps(l.f[kTMax]), _CMP_GT_OQ)));
  const __m256i steps = _mm256_add_epi32(_mm256_load_si256(reinterpret_cast<const __m256i*>(l.steps)), one_i);
  const __m256 stuck = _mm256_castsi256_ps(_mm256_cmpgt_epi32(steps, max_steps));
  const __m256 miss = _mm256_andnot_ps(hit, _mm256_or_ps(outside, stuck));
  _mm256_store_si256(reinterpret_cast<__m256i*>(l.steps), steps);
  // A hit lane keeps its cell and parameter: they are the answer.
  _mm256_store_ps(l.f[kT], _mm256_blendv_ps(t, t_old, hit));
  _mm256_store_ps(l.f[kCx], _mm256_blendv_ps(next_x, cx, hit));
  _mm256_store_ps(l.f[kCy], _mm256_blendv_ps(next_y, cy, hit));
  _mm256_store_ps(l.f[kCz], _mm256_blendv_ps(next_z, cz, hit));
  return _mm256_movemask_ps(hit) | (_mm256_movemask_ps(miss) << 8);
}

// Packets stepped in turn: each step is one long dependency chain (cell -> gather -> jump ->
// cell), so independent packets keep the core busy while a chain waits.
constexpr int kPackets = 2;

__attribute__((target("avx2,fma"))) void castRaysAvx2(const PacketGrid& grid, const Eigen::Vector3f* origins,
                                                      const Eigen::Vector3f* directions, size_t count,
                                                      RayHit* hits) {
  RayLanes packets[kPackets];
  RayStarts starts;
  size_t next = 0, starts_begin = 0;
  // Starts the next ray that reaches the grid in a lane (others are answered as misses at once).
  const auto refill = [&](RayLanes& l, int lane) {
    for (; next < count; ++next) {
      if (next % 8 == 0) {
        starts_begin = next;
        startRays(grid, origins + next, directions + next, count - next, starts);
      }
      const size_t j = next - starts_begin;
      if (!starts.valid[j]) {
        hits[next] = RayHit{grid.max_range, false, Eigen::Vector3i::Zero()};
        continue;
      }
      for (int f = 0; f < kLaneFields; ++f) l.f[f][lane] = starts.f[f][j];
      l.steps[lane] = 0;
      l.ray[lane] = int64_t(next++);
      return true;
    }
    idleLane(l, lane);
    return false;
  };
  int active[kPackets] = {};
  for (int p = 0; p < kPackets; ++p)
    for (int lane = 0; lane < 8; ++lane) active[p] |= int(refill(packets[p], lane)) << lane;
  while (true) {
    // All steps first (idle packets too: their lanes are harmless), then the lanes that ended,
    // so that the steps' chains overlap and the branchy part does not sit between them.
    int results[kPackets];
    for (int p = 0; p < kPackets; ++p) results[p] = stepLanes(packets[p], grid);
    int any = 0;
    for (int p = 0; p < kPackets; ++p) {
      RayLanes& l = packets[p];
      const int hit_bits = results[p] & active[p], done = (hit_bits | (results[p] >> 8)) & active[p];
      for (int lanes = done; lanes;) {
        const int lane = __builtin_ctz(unsigned(lanes));
        lanes &= lanes - 1;
        RayHit& out = hits[size_t(l.ray[lane])];
        if ((hit_bits >> lane) & 1) {
          out = RayHit{std::min(l.f[kT][lane] * grid.resolution, grid.max_range), true,
                       Eigen::Vector3i(int(l.f[kCx][lane]), int(l.f[kCy][lane]), int(l.f[kCz][lane]))};
        } else {
          out = RayHit{grid.max_range, false, Eigen::Vector3i::Zero()};
        }
        if (!refill(l, lane)) active[p] &= ~(1 << lane);
      }
      any |= active[p];
    }
    if (!any) return;
  }
}

const bool kHaveAvx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");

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
    packed.resize(packed.size() + kGatherPadding, 0x11);
    cell_distance_.swap(packed);
  }
}

bool OccupancyGrid::emptyAround(const Eigen::Vector3i& c, int radius) const {
  if (!geometry_.contains(c)) return false;
  if (!cell_distance_.empty()) return radius < 15 && (cell_distance_[brickedIndex(c.x(), c.y(), c.z())] & 15) > radius;
  // Every brick within k - 1 of c's brick is empty: so is every cell within 4 (k - 1) of c.
  const Eigen::Vector3i b = c / kBrick;
  const int k = brick_distance_[size_t(b.x() + int64_t(brick_size_.x()) * (b.y() + int64_t(brick_size_.y()) * b.z()))];
  return k > 0 && radius <= kBrick * (k - 1);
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

void OccupancyGrid::castRaysOneByOne(const Eigen::Vector3f* origins, const Eigen::Vector3f* directions, size_t count,
                                     float max_range, RayHit* hits) const {
  for (size_t i = 0; i < count; ++i) hits[i] = castRay(origins[i], directions[i], max_range);
}

void OccupancyGrid::castRays(const Eigen::Vector3f* origins, const Eigen::Vector3f* directions, size_t count,
                             float max_range, RayHit* hits) const {
  // 32-bit gather indices: per-cell distances (grids below 2^28 cells by default) must fit.
  if (!kHaveAvx2 || cell_distance_.empty() || cell_distance_.size() >= (size_t(1) << 31) || count < 8) {
    castRaysOneByOne(origins, directions, count, max_range, hits);
    return;
  }
  const Eigen::Vector3i& n = geometry_.size;
  PacketGrid grid;
  grid.cells = cell_distance_.data();
  grid.bricks_x = brick_size_.x(), grid.bricks_xy = brick_size_.x() * brick_size_.y();
  grid.nx = float(n.x()), grid.ny = float(n.y()), grid.nz = float(n.z());
  grid.max_steps = 4 * (n.x() + n.y() + n.z()) + 16;
  grid.inv_resolution = float(1.0 / geometry_.resolution);
  for (int a = 0; a < 3; ++a) grid.min_key[a] = float(geometry_.min_key[a]);
  grid.resolution = float(geometry_.resolution), grid.max_range = max_range;
  castRaysAvx2(grid, origins, directions, count, hits);
}

}  // namespace hmcl::map
