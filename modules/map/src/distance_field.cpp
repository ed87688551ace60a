#include "hmcl/map/distance_field.hpp"

#include "hmcl/core/diagnostics.hpp"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <immintrin.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

namespace hmcl::map {

struct NearestPoints::Tree {
  pcl::KdTreeFLANN<pcl::PointXYZ> flann;
  pcl::PointCloud<pcl::PointXYZ>::ConstPtr cloud;
};

NearestPoints::NearestPoints(const std::vector<Eigen::Vector3f>& points) : tree_(std::make_unique<Tree>()) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points.size());
  for (const auto& p : points)
    if (p.allFinite()) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  if (cloud->empty()) throw MapError("nearest-point search over an empty point set");
  tree_->flann.setInputCloud(cloud);
  tree_->cloud = cloud;
}

NearestPoints::~NearestPoints() = default;

float NearestPoints::distance(const Eigen::Vector3f& p, float radius) const {
  pcl::Indices index(1);
  std::vector<float> sq(1);
  const pcl::PointXYZ q(p.x(), p.y(), p.z());
  // max_nn = 1 within a radius: FLANN keeps the nearest inside the ball and prunes with it.
  const int found = std::isfinite(radius) ? tree_->flann.radiusSearch(q, double(radius), index, sq, 1)
                                          : tree_->flann.nearestKSearch(q, 1, index, sq);
  return found < 1 ? std::numeric_limits<float>::infinity() : std::sqrt(sq[0]);
}

void NearestPoints::within(const Eigen::Vector3f& p, float radius, std::vector<Eigen::Vector3f>& points,
                           std::vector<float>& distances) const {
  thread_local pcl::Indices index;
  tree_->flann.radiusSearch(pcl::PointXYZ(p.x(), p.y(), p.z()), double(radius), index, distances);  // sorted
  points.resize(index.size());
  for (size_t i = 0; i < index.size(); ++i) {
    const pcl::PointXYZ& q = (*tree_->cloud)[size_t(index[i])];
    points[i] = Eigen::Vector3f(q.x, q.y, q.z);
    distances[i] = std::sqrt(distances[i]);
  }
}

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kBlockCells = DistanceField::kBlock * DistanceField::kBlock * DistanceField::kBlock;
constexpr size_t kGatherPadding = 3;  // 32-bit gathers of byte cells read 3 bytes past the last one

// The pose as an affine map from sensor-frame points to continuous grid coordinates.
struct GridAffine {
  float a[9], b[3];
  float n[3];
};

