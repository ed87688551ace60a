#include "hmcl/observation/height_model.hpp"

#include "hmcl/observation/attitude_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hmcl::observation {

HeightModel::HeightModel(const map::OccupancyMap& map, const HeightParams& params)
    : params_(params), grid_(std::make_shared<const map::OccupancyGrid>(map, 1, 0)) {  // occupancy bits only
  const map::GridGeometry& g = grid_->geometry();
  const int nx = g.size.x(), ny = g.size.y(), nz = g.size.z();
  const double res = g.resolution;
  const int headroom = int(std::ceil(params_.min_headroom / res - 1e-9));

  // Ground levels per column: occupied cells with `headroom` free cells above, scanned top-down.
  std::vector<uint32_t> raw_begin(size_t(nx) * ny + 1, 0);
  std::vector<float> raw_levels;
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      raw_begin[size_t(x + int64_t(nx) * y)] = uint32_t(raw_levels.size());
      int free_above = std::numeric_limits<int>::max() / 2;  // above the grid is free
      for (int z = nz - 1; z >= 0; --z) {
        if (grid_->occupied(Eigen::Vector3i(x, y, z))) {
          if (free_above >= headroom) raw_levels.push_back(float((g.min_key.z() + z + 1) * res));
          free_above = 0;
        } else {
          ++free_above;
        }
      }
    }
  raw_begin.back() = uint32_t(raw_levels.size());

  // Real maps have holes in the floor: an empty column borrows the nearest column with ground.
  const int radius = int(std::floor(params_.hole_fill_radius / res + 1e-9));
  const auto raw_count = [&](int x, int y) {
    const size_t c = size_t(x + int64_t(nx) * y);
    return raw_begin[c + 1] - raw_begin[c];
  };
  column_begin_.assign(raw_begin.size(), 0);
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      column_begin_[size_t(x + int64_t(nx) * y)] = uint32_t(levels_.size());
      int sx = x, sy = y;
      if (raw_count(x, y) == 0) {
        int best = std::numeric_limits<int>::max();
        for (int dy = -radius; dy <= radius; ++dy)
          for (int dx = -radius; dx <= radius; ++dx) {
            const int cx = x + dx, cy = y + dy, d2 = dx * dx + dy * dy;
            if (cx < 0 || cy < 0 || cx >= nx || cy >= ny || d2 > radius * radius || d2 >= best) continue;
            if (raw_count(cx, cy) > 0) best = d2, sx = cx, sy = cy;
          }
      }
      const size_t source = size_t(sx + int64_t(nx) * sy);
      levels_.insert(levels_.end(), raw_levels.begin() + raw_begin[source], raw_levels.begin() + raw_begin[source + 1]);
    }
  column_begin_.back() = uint32_t(levels_.size());
  surface_offset_ = params_.surface_offset >= 0 ? params_.surface_offset : res / 2;
  for (float& level : levels_) level = float(level - surface_offset_);
}

int64_t HeightModel::column(double x, double y) const {
  const map::GridGeometry& g = grid_->geometry();
  if (!std::isfinite(x) || !std::isfinite(y)) return -1;
  const int cx = int(std::floor(x / g.resolution)) - g.min_key.x(),
            cy = int(std::floor(y / g.resolution)) - g.min_key.y();
  if (cx < 0 || cy < 0 || cx >= g.size.x() || cy >= g.size.y()) return -1;
  return cx + int64_t(g.size.x()) * cy;
}

std::vector<double> HeightModel::groundLevels(double x, double y) const {
  const int64_t c = column(x, y);
  if (c < 0) return {};
  return std::vector<double>(levels_.begin() + column_begin_[size_t(c)],
                             levels_.begin() + column_begin_[size_t(c) + 1]);
}

double HeightModel::logLikelihood(const Eigen::Vector3d& torso_in_map, double measured_torso_height) const {
  const double miss = logGaussian(params_.no_ground_sigmas * params_.sigma, params_.sigma);
  const int64_t c = column(torso_in_map.x(), torso_in_map.y());
  if (c < 0 || !std::isfinite(torso_in_map.z()) || !std::isfinite(measured_torso_height)) return miss;
  for (uint32_t i = column_begin_[size_t(c)]; i < column_begin_[size_t(c) + 1]; ++i) {
    if (levels_[i] <= torso_in_map.z()) {  // highest first: the first one below is the closest
      return logGaussian(torso_in_map.z() - levels_[i] - measured_torso_height, params_.sigma);
    }
  }
  return miss;
}

std::vector<Eigen::Vector3d> HeightModel::standableCells(double spacing, double clearance_height) const {
  std::vector<Eigen::Vector3d> cells;
  if (!(spacing > 0)) return cells;
  const map::GridGeometry& g = grid_->geometry();
  const Eigen::Vector3d lo = g.origin(), hi = lo + g.size.cast<double>() * g.resolution;
  const int nx = int(std::floor((hi.x() - lo.x()) / spacing)), ny = int(std::floor((hi.y() - lo.y()) / spacing));
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x = lo.x() + (i + 0.5) * spacing, y = lo.y() + (j + 0.5) * spacing;
      const int64_t c = column(x, y);
      if (c < 0) continue;
      const int cx = int(c % g.size.x()), cy = int(c / g.size.x());
      for (uint32_t l = column_begin_[size_t(c)]; l < column_begin_[size_t(c) + 1]; ++l) {
        // The column must be free from the ground up to the clearance height.
        const double ground = levels_[l];
        const int first = int(std::lround((ground + surface_offset_) / g.resolution)) - g.min_key.z();
        const int top = int(std::ceil((ground + clearance_height) / g.resolution - 1e-9)) - g.min_key.z();
        bool free = true;
        for (int z = first; z < top && free; ++z) free = !grid_->occupied(Eigen::Vector3i(cx, cy, z));
        if (free) cells.emplace_back(x, y, ground);
      }
    }
  return cells;
}

}  // namespace hmcl::observation
