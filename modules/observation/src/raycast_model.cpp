#include "hmcl/observation/raycast_model.hpp"

#include <Eigen/Cholesky>
#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace hmcl::observation {
namespace {
constexpr size_t kRaysPerChunk = 1024;
// The 8-wide mixture needs every beam's likelihood floor (z_rand / max_range, or z_max for a
// max-range reading) to be a normal float: then p never underflows and float logs are exact to ~1e-7.
constexpr float kMinFloor = 1e-30f;

// The mixture's per-beam constants of one scan in float, padded to a multiple of 8 beams:
// p = hit_scale e^(-((z - z*) / sigma)^2 / 2) + floor + [z <= z*, z* > 0] short_numerator / (1 - e^(-lambda z*)).
// Padding beams have p = 1 (log 0): z far away, floor 1, no short part.
struct ScanTerms {
  size_t padded = 0;
  std::vector<float> z, floor, short_numerator;
  std::vector<float> weight;  // of the beam's log-likelihood (Beams::weights); 0 for padding
  float hit_scale = 0, inv_sigma = 0, lambda = 0;
  float min_floor = 0;  // over the real beams
};

ScanTerms scanTerms(const RaycastParams& q, const Beams& beams) {
  ScanTerms s;
  const size_t n = beams.size();
  s.padded = (n + 7) / 8 * 8;
  s.z.assign(s.padded, 1e30f), s.floor.assign(s.padded, 1.f), s.short_numerator.assign(s.padded, 0.f);
  s.weight.assign(s.padded, 0.f);
  s.hit_scale = float(q.z_hit / (std::sqrt(2 * M_PI) * q.sigma_hit));
  s.inv_sigma = float(1 / q.sigma_hit), s.lambda = float(q.lambda_short);
  s.min_floor = std::numeric_limits<float>::infinity();
  for (size_t k = 0; k < n; ++k) {
    const bool is_max = beams.max_range[k] != 0;
    const double z = is_max ? q.max_range : double(beams.ranges[k]);
    s.z[k] = float(z);
    s.floor[k] = float(is_max ? q.z_max : q.z_rand / q.max_range);
    s.short_numerator[k] = is_max ? 0.f : float(q.z_short * q.lambda_short * std::exp(-q.lambda_short * z));
    s.weight[k] = beams.weight(k);
    s.min_floor = std::min(s.min_floor, s.floor[k]);
  }
  return s;
}

// e^x for 8 floats (Cephes expf: 2^n times a polynomial on [-ln 2 / 2, ln 2 / 2], relative error
// ~2e-7); 0 below -87.3, where expf leaves the normal floats.
__attribute__((target("avx2,fma"))) inline __m256 exp8(__m256 x) {
  const __m256 underflow = _mm256_cmp_ps(x, _mm256_set1_ps(-87.3f), _CMP_LT_OQ);
  x = _mm256_min_ps(_mm256_max_ps(x, _mm256_set1_ps(-87.3f)), _mm256_set1_ps(88.3f));
  const __m256 n = _mm256_round_ps(_mm256_mul_ps(x, _mm256_set1_ps(1.44269504088896341f)),
                                   _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m256 r = _mm256_fnmadd_ps(n, _mm256_set1_ps(0.693359375f), x);
  r = _mm256_fnmadd_ps(n, _mm256_set1_ps(-2.12194440e-4f), r);
  __m256 p = _mm256_set1_ps(1.9875691500e-4f);
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.3981999507e-3f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(8.3334519073e-3f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(4.1665795894e-2f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.6666665459e-1f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(5.0000001201e-1f));
  p = _mm256_fmadd_ps(p, _mm256_mul_ps(r, r), _mm256_add_ps(r, _mm256_set1_ps(1.f)));
  const __m256i scale = _mm256_slli_epi32(_mm256_add_epi32(_mm256_cvtps_epi32(n), _mm256_set1_epi32(127)), 23);
  return _mm256_andnot_ps(underflow, _mm256_mul_ps(p, _mm256_castsi256_ps(scale)));
}

// ln x for 8 positive normal floats (Cephes logf: exponent, and a polynomial of the mantissa in
// [sqrt(1/2), sqrt(2)); relative error ~1e-7).
__attribute__((target("avx2,fma"))) inline __m256 log8(__m256 x) {
  const __m256 one = _mm256_set1_ps(1.f);
  const __m256i bits = _mm256_castps_si256(x);
  __m256 e = _mm256_cvtepi32_ps(_mm256_sub_epi32(_mm256_srli_epi32(bits, 23), _mm256_set1_epi32(127)));
  __m256 m = _mm256_castsi256_ps(
      _mm256_or_si256(_mm256_and_si256(bits, _mm256_set1_epi32(0x007fffff)), _mm256_set1_epi32(0x3f800000)));
  const __m256 above = _mm256_cmp_ps(m, _mm256_set1_ps(1.41421356f), _CMP_GT_OQ);
  m = _mm256_blendv_ps(m, _mm256_mul_ps(m, _mm256_set1_ps(0.5f)), above);
  e = _mm256_add_ps(e, _mm256_and_ps(above, one));
  const __m256 f = _mm256_sub_ps(m, one), f2 = _mm256_mul_ps(f, f);
  __m256 p = _mm256_set1_ps(7.0376836292e-2f);
  p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(-1.1514610310e-1f));
  p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(1.1676998740e-1f));
  p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(-1.2420140846e-1f));
  p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(1.4249322787e-1f));
  p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(-1.6668057665e-1f));
  p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(2.0000714765e-1f));
  p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(-2.4999993993e-1f));
  p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(3.3333331174e-1f));
  __m256 y = _mm256_mul_ps(_mm256_mul_ps(p, f), f2);
  y = _mm256_fmadd_ps(e, _mm256_set1_ps(-2.12194440e-4f), y);
  y = _mm256_fnmadd_ps(_mm256_set1_ps(0.5f), f2, y);
  return _mm256_fmadd_ps(e, _mm256_set1_ps(0.693359375f), _mm256_add_ps(f, y));
}