// AVX2 + FMA version of the likelihood-field inner loop for 8 points at a time: transform,
// bounds check, cell index, byte gather of the code, float gather from the table.
__attribute__((target("avx2,fma"))) double sumTableAvx2(const GridAffine& q, bool dense, const uint8_t* cells,
                                                        const uint32_t* blocks, uint32_t sx, uint32_t sxy, uint32_t bx,
                                                        uint32_t bxy, uint32_t outside, const float* table,
                                                        const float* xs, const float* ys, const float* zs,
                                                        const float* weights, size_t n) {
  const __m256 a00 = _mm256_set1_ps(q.a[0]), a01 = _mm256_set1_ps(q.a[1]), a02 = _mm256_set1_ps(q.a[2]);
  const __m256 a10 = _mm256_set1_ps(q.a[3]), a11 = _mm256_set1_ps(q.a[4]), a12 = _mm256_set1_ps(q.a[5]);
  const __m256 a20 = _mm256_set1_ps(q.a[6]), a21 = _mm256_set1_ps(q.a[7]), a22 = _mm256_set1_ps(q.a[8]);
  const __m256 b0 = _mm256_set1_ps(q.b[0]), b1 = _mm256_set1_ps(q.b[1]), b2 = _mm256_set1_ps(q.b[2]);
  const __m256 n0 = _mm256_set1_ps(q.n[0]), n1 = _mm256_set1_ps(q.n[1]), n2 = _mm256_set1_ps(q.n[2]);
  const __m256 zero = _mm256_setzero_ps();
  const __m256i vsx = _mm256_set1_epi32(int(sx)), vsxy = _mm256_set1_epi32(int(sxy));
  const __m256i vbx = _mm256_set1_epi32(int(bx)), vbxy = _mm256_set1_epi32(int(bxy));
  const __m256i voutside = _mm256_set1_epi32(int(outside)), byte = _mm256_set1_epi32(0xff);
  const __m256i seven = _mm256_set1_epi32(7);
  __m256 acc = _mm256_setzero_ps();
  size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    const __m256 x = _mm256_loadu_ps(xs + k), y = _mm256_loadu_ps(ys + k), z = _mm256_loadu_ps(zs + k);
    const __m256 gx = _mm256_fmadd_ps(a00, x, _mm256_fmadd_ps(a01, y, _mm256_fmadd_ps(a02, z, b0)));
    const __m256 gy = _mm256_fmadd_ps(a10, x, _mm256_fmadd_ps(a11, y, _mm256_fmadd_ps(a12, z, b1)));
    const __m256 gz = _mm256_fmadd_ps(a20, x, _mm256_fmadd_ps(a21, y, _mm256_fmadd_ps(a22, z, b2)));
    // Ordered compares: NaN coordinates count as outside.
    const __m256 inside = _mm256_and_ps(
        _mm256_and_ps(_mm256_and_ps(_mm256_cmp_ps(gx, zero, _CMP_GE_OQ), _mm256_cmp_ps(gy, zero, _CMP_GE_OQ)),
                      _mm256_and_ps(_mm256_cmp_ps(gz, zero, _CMP_GE_OQ), _mm256_cmp_ps(gx, n0, _CMP_LT_OQ))),
        _mm256_and_ps(_mm256_cmp_ps(gy, n1, _CMP_LT_OQ), _mm256_cmp_ps(gz, n2, _CMP_LT_OQ)));
    const __m256i mask = _mm256_castps_si256(inside);
    const __m256i ix = _mm256_and_si256(_mm256_cvttps_epi32(gx), mask);
    const __m256i iy = _mm256_and_si256(_mm256_cvttps_epi32(gy), mask);
    const __m256i iz = _mm256_and_si256(_mm256_cvttps_epi32(gz), mask);
    __m256i address;
    if (dense) {
      const __m256i index =
          _mm256_add_epi32(ix, _mm256_add_epi32(_mm256_mullo_epi32(iy, vsx), _mm256_mullo_epi32(iz, vsxy)));
      address = _mm256_blendv_epi8(voutside, index, mask);
    } else {
      const __m256i block = _mm256_add_epi32(_mm256_srli_epi32(ix, 3),
                                             _mm256_add_epi32(_mm256_mullo_epi32(_mm256_srli_epi32(iy, 3), vbx),
                                                              _mm256_mullo_epi32(_mm256_srli_epi32(iz, 3), vbxy)));
      const __m256i id =
          _mm256_i32gather_epi32(reinterpret_cast<const int*>(blocks), _mm256_blendv_epi8(voutside, block, mask), 4);
      const __m256i local = _mm256_add_epi32(_mm256_and_si256(ix, seven),
                                             _mm256_add_epi32(_mm256_slli_epi32(_mm256_and_si256(iy, seven), 3),
                                                              _mm256_slli_epi32(_mm256_and_si256(iz, seven), 6)));
      address = _mm256_add_epi32(_mm256_slli_epi32(id, 9), local);
    }
    const __m256i codes =
        _mm256_and_si256(_mm256_i32gather_epi32(reinterpret_cast<const int*>(cells), address, 1), byte);
    const __m256 values = _mm256_i32gather_ps(table, codes, 4);
    acc = weights ? _mm256_fmadd_ps(values, _mm256_loadu_ps(weights + k), acc) : _mm256_add_ps(acc, values);
  }
  alignas(32) float lanes[8];
  _mm256_store_ps(lanes, acc);
  double sum = 0;
  for (float v : lanes) sum += v;
  for (; k < n; ++k) {  // tail
    const float gx = q.a[0] * xs[k] + q.a[1] * ys[k] + q.a[2] * zs[k] + q.b[0];
    const float gy = q.a[3] * xs[k] + q.a[4] * ys[k] + q.a[5] * zs[k] + q.b[1];
    const float gz = q.a[6] * xs[k] + q.a[7] * ys[k] + q.a[8] * zs[k] + q.b[2];
    const bool in = gx >= 0 && gy >= 0 && gz >= 0 && gx < q.n[0] && gy < q.n[1] && gz < q.n[2];
    const uint32_t ix = in ? uint32_t(gx) : 0, iy = in ? uint32_t(gy) : 0, iz = in ? uint32_t(gz) : 0;
    uint8_t code;
    if (dense) {
      code = cells[in ? ix + sx * iy + sxy * iz : outside];
    } else {
      const uint32_t id = blocks[in ? (ix >> 3) + bx * (iy >> 3) + bxy * (iz >> 3) : outside];
      code = cells[size_t(id) * kBlockCells + (ix & 7) + 8 * (iy & 7) + 64 * (iz & 7)];
    }
    sum += weights ? double(weights[k]) * table[code] : double(table[code]);
  }
  return sum;
}

