// PNG plots of an evaluation, rendered by gnuplot (pngcairo). The data files and .gp scripts
// stay in <dir>/gnuplot/ so a plot can be restyled and re-rendered with `cd <dir> && gnuplot gnuplot/X.gp`.
#pragma once

#include "hmcl/eval/evaluation.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace hmcl::eval {

// The map's occupied cells between two heights, projected to the floor (xy cell centres, each
// once, sorted), with the top of each column within the band, so plots can shade walls (tall)
// darker than steps and upper floors (low).
struct FloorPlan {
  double resolution = 0.05;
  double z_min = 0, z_max = 0;  // the band [m], map frame
  std::vector<Eigen::Vector2d> cells;
  std::vector<double> tops;  // per cell: highest occupied cell centre within the band [m]
};
FloorPlan floorPlan(const std::vector<Eigen::Vector3f>& occupied, double resolution, double z_min, double z_max);

// One PARTICLES message, with the ground truth and estimate at (or nearest before) its time.
struct ParticleSnapshot {
  int64_t utime = 0;
  std::vector<Eigen::Vector3f> positions;  // map frame [m]
  std::vector<float> yaws;                 // [rad], as many as positions
  std::vector<float> log_weights;          // normalized, as many as positions
  std::optional<StampedPose> truth, estimate;
  // Published before the filter's first correction at this time (a --global run's initial spread):
  // drawn without an estimate, titled as such.
  bool before_first_correction = false;
};

// Up to `count` snapshots evenly spread over the messages (always the first and the last).
std::vector<size_t> pickSnapshots(size_t num_messages, size_t count);

struct PlotInputs {
  std::string title;                         // shown on every plot (e.g. the log name)
  const EvaluationResult* result = nullptr;  // required
  const Trajectory* truth = nullptr;         // full-rate ground truth for the top view (else the rows')
  FloorPlan floor;                           // empty: no floor plan drawn
  std::vector<ParticleSnapshot> snapshots;   // empty: no particles.png
  double convergence_xy = 0.10;              // drawn as a line on the xy error [m]
  std::string gnuplot = "gnuplot";           // the executable
};

// Writes <dir>/trajectory.png (top view of ground truth, odometry, estimate over the floor plan,
// equal aspect), <dir>/errors.png (xy, z, yaw, roll/pitch over time, estimate and odometry) and,
// with snapshots, <dir>/particles.png. Returns the PNG file names (relative to dir). Throws
// EvalError naming the script when gnuplot is missing or fails.
std::vector<std::string> writePlots(const std::string& dir, const PlotInputs& inputs);

}  // namespace hmcl::eval