// out[j] = sum over the scan's beams of log p(z | z*), z* = expected[j * padded + k], 8 beams at a time.
__attribute__((target("avx2,fma"))) void sumLogLikelihoodsAvx2(const ScanTerms& s, const float* expected,
                                                               size_t count, double* out) {
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.f);
  const __m256 hit_scale = _mm256_set1_ps(s.hit_scale), inv_sigma = _mm256_set1_ps(s.inv_sigma);
  const __m256 minus_half = _mm256_set1_ps(-0.5f), minus_lambda = _mm256_set1_ps(-s.lambda);
  for (size_t j = 0; j < count; ++j) {
    const float* zs_row = expected + j * s.padded;
    __m256d sum_low = _mm256_setzero_pd(), sum_high = _mm256_setzero_pd();
    for (size_t k = 0; k < s.padded; k += 8) {
      const __m256 zs = _mm256_loadu_ps(zs_row + k), z = _mm256_loadu_ps(s.z.data() + k);
      const __m256 e = _mm256_mul_ps(_mm256_sub_ps(z, zs), inv_sigma);
      __m256 p = _mm256_fmadd_ps(hit_scale, exp8(_mm256_mul_ps(minus_half, _mm256_mul_ps(e, e))),
                                 _mm256_loadu_ps(s.floor.data() + k));
      const __m256 shorter = _mm256_and_ps(_mm256_cmp_ps(z, zs, _CMP_LE_OQ), _mm256_cmp_ps(zs, zero, _CMP_GT_OQ));
      // Lanes with z* = 0 divide by 0 here; the mask drops them.
      const __m256 short_part = _mm256_div_ps(_mm256_loadu_ps(s.short_numerator.data() + k),
                                              _mm256_sub_ps(one, exp8(_mm256_mul_ps(minus_lambda, zs))));
      p = _mm256_add_ps(p, _mm256_and_ps(shorter, short_part));
      const __m256 l = _mm256_mul_ps(log8(p), _mm256_loadu_ps(s.weight.data() + k));
      sum_low = _mm256_add_pd(sum_low, _mm256_cvtps_pd(_mm256_castps256_ps128(l)));
      sum_high = _mm256_add_pd(sum_high, _mm256_cvtps_pd(_mm256_extractf128_ps(l, 1)));
    }
    alignas(32) double lanes[4];
    _mm256_store_pd(lanes, _mm256_add_pd(sum_low, sum_high));
    out[j] = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
  }
}

const bool kHaveAvx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}  // namespace

RaycastModel::RaycastModel(const map::OccupancyMap& map, const RaycastParams& params)
    : params_(params), grid_(std::make_shared<const map::OccupancyGrid>(map)) {
  const double sum = params_.z_hit + params_.z_short + params_.z_max + params_.z_rand;
  params_.z_hit /= sum, params_.z_short /= sum, params_.z_max /= sum, params_.z_rand /= sum;
  surface_offset_ = float(params_.surface_offset >= 0 ? params_.surface_offset : map.resolution() / 2);
  // A learned offset stays between the entry face and two cells behind it.
  min_offset_ = 0, max_offset_ = float(2 * map.resolution());
  const double largest_radius = 3 * params_.sigma_hit + std::max<double>(surface_offset_.load(), max_offset_);
  const double radius_cells = largest_radius / map.resolution() + 1e-3;  // slack for float rounding
  const int reach = int(std::ceil(radius_cells));
  if (reach <= kMaxNearReach) {
    for (int dz = -reach; dz <= reach; ++dz)
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx) {
          // The nearest a centre of cell (dx, dy, dz) comes to a point of cell (0, 0, 0), per axis.
          const auto gap = [](int d) { return std::max(0.0, std::abs(d) - 0.5); };
          if (gap(dx) * gap(dx) + gap(dy) * gap(dy) + gap(dz) * gap(dz) <= radius_cells * radius_cells)
            near_offsets_.emplace_back(dx, dy, dz);
        }
    std::stable_sort(near_offsets_.begin(), near_offsets_.end(),
                     [](const Eigen::Vector3i& a, const Eigen::Vector3i& b) { return a.squaredNorm() < b.squaredNorm(); });
  }
}