const bool kHaveAvx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");

// 1D squared distance transform of f along a strided line (Felzenszwalb & Huttenlocher 2012):
// d[q] = min_p (q - p)^2 + f[p]. Samples with f = inf are not parabola candidates.
void distanceTransform1d(float* line, int n, int64_t stride, std::vector<float>& f, std::vector<float>& z,
                         std::vector<int>& v) {
  for (int q = 0; q < n; ++q) f[size_t(q)] = line[q * stride];
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[size_t(q)] == kInf) continue;
    const float fq = f[size_t(q)] + float(q) * float(q);
    if (k < 0) {
      k = 0, v[0] = q, z[0] = -kInf, z[1] = kInf;
      continue;
    }
    float s;
    while (true) {  // z[0] = -inf ends the loop at k = 0
      const int p = v[size_t(k)];
      s = (fq - (f[size_t(p)] + float(p) * float(p))) / float(2 * (q - p));
      if (s > z[size_t(k)]) break;
      --k;
    }
    ++k;
    v[size_t(k)] = q, z[size_t(k)] = s, z[size_t(k) + 1] = kInf;
  }
  if (k < 0) return;  // no finite sample: the line stays inf
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[size_t(j) + 1] < float(q)) ++j;
    const int p = v[size_t(j)];
    line[q * stride] = float(q - p) * float(q - p) + f[size_t(p)];
  }
}

}  // namespace

