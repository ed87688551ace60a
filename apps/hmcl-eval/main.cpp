// hmcl-eval: errors of a localization result log against its ground truth, as CSV, TUM
// trajectories, a machine-readable summary and PNG plots. Wiring only: the log is read here, the
// evaluation lives in modules/eval.
#include "hmcl/core/channels.hpp"

#include "hmcl/geometry/geometry.hpp"
#include "hmcl/core/config.hpp"
#include "hmcl/core/config_overrides.hpp"
#include "hmcl/core/exit_codes.hpp"
#include "hmcl/core/log_sniff.hpp"
#include "hmcl/core/output_file.hpp"
#include "hmcl/core/diagnostics.hpp"
#include "hmcl/core/lcm_log.hpp"
#include "hmcl/eval/evaluation.hpp"
#include "hmcl/eval/odometry_drift.hpp"
#include "hmcl/eval/plots.hpp"
#include "hmcl/eval/report.hpp"
#include "hmcl/eval/result_log.hpp"
#include "hmcl/eval/trajectory.hpp"
#include "hmcl/map/occupancy_map.hpp"

#include <hmcl/localization_status_t.hpp>
#include <hmcl/odometry_t.hpp>
#include <hmcl/particle_cloud_t.hpp>
#include <hmcl/pose_cov_t.hpp>
#include <hmcl/pose_t.hpp>

#include <CLI/CLI.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

