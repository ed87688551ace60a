// hmcl-calibrate: offline Ceres calibration of the odometry drift matrix M and the motion noise
// from logs with ODOMETRY (or JOINT_STATE) and GROUND_TRUTH; writes the localization's `motion:`
// section and a report.
//
//   hmcl-calibrate --log a.lcmlog [--log b.lcmlog ...] [--holdout c.lcmlog ...] --out CALIB.yaml
//                  [--report DIR] [--config config/calibration/calibration.yaml]
#include "log_input.hpp"

#include "hmcl/calibration/drift_calibration.hpp"
#include "hmcl/calibration/evaluation.hpp"
#include "hmcl/calibration/increments.hpp"
#include "hmcl/calibration/report.hpp"
#include "hmcl/core/channels.hpp"
#include "hmcl/core/config.hpp"
#include "hmcl/core/config_overrides.hpp"
#include "hmcl/core/data_paths.hpp"
#include "hmcl/core/exit_codes.hpp"
#include "hmcl/core/log_sniff.hpp"
#include "hmcl/core/output_file.hpp"

#include <glog/logging.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace {

using namespace hmcl::calibration;

std::string percent(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f %%", 100 * v);
  return b;
}

std::string metricsLine(const DriftMetrics& before, const DriftMetrics& after) {
  std::ostringstream s;
  s << "drift per metre xy " << percent(before.translation_drift_per_m) << " -> "
    << percent(after.translation_drift_per_m) << ", yaw " << before.drift_per_m.z() << " -> " << after.drift_per_m.z()
    << " rad/m";
  return s.str();
}

