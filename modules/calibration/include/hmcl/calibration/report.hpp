// hmcl-calibrate's outputs: the `motion:` YAML the localization includes, and the report
// (report.md for people, report.yaml for scripts and tests, PNG plots through gnuplot).
#pragma once

#include "hmcl/calibration/drift_calibration.hpp"
#include "hmcl/calibration/evaluation.hpp"
#include "hmcl/calibration/increments.hpp"

#include <string>
#include <vector>

namespace hmcl::calibration {

// Only the `motion:` section with the localization's keys (drift_matrix, noise_matrix,
// z/roll/pitch_noise_per_m), plus comments; `comment` lines go on top.
std::string motionYaml(const CalibrationResult& result, const std::vector<std::string>& comment);
// Writes motionYaml to `path` (parent folders created); throws std::runtime_error naming the file.
void writeMotionYaml(const std::string& path, const CalibrationResult& result, const std::vector<std::string>& comment);

struct RunEvaluation {
  RunIncrements run;
  bool held_out = false;       // evaluated only, not fitted
  DriftMetrics before, after;  // identity vs calibrated drift matrix
};

struct CrossValidationFold {
  std::string held_out_name;
  Eigen::Matrix3d drift_matrix = Eigen::Matrix3d::Identity();  // fitted on the other logs
  DriftMetrics before, after;                                  // on the held-out log
};

struct CalibrationReport {
  CalibrationResult result;
  SegmentationParams segmentation;
  FitParams fit;
  std::vector<RunEvaluation> runs;
  std::vector<CrossValidationFold> cross_validation;  // leave one log out, when there are >= 2
  std::vector<std::string> notes;                     // input problems, per log
};

// Evaluates a run before and after calibration.
RunEvaluation evaluateRun(const RunIncrements& run, const Eigen::Matrix3d& drift_matrix, bool held_out);

// report.md, report.yaml, and trajectory_<n>.png per run (when gnuplot runs) in `dir` (created).
// Returns the PNG files written; throws std::runtime_error when `dir` cannot be written.
std::vector<std::string> writeReport(const std::string& dir, const CalibrationReport& report);

}  // namespace hmcl::calibration