DistanceField::DistanceField(const OccupancyMap& map, const DistanceFieldOptions& options)
    : max_distance_(options.max_distance), quantum_(float(options.max_distance / 254.0)) {
  if (!(options.max_distance > 0)) throw MapError(map.source() + ": distance field max_distance must be > 0");
  const auto start = std::chrono::steady_clock::now();
  method_ = options.method != DistanceFieldMethod::Auto ? options.method
            : map.isPointCloud()                        ? DistanceFieldMethod::KdTree
                                                        : DistanceFieldMethod::Edt;
  // The EDT sees only occupied cells: on a point-cloud map it measures to their centres.
  to_cell_centres_ = !map.isPointCloud() || method_ == DistanceFieldMethod::Edt;
  build(map, options);
  build_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

DistanceField::~DistanceField() = default;

void DistanceField::build(const OccupancyMap& map, const DistanceFieldOptions& options) {
  const double res = map.resolution();
  const int margin = int(std::ceil(max_distance_ / res)) + 1;
  const OccupancyGrid occupancy(map, margin, 0);  // occupancy bits only, no ray-casting acceleration
  geometry_ = occupancy.geometry();
  geometry_.size = ((geometry_.size.array() + kBlock - 1) / kBlock) * kBlock;  // whole blocks
  const Eigen::Vector3i n = geometry_.size;
  // 32-bit cell indices in the inner loops: dense grids stay below 2^31 cells.
  dense_ = geometry_.numCells() <= std::min<int64_t>(options.dense_max_bytes, (int64_t(1) << 31) - 1);

  // Storage: dense array, or the blocks within max_distance of an occupied cell.
  if (dense_) {
    cells_.assign(size_t(geometry_.numCells()) + 1 + kGatherPadding, kFar);
    outside_index_ = uint32_t(geometry_.numCells());
  }
  block_size_ = (n / kBlock).cast<int64_t>();
  const int64_t num_blocks = block_size_.prod();
  // Blocks within reach of an occupied cell: the only ones the KD-tree is asked about, and the
  // only ones a sparse field stores.
  std::vector<uint8_t> near;
  if (!dense_ || method_ == DistanceFieldMethod::KdTree) near = nearBlocks(map, margin);
  if (!dense_) {
    block_table_.assign(size_t(num_blocks) + 1, 0);
    uint32_t next_id = 1;
    for (size_t i = 0; i < near.size(); ++i)
      if (near[i]) block_table_[i] = next_id++;
    pool_.assign(size_t(next_id) * kBlockCells + kGatherPadding, kFar);
    outside_index_ = uint32_t(num_blocks);
  }
  const auto cell_ref = [&](int x, int y, int z) -> uint8_t& {
    if (dense_) return cells_[size_t(geometry_.index(Eigen::Vector3i(x, y, z)))];
    const int64_t b = x / kBlock + block_size_.x() * (y / kBlock + block_size_.y() * int64_t(z / kBlock));
    const int local = x % kBlock + kBlock * (y % kBlock + kBlock * (z % kBlock));
    return pool_[size_t(block_table_[size_t(b)]) * kBlockCells + size_t(local)];
  };
  const int threads = options.threads > 0 ? options.threads : int(std::thread::hardware_concurrency());

  if (method_ == DistanceFieldMethod::KdTree) {
    const NearestPoints nearest(map.surfacePoints());
    std::vector<int64_t> blocks;
    for (int64_t b = 0; b < num_blocks; ++b)
      if (near[size_t(b)]) blocks.push_back(b);
    std::unique_ptr<Progress> progress;
    if (options.show_progress) progress = std::make_unique<Progress>("distance field (KD-tree)", int64_t(blocks.size()));
    std::atomic<int64_t> blocks_done{0};
    constexpr int kSub = 4;
    // Every cell centre of a sub-block lies within `reach` of the sub-block's centre m. The
    // nearest point p* of a cell c is then within |p* - m| <= d(m) + 2 reach, and, when c is in
    // the band, within max_distance + reach: candidates are the points inside the smaller ball.
    const float reach = float(0.5 * (kSub - 1) * res * std::sqrt(3.0)) * 1.0001f;
    const float max_d = float(max_distance_);
#pragma omp parallel for schedule(dynamic, 4) num_threads(std::max(1, threads))
    for (int64_t i = 0; i < int64_t(blocks.size()); ++i) {
      thread_local std::vector<Eigen::Vector3f> candidates;
      thread_local std::vector<float> candidate_distance;
      const int64_t b = blocks[size_t(i)];
      const Eigen::Vector3i first(int(b % block_size_.x()) * kBlock, int((b / block_size_.x()) % block_size_.y()) * kBlock,
                                  int(b / (block_size_.x() * block_size_.y())) * kBlock);
      for (int sz = 0; sz < kBlock; sz += kSub)
        for (int sy = 0; sy < kBlock; sy += kSub)
          for (int sx = 0; sx < kBlock; sx += kSub) {
            const Eigen::Vector3i corner = first + Eigen::Vector3i(sx, sy, sz);
            const Eigen::Vector3f middle =
                0.5f * (geometry_.centre(corner) + geometry_.centre(corner + Eigen::Vector3i::Constant(kSub - 1)));
            const float d_middle = nearest.distance(middle);
            if (d_middle - reach > max_d) continue;  // every cell beyond the band: stays kFar
            nearest.within(middle, std::min(d_middle + 2 * reach, max_d + reach), candidates, candidate_distance);
            for (int z = corner.z(); z < corner.z() + kSub; ++z)
              for (int y = corner.y(); y < corner.y() + kSub; ++y)
                for (int x = corner.x(); x < corner.x() + kSub; ++x) {
                  const Eigen::Vector3f c = geometry_.centre(Eigen::Vector3i(x, y, z));
                  const float offset = (c - middle).norm();
                  float best2 = std::numeric_limits<float>::infinity();
                  for (size_t k = 0; k < candidates.size(); ++k) {
                    // Nearest first: once |p - m| - |c - m| (a lower bound of |p - c|) passes the best, stop.
                    const float lower = candidate_distance[k] - offset - 1e-6f;
                    if (lower > 0 && lower * lower > best2) break;
                    best2 = std::min(best2, (candidates[k] - c).squaredNorm());
                  }
                  cell_ref(x, y, z) = quantize(std::sqrt(best2));
                }
          }
      const int64_t done = ++blocks_done;
      if (progress && omp_get_thread_num() == 0) progress->update(double(done));
    }
    if (progress) progress->finish();
    return;
  }

  // Exact EDT per x-y tile with a halo of `margin` cells: every occupied cell within
  // max_distance of a tile cell lies inside the tile plus halo.
  const int tile = 256;
  const int tiles_x = (n.x() + tile - 1) / tile, tiles_y = (n.y() + tile - 1) / tile;
  const int num_tiles = tiles_x * tiles_y;
  const float max_d2 = float(std::pow(max_distance_ / res, 2));
  const float inv_quantum_cells = float(res / quantum_);
  std::atomic<int> next_tile{0};
  std::mutex progress_mutex;
  int tiles_done = 0;
  std::unique_ptr<Progress> progress;
  if (options.show_progress) progress = std::make_unique<Progress>("distance field", num_tiles);

  const auto worker = [&] {
    std::vector<float> grid, f, z, scratch_f, scratch_z;
    std::vector<int> v;
    const int longest = std::max({n.x(), n.y(), n.z()}) + 2 * margin + 2;
    f.resize(size_t(longest)), z.resize(size_t(longest) + 1), v.resize(size_t(longest));
    for (int t = next_tile++; t < num_tiles; t = next_tile++) {
      const int tx = t % tiles_x, ty = t / tiles_x;
      const int x0 = tx * tile, y0 = ty * tile;
      const int x1 = std::min(n.x(), x0 + tile), y1 = std::min(n.y(), y0 + tile);
      const int ex0 = std::max(0, x0 - margin), ey0 = std::max(0, y0 - margin);
      const int ex1 = std::min(n.x(), x1 + margin), ey1 = std::min(n.y(), y1 + margin);
      const int lx = ex1 - ex0, ly = ey1 - ey0, lz = n.z();
      grid.assign(size_t(lx) * ly * lz, kInf);
      bool any = false;
      for (int k = 0; k < lz; ++k)
        for (int j = 0; j < ly; ++j)
          for (int i = 0; i < lx; ++i)
            if (occupancy.occupied(Eigen::Vector3i(ex0 + i, ey0 + j, k))) {
              grid[size_t(i + int64_t(lx) * (j + int64_t(ly) * k))] = 0;
              any = true;
            }
      if (any) {
        for (int k = 0; k < lz; ++k)
          for (int j = 0; j < ly; ++j)
            distanceTransform1d(&grid[size_t(int64_t(lx) * (j + int64_t(ly) * k))], lx, 1, f, z, v);
        for (int k = 0; k < lz; ++k)
          for (int i = 0; i < lx; ++i) distanceTransform1d(&grid[size_t(i + int64_t(lx) * ly * k)], ly, lx, f, z, v);
        for (int j = 0; j < ly; ++j)
          for (int i = 0; i < lx; ++i)
            distanceTransform1d(&grid[size_t(i + int64_t(lx) * j)], lz, int64_t(lx) * ly, f, z, v);
        for (int k = 0; k < lz; ++k)
          for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) {
              const float d2 = grid[size_t((x - ex0) + int64_t(lx) * ((y - ey0) + int64_t(ly) * k))];
              if (d2 > max_d2) continue;
              cell_ref(x, y, k) = uint8_t(std::lround(std::sqrt(d2) * inv_quantum_cells));
            }
      }
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress->update(++tiles_done);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < std::max(1, std::min(num_tiles, threads)); ++i) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (progress) progress->finish();
}

uint8_t DistanceField::quantize(double d) const {
  if (!(d <= max_distance_)) return kFar;
  return uint8_t(std::min<long>(254, std::lround(d / double(quantum_))));
}

std::vector<uint8_t> DistanceField::nearBlocks(const OccupancyMap& map, int margin) const {
  std::vector<uint8_t> near(size_t(block_size_.prod()), 0);
  const auto block_index = [&](int64_t x, int64_t y, int64_t z) { return x + block_size_.x() * (y + block_size_.y() * z); };
  for (const auto& p : map.occupiedPoints()) {
    const Eigen::Vector3i c = geometry_.cellOf(p) / kBlock;
    near[size_t(block_index(c.x(), c.y(), c.z()))] = 1;
  }
  // Separable Chebyshev dilation by the block radius that max_distance can reach.
  const int reach = (margin + kBlock - 1) / kBlock;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<uint8_t> next(near.size(), 0);
    for (int64_t z = 0; z < block_size_.z(); ++z)
      for (int64_t y = 0; y < block_size_.y(); ++y)
        for (int64_t x = 0; x < block_size_.x(); ++x) {
          if (!near[size_t(block_index(x, y, z))]) continue;
          Eigen::Matrix<int64_t, 3, 1> b(x, y, z);
          const int64_t lo = std::max<int64_t>(0, b[axis] - reach), hi = std::min(block_size_[axis] - 1, b[axis] + reach);
          for (b[axis] = lo; b[axis] <= hi; ++b[axis]) next[size_t(block_index(b.x(), b.y(), b.z()))] = 1;
        }
    near.swap(next);
  }
  return near;
}

