#include "hmcl/observation/raycast_model.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace hmcl::observation {
namespace {
constexpr size_t kRaysPerChunk = 1024;
}  // namespace

RaycastModel::RaycastModel(const map::OccupancyMap& map, const RaycastParams& params)
    : params_(params), grid_(std::make_shared<const map::OccupancyGrid>(map)) {
  const double sum = params_.z_hit + params_.z_short + params_.z_max + params_.z_rand;
  params_.z_hit /= sum, params_.z_short /= sum, params_.z_max /= sum, params_.z_rand /= sum;
  surface_offset_ = float(params_.surface_offset >= 0 ? params_.surface_offset : map.resolution() / 2);
  // A learned offset stays between the entry face and two cells behind it.
  min_offset_ = 0, max_offset_ = float(2 * map.resolution());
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
  const double tempering = beamTempering(params_.effective_beams, num_beams);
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
    for (size_t j = 0; j < count; ++j) {
      double sum = 0;
      for (size_t k = 0; k < num_beams; ++k) {
        const map::RayHit& hit = hits[j * num_beams + k];
        const float expected = hit.hit ? std::min(max_range, hit.range + offset) : hit.range;
        sum += logLikelihoodOfRange(beams.ranges[k], beams.max_range[k] != 0, expected);
      }
      out[first + j] = tempering * sum;
    }
  }
}

size_t RaycastModel::consistentBeams(const Eigen::Isometry3f& sensor_in_map, const Beams& beams, size_t& scored) const {
  // The same test as the endpoint model's (endpoint within 3 σ of a surface), not |z - z*|: a range
  // difference along grazing or door-crossing rays is large for tiny pose errors, the endpoint's
  // distance to the map is not. Max-range readings carry no endpoint and are not judged.
  const map::GridGeometry& g = grid_->geometry();
  const float radius = float(3 * params_.sigma_hit) + surfaceOffset();
  const int reach = int(std::ceil(radius / g.resolution));
  size_t consistent = 0;
  scored = 0;
  for (size_t k = 0; k < beams.size(); ++k) {
    if (beams.max_range[k]) continue;
    ++scored;
    const Eigen::Vector3f end = sensor_in_map * (beams.ranges[k] * beams.directions[k]);
    const Eigen::Vector3i c = g.cellOf(end);
    bool near = false;
    for (int dx = -reach; dx <= reach && !near; ++dx)
      for (int dy = -reach; dy <= reach && !near; ++dy)
        for (int dz = -reach; dz <= reach && !near; ++dz) {
          const Eigen::Vector3i n = c + Eigen::Vector3i(dx, dy, dz);
          near = g.contains(n) && grid_->occupied(n) && (g.centre(n) - end).norm() <= radius;
        }
    consistent += near;
  }
  return consistent;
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

double beamTempering(double effective_beams, size_t num_beams) {
  if (!(effective_beams > 0) || double(num_beams) <= effective_beams) return 1.0;
  return effective_beams / double(num_beams);
}

}  // namespace hmcl::observation
