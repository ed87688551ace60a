// Torso height from kinematics vs the particle's height above the ground below it.
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/map/occupancy_grid.hpp"
#include "hmcl/map/occupancy_map.hpp"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace hmcl::observation {

struct HeightParams {
  double sigma = 0.02;             // std. dev. of the torso height [m]
  double min_headroom = 0.3;       // an occupied cell is ground if this much free space is above it [m]
  double hole_fill_radius = 0.25;  // columns without ground borrow the nearest ground within this [m]
  double no_ground_sigmas = 5;     // no ground below the particle scores like an error of this many sigmas
  // The walkable surface lies this far below the top of its occupied cell [m]; < 0: half the map
  // resolution. A surface seen by a sensor or sampled lies anywhere inside its cell, so the
  // centre is the unbiased guess; 0 for maps whose cells are filled volumes (top = surface).
  double surface_offset = -1;
  // Reads the `height:` section of `config` if it has one, else `config` itself is the section.
  static HeightParams fromConfig(const hmcl::Config& config);
};

class HeightModel {
 public:
  HeightModel(const map::OccupancyMap& map, const HeightParams& params);

  // log N(h - measured; 0, sigma), h = torso z - the highest ground level at or below the torso.
  double logLikelihood(const Eigen::Vector3d& torso_in_map, double measured_torso_height) const;
  // Ground levels (z of walkable surfaces: tops of occupied cells) below (x, y), highest first;
  // empty if none (outside the map, or no ground within hole_fill_radius).
  std::vector<double> groundLevels(double x, double y) const;
  // Cells where a robot can stand (x, y, ground z) on every level, on a grid of `spacing`, with
  // `clearance_height` of free space above the ground.
  std::vector<Eigen::Vector3d> standableCells(double spacing, double clearance_height) const;

  const HeightParams& params() const { return params_; }

 private:
  int64_t column(double x, double y) const;

  HeightParams params_;
  std::shared_ptr<const map::OccupancyGrid> grid_;
  std::vector<uint32_t> column_begin_;  // CSR: levels of column c are levels_[begin[c], begin[c + 1])
  std::vector<float> levels_;
  double surface_offset_ = 0;
};

}  // namespace hmcl::observation