size_t DistanceField::memoryBytes() const { return cells_.size() + block_table_.size() * sizeof(uint32_t) + pool_.size(); }

template <bool kDense>
void DistanceField::sumTableImpl(const float* table, const Eigen::Isometry3f* poses, size_t num_poses, const float* xs,
                                 const float* ys, const float* zs, const float* weights, size_t num_points,
                                 double* out) const {
  constexpr size_t kChunk = 256;
  alignas(64) uint32_t major[kChunk];  // dense: cell index; sparse: block index
  alignas(64) uint32_t minor[kChunk];  // sparse: cell inside the block
  const float inv_res = float(1.0 / geometry_.resolution);
  const Eigen::Vector3f shift = geometry_.min_key.cast<float>();
  const float nx = float(geometry_.size.x()), ny = float(geometry_.size.y()), nz = float(geometry_.size.z());
  const uint32_t sx = uint32_t(geometry_.size.x()), sxy = uint32_t(geometry_.size.x() * geometry_.size.y());
  const uint32_t bx = uint32_t(block_size_.x()), bxy = uint32_t(block_size_.x() * block_size_.y());
  const uint32_t outside = outside_index_;
  const uint8_t* cells = kDense ? cells_.data() : pool_.data();
  const uint32_t* blocks = block_table_.data();
  for (size_t i = 0; i < num_poses; ++i) {
    // Pose in grid units, so the loop below is a plain affine map to cell coordinates.
    const Eigen::Matrix3f a = poses[i].linear() * inv_res;
    const Eigen::Vector3f b = poses[i].translation() * inv_res - shift;
    double sum = 0;
    for (size_t k0 = 0; k0 < num_points; k0 += kChunk) {
      const size_t m = std::min(kChunk, num_points - k0);
      const float *x = xs + k0, *y = ys + k0, *z = zs + k0;
      for (size_t k = 0; k < m; ++k) {  // vectorizes: no gathers here
        const float gx = a(0, 0) * x[k] + a(0, 1) * y[k] + a(0, 2) * z[k] + b.x();
        const float gy = a(1, 0) * x[k] + a(1, 1) * y[k] + a(1, 2) * z[k] + b.y();
        const float gz = a(2, 0) * x[k] + a(2, 1) * y[k] + a(2, 2) * z[k] + b.z();
        const bool inside = gx >= 0 && gy >= 0 && gz >= 0 && gx < nx && gy < ny && gz < nz;
        const uint32_t ix = inside ? uint32_t(gx) : 0, iy = inside ? uint32_t(gy) : 0, iz = inside ? uint32_t(gz) : 0;
        if (kDense) {
          major[k] = inside ? ix + sx * iy + sxy * iz : outside;
        } else {
          major[k] = inside ? (ix >> 3) + bx * (iy >> 3) + bxy * (iz >> 3) : outside;
          minor[k] = (ix & 7) + 8 * (iy & 7) + 64 * (iz & 7);
        }
      }
      const float* w = weights ? weights + k0 : nullptr;
      for (size_t k = 0; k < m; ++k) {
        const float value =
            kDense ? table[cells[major[k]]] : table[cells[size_t(blocks[major[k]]) * kBlockCells + minor[k]]];
        sum += w ? double(w[k]) * value : double(value);
      }
    }
    out[i] = sum;
  }
}