double RaycastModel::logLikelihoodOfRange(float measured, bool is_max_range, float expected) const {
  const RaycastParams& q = params_;
  const double z = is_max_range ? q.max_range : double(measured), zs = expected;
  const double e = (z - zs) / q.sigma_hit;
  double p = q.z_hit * std::exp(-0.5 * e * e) / (std::sqrt(2 * M_PI) * q.sigma_hit);
  if (is_max_range) {
    p += q.z_max;
  } else {
    p += q.z_rand / q.max_range;
    if (z <= zs && zs > 0)
      p += q.z_short * q.lambda_short * std::exp(-q.lambda_short * z) / (1 - std::exp(-q.lambda_short * zs));
  }
  return std::log(std::max(p, 1e-300));
}

void RaycastModel::logLikelihoods(const Eigen::Isometry3f* sensor_in_map, size_t num_particles, const Beams& beams,
                                  double* out) const {
  const float max_range = float(params_.max_range);
  const size_t num_beams = beams.size();
  double weighted = 0;  // the beams as the scan counts them (Beams::weights)
  for (size_t k = 0; k < num_beams; ++k) weighted += beams.weight(k);
  const double tempering = beamTempering(params_.effective_beams, weighted);
  const float offset = surfaceOffset();
  if (num_beams == 0) {
    std::fill(out, out + num_particles, 0.0);
    return;
  }
  // The rays of several particles go to the caster together (it steps 8 at a time, so long and
  // short rays overlap); a chunk's rays stay in L1/L2.
  const size_t chunk = std::max<size_t>(1, kRaysPerChunk / num_beams);
  std::vector<Eigen::Vector3f> origins(std::min(chunk, num_particles) * num_beams), directions(origins.size());
  std::vector<map::RayHit> hits(origins.size());
  const ScanTerms terms = scanTerms(params_, beams);
  const bool vectorized = kHaveAvx2 && terms.min_floor >= kMinFloor;
  std::vector<float> expected(vectorized ? std::min(chunk, num_particles) * terms.padded : 0, 0.f);
  for (size_t first = 0; first < num_particles; first += chunk) {
    const size_t count = std::min(chunk, num_particles - first);
    for (size_t j = 0; j < count; ++j) {
      const Eigen::Matrix3f rotation = sensor_in_map[first + j].linear();
      const Eigen::Vector3f origin = sensor_in_map[first + j].translation();
      for (size_t k = 0; k < num_beams; ++k) {
        origins[j * num_beams + k] = origin;
        directions[j * num_beams + k] = rotation * beams.directions[k];
      }
    }
    grid_->castRays(origins.data(), directions.data(), count * num_beams, max_range, hits.data());
    if (vectorized) {
      for (size_t j = 0; j < count; ++j)
        for (size_t k = 0; k < num_beams; ++k) {
          const map::RayHit& hit = hits[j * num_beams + k];
          expected[j * terms.padded + k] = hit.hit ? std::min(max_range, hit.range + offset) : hit.range;
        }
      sumLogLikelihoodsAvx2(terms, expected.data(), count, out + first);
      for (size_t j = 0; j < count; ++j) out[first + j] *= tempering;
      continue;
    }
    for (size_t j = 0; j < count; ++j) {
      double sum = 0;
      for (size_t k = 0; k < num_beams; ++k) {
        const map::RayHit& hit = hits[j * num_beams + k];
        const float expected = hit.hit ? std::min(max_range, hit.range + offset) : hit.range;
        sum += beams.weight(k) * logLikelihoodOfRange(beams.ranges[k], beams.max_range[k] != 0, expected);
      }
      out[first + j] = tempering * sum;
    }
  }
}

size_t RaycastModel::consistentBeams(const Eigen::Isometry3f& sensor_in_map, const Beams& beams, size_t& scored) const {
  return countAgreeingBeams(*this, sensor_in_map, beams, scored);
}

