#include "hmcl/observation/beams.hpp"

#include <cmath>
#include <unordered_map>

namespace hmcl::observation {
namespace {

Config sectionNamed(const Config& config, const std::string& name) {
  return config.has(name) ? config.section(name) : config;
}

// every_kth, then max_beams evenly spaced (deterministic), over beams that are already valid.
Beams subsample(const Beams& valid, const BeamFilter& filter) {
  std::vector<size_t> picked;
  for (size_t i = 0; i < valid.size(); i += size_t(filter.every_kth)) picked.push_back(i);
  if (filter.max_beams > 0 && picked.size() > size_t(filter.max_beams)) {
    std::vector<size_t> spaced(size_t(filter.max_beams));
    for (size_t j = 0; j < spaced.size(); ++j) spaced[j] = picked[j * picked.size() / spaced.size()];
    picked.swap(spaced);
  }
  Beams out;
  for (size_t i : picked) out.add(valid.directions[i], valid.ranges[i], valid.max_range[i]);
  if (filter.correlation_length > 0) out.weights = correlatedBeamWeights(out, filter.correlation_length);
  return out;
}

// Classifies one return; false if it is dropped.
bool classify(float range, const BeamFilter& filter, bool& is_max_range) {
  if (std::isnan(range) || range <= filter.min_range) return false;
  is_max_range = range >= filter.max_range;
  return !is_max_range || filter.keep_max_range;
}

}  // namespace

BeamFilter BeamFilter::fromConfig(const Config& root) {
  const Config c = sectionNamed(root, "beams");
  BeamFilter f;
  f.min_range = c.getInRange<float>("min_range", 0.f, 1e3f, f.min_range);
  f.max_range = c.getInRange<float>("max_range", f.min_range, 1e3f, f.max_range);
  f.every_kth = c.getInRange<int>("every_kth", 1, 1 << 20, f.every_kth);
  f.max_beams = c.getInRange<int>("max_beams", 0, 1 << 24, f.max_beams);
  f.voxel_size = c.getInRange<float>("voxel_size", 0.f, 10.f, f.voxel_size);
  f.keep_max_range = c.get<bool>("keep_max_range", f.keep_max_range);
  f.correlation_length = c.getInRange<float>("correlation_length", 0.f, 100.f, f.correlation_length);
  if (f.max_range <= f.min_range)
    throw ConfigError(c.file() + ": " + c.fullKey("max_range") + " must exceed min_range");
  return f;
}

std::vector<float> correlatedBeamWeights(const Beams& beams, float length) {
  const size_t n = beams.size();
  std::vector<Eigen::Vector3f> ends(n);
  for (size_t k = 0; k < n; ++k) ends[k] = beams.ranges[k] * beams.directions[k];
  std::vector<float> row_sums(n, 1.f);  // the beam itself
  const float inv_length = 1.f / length;
  for (size_t k = 0; k < n; ++k)
    for (size_t j = k + 1; j < n; ++j) {
      if (beams.max_range[k] != beams.max_range[j]) continue;
      const float rho = std::exp(-(ends[k] - ends[j]).norm() * inv_length);
      row_sums[k] += rho, row_sums[j] += rho;
    }
  for (float& s : row_sums) s = 1.f / s;
  return row_sums;
}

Beams beamsFromPlanarScan(const std::vector<float>& ranges, float rad0, float radstep, const BeamFilter& filter) {
  Beams valid;
  for (size_t i = 0; i < ranges.size(); ++i) {
    bool is_max = false;
    if (!classify(ranges[i], filter, is_max)) continue;
    const float angle = rad0 + float(i) * radstep;
    valid.add(Eigen::Vector3f(std::cos(angle), std::sin(angle), 0), is_max ? filter.max_range : ranges[i], is_max);
  }
  return subsample(valid, filter);
}

Beams beamsFromPoints(const std::vector<Eigen::Vector3f>& points, const BeamFilter& filter) {
  Beams valid;
  if (filter.voxel_size > 0) {
    // Centroid per voxel, at the position of the voxel's first point (keeps the scan order).
    struct Voxel {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int count = 0;
    };
    std::unordered_map<int64_t, size_t> index;
    std::vector<Voxel> voxels;
    std::vector<std::pair<bool, size_t>> order;  // (is a voxel, voxel id or point index)
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3f& p = points[i];
      bool is_max = false;
      if (!p.allFinite() || !classify(p.norm(), filter, is_max)) continue;
      if (is_max) {
        order.emplace_back(false, i);
        continue;
      }
      const Eigen::Vector3i k = (p / filter.voxel_size).array().floor().cast<int>();
      const int64_t key =
          (int64_t(k.x() & 0x1fffff) << 42) | (int64_t(k.y() & 0x1fffff) << 21) | int64_t(k.z() & 0x1fffff);
      auto [it, inserted] = index.emplace(key, voxels.size());
      if (inserted) voxels.emplace_back(), order.emplace_back(true, it->second);
      voxels[it->second].sum += p.cast<double>();
      ++voxels[it->second].count;
    }
    for (const auto& [is_voxel, id] : order) {
      if (is_voxel) {
        const Eigen::Vector3f c = (voxels[id].sum / voxels[id].count).cast<float>();
        const float r = c.norm();
        if (r > filter.min_range) valid.add(c / r, r, false);
      } else {
        valid.add(points[id].normalized(), filter.max_range, true);
      }
    }
  } else {
    for (const auto& p : points) {
      bool is_max = false;
      if (!p.allFinite()) continue;
      const float r = p.norm();
      if (!classify(r, filter, is_max)) continue;
      valid.add(p / r, is_max ? filter.max_range : r, is_max);
    }
  }
  return subsample(valid, filter);
}

}  // namespace hmcl::observation