void DistanceField::sumTable(const float* table256, const Eigen::Isometry3f* poses, size_t num_poses, const float* xs,
                             const float* ys, const float* zs, size_t num_points, double* out,
                             const float* weights) const {
  // 32-bit gather addresses: pools past 2 GiB take the portable path.
  if (kHaveAvx2 && (dense_ || pool_.size() < (size_t(1) << 31))) {
    const float inv_res = float(1.0 / geometry_.resolution);
    const Eigen::Vector3f shift = geometry_.min_key.cast<float>();
    GridAffine q;
    q.n[0] = float(geometry_.size.x()), q.n[1] = float(geometry_.size.y()), q.n[2] = float(geometry_.size.z());
    for (size_t i = 0; i < num_poses; ++i) {
      const Eigen::Matrix3f a = poses[i].linear() * inv_res;
      const Eigen::Vector3f b = poses[i].translation() * inv_res - shift;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) q.a[3 * r + c] = a(r, c);
        q.b[r] = b[r];
      }
      out[i] = sumTableAvx2(q, dense_, dense_ ? cells_.data() : pool_.data(), block_table_.data(),
                            uint32_t(geometry_.size.x()), uint32_t(geometry_.size.x() * geometry_.size.y()),
                            uint32_t(block_size_.x()), uint32_t(block_size_.x() * block_size_.y()), outside_index_,
                            table256, xs, ys, zs, weights, num_points);
    }
    return;
  }
  sumTablePortable(table256, poses, num_poses, xs, ys, zs, num_points, out, weights);
}

void DistanceField::sumTablePortable(const float* table256, const Eigen::Isometry3f* poses, size_t num_poses,
                                     const float* xs, const float* ys, const float* zs, size_t num_points,
                                     double* out, const float* weights) const {
  if (dense_) {
    sumTableImpl<true>(table256, poses, num_poses, xs, ys, zs, weights, num_points, out);
  } else {
    sumTableImpl<false>(table256, poses, num_poses, xs, ys, zs, weights, num_points, out);
  }
}

}  // namespace hmcl::map