std::vector<Increment> concatenate(const std::vector<RunIncrements>& runs, int skip = -1) {
  std::vector<Increment> all;
  for (size_t i = 0; i < runs.size(); ++i)
    if (static_cast<int>(i) != skip) all.insert(all.end(), runs[i].increments.begin(), runs[i].increments.end());
  return all;
}

}  // namespace

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_minloglevel = google::GLOG_ERROR;  // Ceres' line-search chatter is not for users

  CLI::App app{
      "Offline calibration of the odometry drift matrix M (x'_t = x'_{t-1} + M u'_t on x, y, yaw: u'_t is the "
      "odometry increment in the torso frame) and of the motion noise against ground truth, with Ceres. Writes "
      "the `motion:` section the localization includes."};
  std::vector<std::string> logs, holdouts;
  std::string out, report_dir, config_path, odometry_config, form, loss, segmentation;
  std::vector<std::string> sets;
  app.add_option("--log", logs, "log with ODOMETRY (or JOINT_STATE) and GROUND_TRUTH to fit on (repeatable)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--holdout", holdouts, "log only to test the result on (repeatable)")->check(CLI::ExistingFile);
  app.add_option("--out", out, "calibration YAML to write (the localization's motion: section)")->required();
  app.add_option("--report", report_dir, "folder for report.md, report.yaml and trajectory plots");
  app.add_option("--config", config_path, "calibration settings (config/calibration/calibration.yaml)")
      ->check(CLI::ExistingFile);
  app.add_option("--odometry-config", odometry_config,
                 "robot + odometry config for logs without ODOMETRY (overrides calibration.odometry_config; "
                 "default: config/robots/nao/odometry.yaml of the installed data)");
  hmcl::addSetOption(app, sets);
  app.add_option("--form", form, "drift matrix form (overrides calibration.fit.form)")
      ->check(CLI::IsMember({"full", "planar", "diagonal"}));
  app.add_option("--loss", loss, "robust loss (overrides calibration.fit.loss)")
      ->check(CLI::IsMember({"huber", "cauchy", "none"}));
  app.add_option("--segmentation", segmentation, "increments per distance, step or time window")
      ->check(CLI::IsMember({"distance", "step", "time"}));
  if (const std::optional<int> ended = hmcl::parseCommandLine(app, argc, argv)) return *ended;

  try {
    std::vector<std::string> inputs = logs;
    inputs.insert(inputs.end(), holdouts.begin(), holdouts.end());
    for (const auto& log : inputs) hmcl::requireLcmLog(log);
    inputs.push_back(config_path);
    inputs.push_back(odometry_config);
    hmcl::refuseOutputOverInputs(out, inputs);
    for (const char* name : {"report.md", "report.yaml"})
      if (!report_dir.empty()) hmcl::refuseOutputOverInputs((std::filesystem::path(report_dir) / name).string(), inputs);
    const std::vector<hmcl::ConfigOverride> overrides = hmcl::parseCommandLineOverrides(
        app, sets,
        {{"--odometry-config", "calibration.odometry_config"}, {"--form", "calibration.fit.form"},
         {"--loss", "calibration.fit.loss"}, {"--segmentation", "calibration.segmentation.mode"}});
    const hmcl::Config config = hmcl::loadConfig(config_path, overrides);
    const hmcl::Config section = config.sectionOrEmpty("calibration");
    const hmcl::Channels channels = hmcl::Channels::fromConfig(config);
    SegmentationParams seg = SegmentationParams::fromConfig(section.sectionOrEmpty("segmentation"));
    FitParams fit = FitParams::fromConfig(section.sectionOrEmpty("fit"));
    if (section.has("odometry_config") && app.count("--odometry-config") == 0)
      odometry_config = section.getPath("odometry_config");
    if (odometry_config.empty()) odometry_config = hmcl::dataFile("config/robots/nao/odometry.yaml");
    config.requireAllKeysUsed();
    if (!form.empty())
      fit.form = form == "planar" ? DriftForm::Planar : form == "diagonal" ? DriftForm::Diagonal : DriftForm::Full;
    if (!loss.empty())
      fit.loss = loss == "huber" ? RobustLoss::Huber : loss == "none" ? RobustLoss::None : RobustLoss::Cauchy;
    if (!segmentation.empty())
      seg.mode = segmentation == "step"   ? SegmentationParams::Mode::Step
                 : segmentation == "time" ? SegmentationParams::Mode::Time
                                          : SegmentationParams::Mode::Distance;

    CalibrationReport report;
    report.segmentation = seg;
    report.fit = fit;
    const auto load = [&](const std::vector<std::string>& paths) {
      std::vector<RunIncrements> runs;
      for (const auto& path : paths) {
        const LogInput input = readCalibrationLog(path, channels, odometry_config);
        RunIncrements run = cutIncrements(input.odometry, input.truth, seg, path);
        for (const auto& n : input.notes) report.notes.push_back(n);
        if (run.without_truth)
          report.notes.push_back(path + ": " + std::to_string(run.without_truth) + " increments without " +
                                 channels.ground_truth + " around them (gaps over " +
                                 std::to_string(seg.max_truth_gap_s) + " s or outside the truth's time span) skipped");
        if (run.jumps) {
          report.notes.push_back(path + ": " + std::to_string(run.jumps) +
                                 " increments left out as ground-truth jumps (truth and odometry differ by more than " +
                                 std::to_string(seg.max_error_translation) + " m or " +
                                 std::to_string(seg.max_error_rotation) + " rad)");
          for (const auto& e : run.jump_examples) report.notes.push_back("  " + e);
        }
        if (run.increments.empty())
          report.notes.push_back(path + ": no increments overlap " + channels.ground_truth +
                                 " (check the time stamps)");
        std::cerr << "hmcl-calibrate: " << path << ": " << input.odometry.size() << " odometry"
                  << (input.odometry_computed ? " (computed)" : "") << ", " << input.truth.size() << " ground truth, "
                  << run.increments.size() << " increments\n";
        runs.push_back(std::move(run));
      }
      return runs;
    };
    const std::vector<RunIncrements> fit_runs = load(logs);
    const std::vector<RunIncrements> holdout_runs = load(holdouts);

    // Input problems first: they may be why there is too little to calibrate.
    for (const auto& n : report.notes) std::cerr << "hmcl-calibrate: note: " << n << "\n";
    const std::vector<Increment> all = concatenate(fit_runs);
    report.result = calibrate(all, fit);
    const CalibrationResult& r = report.result;
    for (const auto& run : fit_runs) report.runs.push_back(evaluateRun(run, r.drift_matrix, false));
    for (const auto& run : holdout_runs) report.runs.push_back(evaluateRun(run, r.drift_matrix, true));
    if (fit_runs.size() >= 2) {
      for (size_t i = 0; i < fit_runs.size(); ++i) {
        const auto others = concatenate(fit_runs, static_cast<int>(i));
        if (others.size() < 10 || fit_runs[i].increments.empty()) continue;
        CrossValidationFold fold;
        fold.held_out_name = fit_runs[i].name;
        fold.drift_matrix = calibrate(others, fit).drift_matrix;
        fold.before = evaluateDrift(fit_runs[i].increments, Eigen::Matrix3d::Identity());
        fold.after = evaluateDrift(fit_runs[i].increments, fold.drift_matrix);
        report.cross_validation.push_back(fold);
      }
    }

    std::vector<std::string> comment = {
        "hmcl-calibrate output: include it from a localization config (it sets only motion:).", "Fitted on:"};
    for (const auto& l : logs) comment.push_back("  " + std::filesystem::path(l).filename().string());
    std::ostringstream seg_text;
    seg_text << r.increments << " increments, " << modeName(seg.mode) << " segmentation";
    if (seg.mode == SegmentationParams::Mode::Distance)
      seg_text << " (" << seg.min_distance << " m / " << seg.min_rotation << " rad: noise is per update of that size)";
    comment.push_back(seg_text.str() + "; " + formName(fit.form) + " form, " + lossName(fit.loss) + " loss.");
    hmcl::OutputFile out_file(out);
    writeMotionYaml(out_file.tempPath(), r, comment);
    out_file.commit();

    std::cerr << "hmcl-calibrate: M =\n" << r.drift_matrix << "\nhmcl-calibrate: A =\n" << r.noise_matrix << "\n";
    for (const auto& w : r.warnings) std::cerr << "hmcl-calibrate: warning: " << w << "\n";
    for (const auto& run : report.runs)
      std::cerr << "hmcl-calibrate: " << run.run.name << (run.held_out ? " (held out)" : " (in-sample: fitted on it)")
                << ": "
                << metricsLine(run.before, run.after) << "\n";
    if (!report_dir.empty()) {
      const auto pngs = writeReport(report_dir, report);
      std::cerr << "hmcl-calibrate: report in " << report_dir << "/report.md (" << pngs.size() << " plots)\n";
    }
    std::vector<DriftMetrics> before, after;
    for (const auto& run : report.runs) before.push_back(run.before), after.push_back(run.after);
    std::cerr << "hmcl-calibrate: wrote " << out << ": " << r.increments << " increments from " << logs.size()
              << " log(s), " << (holdouts.empty() ? "in-sample " : "in-sample and held-out logs together, ")
              << metricsLine(combineMetrics(before), combineMetrics(after)) << "\n";
    return hmcl::kExitOk;
  } catch (const std::exception& e) {
    std::cerr << "hmcl-calibrate: error: " << e.what() << "\n";
    return hmcl::exitCodeOf(e);
  }
}
