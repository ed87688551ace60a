// The evaluation's files: errors.csv (one row per matched estimate), summary.yaml (machine-
// readable, SI units: m, rad, s) and the one-screen text summary.
#pragma once

#include "hmcl/eval/evaluation.hpp"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hmcl::eval {

// The filter's own account of the run (from LOCALIZATION_STATUS), when the log has it.
struct FilterStats {
  size_t updates = 0;
  ErrorStats update_ms;                 // wall-clock per update [ms]
  ErrorStats effective_sample_size;     // N_eff before resampling
  int num_particles = 0;                // in the last status message
  std::map<std::string, size_t> modes;  // status messages per mode name
};

// What the summary says besides the errors.
struct RunInfo {
  std::string log_path, map_path;
  std::string command;  // the command line that produced the report
  std::string label;    // free text (e.g. the experiment's configuration)
  std::optional<FilterStats> filter;
  size_t particle_messages = 0;
  std::vector<std::string> outputs;  // files written, relative to the report directory
  bool global_start = false;  // the first LOCALIZATION_STATUS was GLOBAL (not started from a known pose)
};

// Columns: utime, time_s, distance_m, est_{x,y,z,roll,pitch,yaw}, gt_{x,y,z,roll,pitch,yaw},
// err_{xy,z,roll,pitch,yaw,angle}, odo_{x,y,z,roll,pitch,yaw}, odo_err_{xy,z,roll,pitch,yaw,angle}
// (odo_* empty where odometry is unavailable). Errors signed as PoseError, angles in rad.
void writeErrorsCsv(const std::string& path, const EvaluationResult& result);
void writeSummaryYaml(const std::string& path, const EvaluationResult& result, const EvaluationParams& params,
                      const RunInfo& info);
// One line per run for experiment tables: label, log, counts, mean/std/rmse/max of every estimate
// and odometry quantity, convergence, final error, filter timing (SI units; empty when unknown).
// Appends to `path`, writing the header first when the file is new or empty.
std::string runCsvHeader();
std::string runCsvRow(const EvaluationResult& result, const RunInfo& info);
void appendRunCsv(const std::string& path, const EvaluationResult& result, const RunInfo& info);
// About 20 lines: counts, the estimate vs odometry table (cm, deg), convergence, filter stats.
std::string formatSummary(const EvaluationResult& result, const EvaluationParams& params, const RunInfo& info);

}  // namespace hmcl::eval