namespace {

using hmcl::eval::StampedPose;
using hmcl::eval::Trajectory;

struct Options {
  std::string log, map, report, config, label, append_csv;
  bool quiet = false, no_plots = false;
  int snapshots = 4;
  double convergence_xy = 0.10, tracking_xy = 0.30, max_gap_s = 0.5, floor_min = 0.1, floor_max = 2.0;
  double truth_sigma_xy = 0, truth_sigma_yaw = 0;
  std::vector<std::string> sets;  // --set KEY=VALUE
  std::vector<hmcl::ConfigOverride> overrides;
  std::string command;          // argv, shell-quoted where needed
  std::set<std::string> given;  // options set on the command line: they win over the config
};

const char* modeName(int8_t mode) {
  switch (mode) {
    case hmcl::localization_status_t::TRACKING:
      return "TRACKING";
    case hmcl::localization_status_t::GLOBAL:
      return "GLOBAL";
    case hmcl::localization_status_t::LOST:
      return "LOST";
    case hmcl::localization_status_t::UNINITIALIZED:
      return "UNINITIALIZED";
    default:
      return "OTHER";
  }
}

std::string channelsSeen(const hmcl::eval::ResultLog& log) {
  std::ostringstream out;
  for (const auto& [channel, count] : log.events_per_channel)
    out << (out.tellp() > 0 ? ", " : "") << channel << " (" << count << ")";
  return log.events_per_channel.empty() ? "the log is empty" : "channels in the log: " + out.str();
}

std::optional<hmcl::eval::FilterStats> filterStats(const std::vector<hmcl::localization_status_t>& status) {
  if (status.empty()) return std::nullopt;
  hmcl::eval::FilterStats f;
  std::vector<double> ms, neff;
  for (const auto& s : status) {
    ms.push_back(s.update_ms);
    neff.push_back(s.effective_sample_size);
    ++f.modes[modeName(s.mode)];
  }
  f.updates = status.size();
  f.update_ms = hmcl::eval::computeStats(ms);
  f.effective_sample_size = hmcl::eval::computeStats(neff);
  f.num_particles = status.back().num_particles;
  return f;
}

// The nearest pose in time (a trajectory's end when t lies outside it).
std::optional<StampedPose> nearest(const Trajectory& t, int64_t utime) {
  if (t.empty()) return std::nullopt;
  if (auto p = t.interpolate(utime)) return p;
  return utime < t.front().utime ? t.front() : t.back();
}

// ODOMETRY + GROUND_TRUTH without POSE_ESTIMATE: the odometry's drift alone.
int runOdometryOnly(const Options& opt, const hmcl::eval::ResultLog& log, const hmcl::Channels& channels,
                    const hmcl::eval::EvaluationParams& params) {
  const Trajectory truth(log.truth), odometry(log.odometry);
  const hmcl::eval::OdometryDrift drift = [&] {
    try {
      return hmcl::eval::odometryDrift(odometry, truth, params);
    } catch (const hmcl::eval::EvalError& e) {
      throw std::runtime_error(opt.log + ": " + channels.odometry + " vs " + channels.ground_truth + ": " + e.what());
    }
  }();
  const std::filesystem::path dir(opt.report);
  std::filesystem::create_directories(dir);
  const std::string summary = hmcl::eval::formatOdometrySummary(drift, opt.log);
  std::ofstream(dir / "summary.txt") << summary;
  YAML::Emitter y;
  y.SetDoublePrecision(7);
  const hmcl::eval::PoseError& last = drift.errors.rows.back().error;
  y << YAML::Comment("hmcl-eval odometry-only summary. Units: m, rad, s.") << YAML::BeginMap << YAML::Key << "log"
    << YAML::Value << opt.log << YAML::Key << "odometry_only" << YAML::Value << true << YAML::Key << "duration_s"
    << YAML::Value << drift.errors.duration_s << YAML::Key << "distance_m" << YAML::Value << drift.distance_m
    << YAML::Key << "xy_drift_per_m" << YAML::Value << drift.xy_per_m << YAML::Key << "yaw_drift_per_m" << YAML::Value
    << drift.yaw_per_m << YAML::Key << "final_error" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
    << "xy" << YAML::Value << last.xy << YAML::Key << "z" << YAML::Value << last.z << YAML::Key << "yaw"
    << YAML::Value << last.yaw << YAML::EndMap << YAML::EndMap;
  std::ofstream(dir / "summary.yaml") << y.c_str() << "\n";
  hmcl::eval::writeTum((dir / "ground_truth.tum").string(), truth,
                       {"hmcl-eval: " + channels.ground_truth + " of " + opt.log + ", torso in map"});
  if (!opt.quiet) std::cout << summary << "  wrote: summary.txt summary.yaml ground_truth.tum in " << dir.string() << "\n";
  return hmcl::kExitOk;
}

int run(const Options& opt) {
  hmcl::requireLcmLog(opt.log);
  for (const char* name : {"errors.csv", "summary.yaml", "summary.txt", "estimate.tum", "ground_truth.tum",
                           "odometry.tum", "trajectory.png", "errors.png", "particles.png"})
    hmcl::refuseOutputOverInputs((std::filesystem::path(opt.report) / name).string(), {opt.log, opt.map, opt.config});
  hmcl::refuseOutputOverInputs(opt.append_csv, {opt.log, opt.map, opt.config});
  const hmcl::Config config = hmcl::loadConfig(opt.config, opt.overrides);
  const hmcl::Channels channels = hmcl::Channels::fromConfig(config);
  // Only the eval section is hmcl-eval's: the file may be a whole localizer config.
  const hmcl::Config eval_config = config.sectionOrEmpty("eval");
  auto choose = [&](const std::string& option, auto command_line, auto from_config) {
    return opt.given.count(option) ? command_line : from_config;
  };
  hmcl::eval::EvaluationParams params;
  params.convergence_xy = choose("--convergence-xy", opt.convergence_xy,
                                 eval_config.getInRange<double>("convergence_xy", 1e-6, 1e6, opt.convergence_xy));
  params.tracking_xy = choose("--tracking-xy", opt.tracking_xy,
                              eval_config.getInRange<double>("tracking_xy", 1e-6, 1e6, opt.tracking_xy));
  const double max_gap_s =
      choose("--max-gap", opt.max_gap_s, eval_config.getInRange<double>("max_gap_s", 1e-6, 1e9, opt.max_gap_s));
  params.max_gap_us = static_cast<int64_t>(std::llround(1e6 * max_gap_s));
  const int snapshots =
      choose("--snapshots", opt.snapshots, eval_config.getInRange<int>("particle_snapshots", 0, 12, opt.snapshots));
  std::vector<double> band = eval_config.has("floor_band") ? eval_config.getVector("floor_band", 2)
                                                           : std::vector<double>{opt.floor_min, opt.floor_max};
  if (opt.given.count("--floor-min")) band[0] = opt.floor_min;
  if (opt.given.count("--floor-max")) band[1] = opt.floor_max;
  const double truth_sigma_xy = choose("--truth-sigma-xy", opt.truth_sigma_xy,
                                       eval_config.getInRange<double>("truth_sigma_xy", 0.0, 100.0, opt.truth_sigma_xy));
  const double truth_sigma_yaw = choose(
      "--truth-sigma-yaw", opt.truth_sigma_yaw, eval_config.getInRange<double>("truth_sigma_yaw", 0.0, M_PI, opt.truth_sigma_yaw));
  eval_config.requireAllKeysUsed();

  hmcl::eval::ResultLog log = hmcl::eval::readResultLog(opt.log, channels, !opt.quiet);
  for (const auto& s : log.status) log.annotations.mode[s.utime] = modeName(s.mode);
  log.annotations.truth_sigma_xy = truth_sigma_xy, log.annotations.truth_sigma_yaw = truth_sigma_yaw;
  if (log.truth.empty())
    throw hmcl::UnusableInputError("no " + channels.ground_truth + " messages in " + opt.log + " (" + channelsSeen(log) +
                             ")");
  if (log.estimates.empty() && !log.odometry.empty()) return runOdometryOnly(opt, log, channels, params);
  if (log.estimates.empty())
    throw hmcl::UnusableInputError("no " + channels.pose_estimate + " messages in " + opt.log + " (" + channelsSeen(log) +
                             ")");
  const Trajectory estimate(log.estimates), truth(log.truth), odometry(log.odometry);
  if (!opt.quiet && log.odometry.empty())
    std::cerr << "hmcl-eval: no " << channels.odometry << " messages in " << opt.log << ": no odometry comparison\n";

  const hmcl::eval::EvaluationResult result = [&] {
    try {
      hmcl::eval::EvaluationResult r = hmcl::eval::evaluate(estimate, truth, odometry, params);
      hmcl::eval::annotate(r, log.annotations);
      return r;
    } catch (const hmcl::eval::EvalError& e) {
      throw std::runtime_error(opt.log + ": " + channels.pose_estimate + " vs " + channels.ground_truth + ": " +
                               e.what());
    }
  }();

  const std::filesystem::path dir(opt.report);
  std::filesystem::create_directories(dir);
  hmcl::eval::RunInfo info;
  info.log_path = opt.log;
  info.map_path = opt.map;
  info.label = opt.label;
  info.command = opt.command;
  info.filter = filterStats(log.status);
  info.particle_messages = log.particles.size();
  info.global_start = !log.status.empty() && log.status.front().mode == hmcl::localization_status_t::GLOBAL;

  hmcl::eval::writeErrorsCsv((dir / "errors.csv").string(), result);
  hmcl::eval::writeTum((dir / "estimate.tum").string(), estimate,
                       {"hmcl-eval: " + channels.pose_estimate + " of " + opt.log + ", torso in map"});
  hmcl::eval::writeTum((dir / "ground_truth.tum").string(), truth,
                       {"hmcl-eval: " + channels.ground_truth + " of " + opt.log + ", torso in map"});
  info.outputs = {"errors.csv", "summary.yaml", "summary.txt", "estimate.tum", "ground_truth.tum"};
  if (result.has_odometry) {
    const Eigen::Vector3d t = result.map_from_odom.translation();
    const Eigen::Vector3d rpy = hmcl::geometry::rollPitchYaw(result.map_from_odom.rotation());
    char how[320];
    std::snprintf(how, sizeof how,
                  "aligned to map with T_map_odom = GT(t0)*odo(t0)^-1, t0 = utime %lld, T_map_odom x y z roll pitch "
                  "yaw = %.6f %.6f %.6f %.6f %.6f %.6f",
                  static_cast<long long>(result.alignment_utime), t.x(), t.y(), t.z(), rpy[0], rpy[1], rpy[2]);
    hmcl::eval::writeTum((dir / "odometry.tum").string(), result.odometry_in_map,
                         {"hmcl-eval: " + channels.odometry + " of " + opt.log + ", torso " + how});
    info.outputs.push_back("odometry.tum");
  }

  if (!opt.no_plots) {
    hmcl::eval::PlotInputs plot;
    plot.title = std::filesystem::path(opt.log).filename().string() + (opt.label.empty() ? "" : " [" + opt.label + "]");
    plot.result = &result;
    plot.truth = &truth;
    plot.convergence_xy = params.convergence_xy;
    if (!opt.map.empty()) {
      const hmcl::map::OccupancyMap map = hmcl::map::OccupancyMap::load(opt.map);
      // Heights are above the floor the robot starts on: ground-truth torso minus its height.
      double floor_z = 0;
      if (result.has_odometry) {
        const StampedPose& first = result.rows.front().truth;
        const auto it = std::lower_bound(log.odometry.begin(), log.odometry.end(), first.utime,
                                         [](const StampedPose& p, int64_t t) { return p.utime < t; });
        const size_t k = std::min<size_t>(static_cast<size_t>(it - log.odometry.begin()), log.odometry.size() - 1);
        floor_z = first.position.z() - log.torso_heights[k];
      }
      plot.floor = hmcl::eval::floorPlan(map.occupiedPoints(), map.resolution(), floor_z + band[0], floor_z + band[1]);
    }
    for (size_t i : hmcl::eval::pickSnapshots(log.particles.size(), static_cast<size_t>(snapshots))) {
      hmcl::eval::ParticleSnapshot s = log.particles[i];
      s.truth = truth.interpolate(s.utime, params.max_gap_us);
      // A cloud followed by another of the same utime was published before that update's
      // correction (hmcl-localize --global: the initial spread): no estimate existed yet.
      s.before_first_correction = i + 1 < log.particles.size() && log.particles[i + 1].utime == s.utime;
      if (!s.before_first_correction) s.estimate = nearest(estimate, s.utime);
      plot.snapshots.push_back(std::move(s));
    }
    for (const std::string& png : hmcl::eval::writePlots(dir.string(), plot)) info.outputs.push_back(png);
  }

  const std::string summary = hmcl::eval::formatSummary(result, params, info);
  hmcl::eval::writeSummaryYaml((dir / "summary.yaml").string(), result, params, info);
  std::ofstream(dir / "summary.txt") << summary;
  if (!opt.append_csv.empty()) hmcl::eval::appendRunCsv(opt.append_csv, result, info);
  if (!opt.quiet) std::cout << summary << "  in " << dir.string() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "hmcl-eval: errors of a localization result log (POSE_ESTIMATE, ODOMETRY, GROUND_TRUTH, PARTICLES,\n"
      "LOCALIZATION_STATUS) against ground truth; a log with ODOMETRY + GROUND_TRUTH only scores the\n"
      "odometry's drift (xy and yaw per metre, final error). Writes errors.csv, summary.yaml, summary.txt,\n"
      "estimate.tum, ground_truth.tum, odometry.tum (aligned to the map), trajectory.png, errors.png\n"
      "and particles.png into the report directory.",
      "hmcl-eval"};
  Options opt;
  app.add_option("--log", opt.log, "Result log (.lcmlog) with estimates and ground truth")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--report", opt.report, "Directory for the outputs (created)")->required();
  app.add_option("--map", opt.map, "Map (.bt/.ot/.pcd/.ply) whose floor plan the top views are drawn over")
      ->check(CLI::ExistingFile);
  app.add_option("--config", opt.config,
                 "YAML with an optional channels: section and eval: section "
                 "(convergence_xy, tracking_xy, max_gap_s, particle_snapshots, floor_band, truth_sigma_xy, "
                 "truth_sigma_yaw)")
      ->check(CLI::ExistingFile);
  app.add_option("--label", opt.label, "Free text shown in plot titles and the summary (e.g. the configuration)");
  app.add_option("--convergence-xy", opt.convergence_xy, "Converged once the xy error stays below this [m]")
      ->capture_default_str();
  app.add_option("--tracking-xy", opt.tracking_xy, "An estimate is within (tracking) below this xy error [m]")
      ->capture_default_str();
  app.add_option("--max-gap", opt.max_gap_s, "Do not interpolate across ground-truth gaps longer than this [s]")
      ->capture_default_str();
  app.add_option("--snapshots", opt.snapshots, "Particle-cloud snapshots to draw (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0, 12));
  app.add_option("--floor-min", opt.floor_min, "Floor plan: lowest height above the start floor [m]")
      ->capture_default_str();
  app.add_option("--floor-max", opt.floor_max, "Floor plan: highest height above the start floor [m]")
      ->capture_default_str();
  app.add_option("--truth-sigma-xy", opt.truth_sigma_xy,
                 "The ground truth's own error (std. dev. in x and y) [m], added to the reported covariances for "
                 "the consistency figures (0: the truth is exact, e.g. motion capture or the simulator)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--truth-sigma-yaw", opt.truth_sigma_yaw, "The same for yaw [rad]")
      ->capture_default_str()
      ->check(CLI::Range(0.0, M_PI));
  app.add_option("--append-csv", opt.append_csv,
                 "Append this run's one-line summary to a CSV (header when new), for experiment tables");
  app.add_flag("--no-plots", opt.no_plots, "Skip the PNG plots (no gnuplot needed)");
  app.add_flag("-q,--quiet", opt.quiet, "No progress and no summary on the terminal (files only)");
  hmcl::addSetOption(app, opt.sets);
  if (const std::optional<int> ended = hmcl::parseCommandLine(app, argc, argv)) return *ended;
  for (int i = 0; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool plain = !arg.empty() && arg.find_first_not_of(
                                           "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                           "0123456789-_=./,:+") == std::string::npos;
    opt.command += (i ? " " : "") + (plain ? arg : "'" + arg + "'");
  }
  for (const char* name : {"--convergence-xy", "--tracking-xy", "--max-gap", "--snapshots", "--floor-min", "--floor-max",
                           "--truth-sigma-xy", "--truth-sigma-yaw"})
    if (app.count(name) > 0) opt.given.insert(name);
  try {
    opt.overrides = hmcl::parseCommandLineOverrides(
        app, opt.sets,
        {{"--convergence-xy", "eval.convergence_xy"}, {"--tracking-xy", "eval.tracking_xy"},
         {"--max-gap", "eval.max_gap_s"},
         {"--snapshots", "eval.particle_snapshots"}, {"--floor-min", "eval.floor_band"},
         {"--floor-max", "eval.floor_band"}, {"--truth-sigma-xy", "eval.truth_sigma_xy"},
         {"--truth-sigma-yaw", "eval.truth_sigma_yaw"}});
    return run(opt);
  } catch (const std::exception& e) {
    std::cerr << "hmcl-eval: error: " << e.what() << "\n";
    return hmcl::exitCodeOf(e);
  }
}