void RaycastModel::beamAgreement(const Eigen::Isometry3f& sensor_in_map, const Beams& beams, uint8_t* agrees,
                                 const uint8_t* pending) const {
  // The same test as the endpoint model's (endpoint within 3 σ of a surface), not |z - z*|: a range
  // difference along grazing or door-crossing rays is large for tiny pose errors, the endpoint's
  // distance to the map is not. Max-range readings carry no endpoint and are not judged.
  const map::GridGeometry& g = grid_->geometry();
  const float radius = float(3 * params_.sigma_hit) + surfaceOffset();
  const int reach = int(std::ceil(radius / g.resolution));
  for (size_t k = 0; k < beams.size(); ++k) {
    if (pending && !pending[k]) continue;
    agrees[k] = 1;
    if (beams.max_range[k]) continue;
    agrees[k] = 0;
    const Eigen::Vector3f end = sensor_in_map * (beams.ranges[k] * beams.directions[k]);
    const Eigen::Vector3i c = g.cellOf(end);
    if (grid_->emptyAround(c, reach)) continue;  // no surface near (most beams at a wrong pose)
    const auto near = [&](const Eigen::Vector3i& offset) {
      const Eigen::Vector3i n = c + offset;
      return grid_->occupied(n) && (g.centre(n) - end).norm() <= radius;
    };
    bool found = false;
    if (!near_offsets_.empty()) {
      for (size_t i = 0; i < near_offsets_.size() && !found; ++i) found = near(near_offsets_[i]);
    } else {
      for (int dx = -reach; dx <= reach && !found; ++dx)
        for (int dy = -reach; dy <= reach && !found; ++dy)
          for (int dz = -reach; dz <= reach && !found; ++dz) found = near(Eigen::Vector3i(dx, dy, dz));
    }
    agrees[k] = found;
  }
}

std::optional<double> RaycastModel::surfaceOffsetOfScan(const Eigen::Isometry3f& sensor_in_map, const Beams& beams) const {
  std::vector<Eigen::Vector3f> origins, directions;
  std::vector<float> ranges;
  for (size_t k = 0; k < beams.size(); ++k) {
    if (beams.max_range[k]) continue;
    origins.push_back(sensor_in_map.translation());
    directions.push_back(sensor_in_map.linear() * beams.directions[k]);
    ranges.push_back(beams.ranges[k]);
  }
  std::vector<map::RayHit> hits(origins.size());
  grid_->castRays(origins.data(), directions.data(), origins.size(), float(params_.max_range), hits.data());
  // Normal equations of residual = b + u·d over (b, d_x, d_y, d_z). A planar scan has no u_z: a
  // tiny ridge on d keeps the system solvable and leaves b unaffected.
  const double gate = 3 * params_.sigma_hit + grid_->geometry().resolution;
  const double offset = surfaceOffset();
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
  int used = 0;
  for (size_t k = 0; k < hits.size(); ++k) {
    if (!hits[k].hit) continue;
    const double residual = double(ranges[k]) - double(hits[k].range);
    if (std::abs(residual - offset) > gate) continue;
    const Eigen::Vector4d a(1.0, directions[k].x(), directions[k].y(), directions[k].z());
    normal += a * a.transpose();
    rhs += residual * a;
    ++used;
  }
  if (used < 20) return std::nullopt;
  normal.bottomRightCorner<3, 3>() += 1e-6 * used * Eigen::Matrix3d::Identity();
  const Eigen::LDLT<Eigen::Matrix4d> solver(normal);
  if (solver.info() != Eigen::Success) return std::nullopt;
  // b is separable from d only if the beams' directions vary: its variance factor (the (0,0)
  // entry of the inverse normal matrix) must stay near that of a mean, 1/used.
  const Eigen::Vector4d e0 = solver.solve(Eigen::Vector4d::UnitX());
  if (!(e0(0) > 0) || e0(0) * used > 25) return std::nullopt;
  return solver.solve(rhs)(0);
}

void RaycastModel::learnAtEstimate(const Eigen::Isometry3f& sensor_in_map, const Beams& beams) const {
  if (!params_.learn_surface_offset) return;
  const std::optional<double> b = surfaceOffsetOfScan(sensor_in_map, beams);
  if (!b) return;
  // Running mean over the first 50 scans, then an exponential average over about 50.
  const int n = std::min(50, learned_scans_.fetch_add(1, std::memory_order_relaxed) + 1);
  const double learned = surfaceOffset() + (*b - surfaceOffset()) / n;
  surface_offset_.store(std::clamp(float(learned), min_offset_, max_offset_), std::memory_order_relaxed);
}

std::string RaycastModel::learnedSummary() const {
  if (!params_.learn_surface_offset) return "";
  char text[96];
  std::snprintf(text, sizeof text, "surface offset %.3f m learned from %d scans", surfaceOffset(),
                learned_scans_.load(std::memory_order_relaxed));
  return text;
}

double beamTempering(double effective_beams, double num_beams) {
  if (!(effective_beams > 0) || num_beams <= effective_beams) return 1.0;
  return effective_beams / num_beams;
}

}  // namespace hmcl::observation
