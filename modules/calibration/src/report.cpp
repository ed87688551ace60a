#include "hmcl/calibration/report.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace hmcl::calibration {

namespace fs = std::filesystem;

namespace {

std::string num(double v, int digits = 6) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}

std::string matrixFlow(const Eigen::Matrix3d& m) {
  std::string s = "[";
  for (int i = 0; i < 3; ++i) {
    s += std::string(i ? ", " : "") + "[";
    for (int j = 0; j < 3; ++j) s += std::string(j ? ", " : "") + num(m(i, j));
    s += "]";
  }
  return s + "]";
}

void writeFile(const fs::path& path, const std::string& text) {
  if (path.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
  }
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error(path.string() + ": cannot write file");
}

void emitVector(YAML::Emitter& y, const Eigen::Vector3d& v) {
  y << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z() << YAML::EndSeq;
}

void emitMatrix(YAML::Emitter& y, const Eigen::Matrix3d& m) {
  y << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i) emitVector(y, m.row(i).transpose());
  y << YAML::EndSeq;
}

void emitMetrics(YAML::Emitter& y, const DriftMetrics& m) {
  y << YAML::BeginMap;
  y << YAML::Key << "drift_per_m" << YAML::Value;
  emitVector(y, m.drift_per_m);
  y << YAML::Key << "translation_drift_per_m" << YAML::Value << m.translation_drift_per_m;
  y << YAML::Key << "rms_error_per_m" << YAML::Value;
  emitVector(y, m.rms_error_per_m);
  y << YAML::Key << "final_error" << YAML::Value;
  emitVector(y, m.final_error);
  y << YAML::EndMap;
}

std::string metricsRow(const std::string& label, const DriftMetrics& m) {
  std::ostringstream s;
  s << "| " << label << " | " << num(m.distance, 4) << " | " << num(100 * m.drift_per_m.x(), 3) << " | "
    << num(100 * m.drift_per_m.y(), 3) << " | " << num(m.drift_per_m.z(), 3) << " | "
    << num(100 * m.translation_drift_per_m, 3) << " | " << num(100 * m.rms_error_per_m.x(), 3) << " | "
    << num(100 * m.rms_error_per_m.y(), 3) << " | " << num(m.rms_error_per_m.z(), 3) << " |\n";
  return s.str();
}

const char* kMetricsHeader =
    "| run | distance [m] | drift x [%] | drift y [%] | drift yaw [rad/m] | drift xy [%] | RMS x [%/m] | RMS y [%/m] | "
    "RMS yaw [rad/m] |\n|---|---|---|---|---|---|---|---|---|\n";

std::string safeName(const std::string& name) {
  std::string s = fs::path(name).stem().string();
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return s.empty() ? "run" : s;
}

}  // namespace

std::string motionYaml(const CalibrationResult& r, const std::vector<std::string>& comment) {
  std::ostringstream s;
  for (const auto& line : comment) s << "# " << line << "\n";
  s << "# Drift matrix M: calibrated planar increment u'' = M u', u' = (dx, dy, dyaw) of the odometry\n"
    << "# increment in the torso frame; noise sigma = A |u''| per update (localization motion model).\n";
  if (r.covariance_ok) s << "# Standard deviations of M (ceres::Covariance): " << matrixFlow(r.drift_stddev) << "\n";
  for (const auto& m : r.identifiability.messages) s << "# " << m << "\n";
  s << "motion:\n"
    << "  drift_matrix: " << matrixFlow(r.drift_matrix) << "\n"
    << "  noise_matrix: " << matrixFlow(r.noise_matrix) << "\n"
    << "  z_noise_per_m: " << num(r.z_noise_per_m) << "\n"
    << "  roll_noise_per_m: " << num(r.roll_noise_per_m) << "\n"
    << "  pitch_noise_per_m: " << num(r.pitch_noise_per_m) << "\n";
  return s.str();
}

void writeMotionYaml(const std::string& path, const CalibrationResult& result,
                     const std::vector<std::string>& comment) {
  writeFile(path, motionYaml(result, comment));
}

RunEvaluation evaluateRun(const RunIncrements& run, const Eigen::Matrix3d& drift_matrix, bool held_out) {
  RunEvaluation e;
  e.run = run;
  e.held_out = held_out;
  e.before = evaluateDrift(run.increments, Eigen::Matrix3d::Identity());
  e.after = evaluateDrift(run.increments, drift_matrix);
  return e;
}

std::vector<std::string> writeReport(const std::string& dir, const CalibrationReport& report) {
  const fs::path base(dir);
  std::error_code ec;
  fs::create_directories(base, ec);
  if (!fs::is_directory(base)) throw std::runtime_error(dir + ": cannot create the report folder");
  const CalibrationResult& r = report.result;

  // Plots: ground truth, odometry and calibrated odometry, all started at the true start pose.
  std::vector<std::string> pngs;
  std::vector<std::string> plot_notes;
  for (size_t i = 0; i < report.runs.size(); ++i) {
    const RunEvaluation& run = report.runs[i];
    if (run.run.increments.empty()) continue;
    const std::string stem = "trajectory_" + std::to_string(i) + "_" + safeName(run.run.name);
    const auto truth = deadReckon(run.run.increments, r.drift_matrix, true, run.run.truth_start);
    const auto odo = deadReckon(run.run.increments, Eigen::Matrix3d::Identity(), false, run.run.truth_start);
    const auto cal = deadReckon(run.run.increments, r.drift_matrix, false, run.run.truth_start);
    std::ostringstream data;
    data << "# truth_x truth_y odometry_x odometry_y calibrated_x calibrated_y\n";
    for (size_t k = 0; k < truth.size(); ++k)
      data << truth[k].x() << ' ' << truth[k].y() << ' ' << odo[k].x() << ' ' << odo[k].y() << ' ' << cal[k].x() << ' '
           << cal[k].y() << '\n';
    writeFile(base / (stem + ".dat"), data.str());
    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,750 font ',11'\n"
       << "set output '" << stem << ".png'\n"
       << "set title \"" << safeName(run.run.name) << (run.held_out ? " (held out)" : " (fitted)") << ": drift xy "
       << num(100 * run.before.translation_drift_per_m, 3) << " % -> "
       << num(100 * run.after.translation_drift_per_m, 3) << " %, yaw " << num(run.before.drift_per_m.z(), 3) << " -> "
       << num(run.after.drift_per_m.z(), 3) << " rad/m\" noenhanced\n"
       << "set xlabel 'x [m] (map)'\nset ylabel 'y [m] (map)'\nset size ratio -1\nset grid\nset key outside bottom "
          "center horizontal\n"
       << "plot '" << stem << ".dat' using 1:2 with lines lw 2 lc rgb '#000000' title 'ground truth', \\\n"
       << "     '' using 3:4 with lines lw 2 lc rgb '#d62728' title 'odometry', \\\n"
       << "     '' using 5:6 with lines lw 2 lc rgb '#1f77b4' title 'calibrated odometry'\n";
    writeFile(base / (stem + ".gp"), gp.str());
    const std::string command = "cd '" + base.string() + "' && gnuplot '" + stem + ".gp' > '" + stem + ".log' 2>&1";
    if (std::system(command.c_str()) == 0 && fs::exists(base / (stem + ".png"))) {
      pngs.push_back((base / (stem + ".png")).string());
    } else {
      plot_notes.push_back("gnuplot failed for " + stem + ".gp (see " + stem + ".log); the data is in " + stem +
                           ".dat");
    }
  }

  std::vector<DriftMetrics> fitted_before, fitted_after, held_before, held_after, cv_before, cv_after;
  for (const auto& run : report.runs) {
    (run.held_out ? held_before : fitted_before).push_back(run.before);
    (run.held_out ? held_after : fitted_after).push_back(run.after);
  }
  for (const auto& fold : report.cross_validation) cv_before.push_back(fold.before), cv_after.push_back(fold.after);

  // report.yaml
  YAML::Emitter y;
  y.SetDoublePrecision(7);
  y << YAML::BeginMap;
  y << YAML::Key << "increments" << YAML::Value << r.increments;
  y << YAML::Key << "segmentation" << YAML::Value << modeName(report.segmentation.mode);
  y << YAML::Key << "form" << YAML::Value << formName(r.form);
  y << YAML::Key << "loss" << YAML::Value << lossName(report.fit.loss);
  y << YAML::Key << "drift_matrix" << YAML::Value;
  emitMatrix(y, r.drift_matrix);
  y << YAML::Key << "drift_stddev" << YAML::Value;
  emitMatrix(y, r.drift_stddev);
  y << YAML::Key << "covariance_ok" << YAML::Value << r.covariance_ok;
  y << YAML::Key << "noise_matrix" << YAML::Value;
  emitMatrix(y, r.noise_matrix);
  y << YAML::Key << "z_noise_per_m" << YAML::Value << r.z_noise_per_m;
  y << YAML::Key << "roll_noise_per_m" << YAML::Value << r.roll_noise_per_m;
  y << YAML::Key << "pitch_noise_per_m" << YAML::Value << r.pitch_noise_per_m;
  y << YAML::Key << "identifiable_columns" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (bool b : r.identifiability.column_identifiable) y << b;
  y << YAML::EndSeq;
  y << YAML::Key << "unidentifiable_entries" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int c = 0; c < 3; ++c)
    if (!r.identifiability.column_identifiable[c])
      for (int row = 0; row < 3; ++row) y << ("M[" + std::to_string(row) + "][" + std::to_string(c) + "]");
  y << YAML::EndSeq;
  y << YAML::Key << "coherent_motion" << YAML::Value;
  emitVector(y, r.identifiability.coherent_motion);
  y << YAML::Key << "ceres" << YAML::Value << r.ceres_summary;
  y << YAML::Key << "converged" << YAML::Value << r.converged;
  y << YAML::Key << "runs" << YAML::Value << YAML::BeginSeq;
  for (const auto& run : report.runs) {
    y << YAML::BeginMap << YAML::Key << "name" << YAML::Value << run.run.name;
    y << YAML::Key << "held_out" << YAML::Value << run.held_out;
    y << YAML::Key << "increments" << YAML::Value << run.run.increments.size();
    y << YAML::Key << "jumps" << YAML::Value << run.run.jumps;
    y << YAML::Key << "distance" << YAML::Value << run.before.distance;
    y << YAML::Key << "before" << YAML::Value;
    emitMetrics(y, run.before);
    y << YAML::Key << "after" << YAML::Value;
    emitMetrics(y, run.after);
    y << YAML::EndMap;
  }
  y << YAML::EndSeq;
  const auto emitGroup = [&](const char* key, const std::vector<DriftMetrics>& before,
                             const std::vector<DriftMetrics>& after) {
    if (before.empty()) return;
    y << YAML::Key << key << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "before" << YAML::Value;
    emitMetrics(y, combineMetrics(before));
    y << YAML::Key << "after" << YAML::Value;
    emitMetrics(y, combineMetrics(after));
    y << YAML::EndMap;
  };
  emitGroup("fitted", fitted_before, fitted_after);
  emitGroup("held_out", held_before, held_after);
  emitGroup("cross_validation", cv_before, cv_after);
  y << YAML::Key << "warnings" << YAML::Value << YAML::BeginSeq;
  for (const auto& w : r.warnings) y << w;
  for (const auto& n : report.notes) y << n;
  for (const auto& n : plot_notes) y << n;
  y << YAML::EndSeq;
  y << YAML::EndMap;
  writeFile(base / "report.yaml", std::string(y.c_str()) + "\n");

  // report.md
  std::ostringstream md;
  md << "# hmcl-calibrate report\n\n";
  md << r.increments << " increments (" << modeName(report.segmentation.mode) << " segmentation) from "
     << fitted_before.size() << " fitted log(s); " << held_before.size() << " held-out log(s).\n\n";
  md << "## Drift matrix M (" << formName(r.form) << " form, " << lossName(report.fit.loss) << " loss)\n\n";
  md << "| | dx | dy | dyaw |\n|---|---|---|---|\n";
  const char* rows[3] = {"x", "y", "yaw"};
  for (int i = 0; i < 3; ++i) {
    md << "| " << rows[i] << " |";
    for (int j = 0; j < 3; ++j) {
      md << " " << num(r.drift_matrix(i, j), 5);
      if (!r.estimated(i, j))
        md << " (fixed)";
      else if (r.covariance_ok)
        md << " ± " << num(r.drift_stddev(i, j), 2);
      md << " |";
    }
    md << "\n";
  }
  md << "\n";
  for (const auto& m : r.identifiability.messages) md << "- " << m << "\n";
  md << "\n## Motion noise (per update, sigma = A |M u'|)\n\n";
  md << "A = " << matrixFlow(r.noise_matrix) << "\n\n";
  md << "z: " << num(r.z_noise_per_m, 3) << " m/m, roll: " << num(r.roll_noise_per_m, 3)
     << " rad/m, pitch: " << num(r.pitch_noise_per_m, 3) << " rad/m; " << r.noise_outliers << " increments beyond "
     << report.fit.outlier_sigma << " sigma left out of the noise fit.\n\n";
  md << "## Ceres\n\n"
     << r.ceres_summary << "\n\n"
     << r.robust_downweighted << " increments beyond the " << lossName(report.fit.loss) << " scale ("
     << report.fit.loss_scale << " sigma).\n\n";
  md << "## Drift per metre, before -> after\n\n"
     << "Drift: end-pose error over the distance walked (x, y: the axes of the torso frame at the true end pose). "
        "RMS: over every 1 m sub-trajectory, its relative error per metre. In-sample rows are logs the fit used "
        "(optimistic); held-out rows are logs it never saw (--holdout; the honest figure).\n\n";
  md << kMetricsHeader;
  for (const auto& run : report.runs) {
    const std::string label = safeName(run.run.name) + (run.held_out ? " (held out)" : " (in-sample)");
    md << metricsRow(label + " before", run.before) << metricsRow(label + " after", run.after);
  }
  if (!held_before.empty())
    md << metricsRow("all held out, before", combineMetrics(held_before))
       << metricsRow("all held out, after", combineMetrics(held_after));
  if (!report.cross_validation.empty()) {
    md << "\n## Cross-validation (fit on the other logs, test on this one)\n\n" << kMetricsHeader;
    for (const auto& fold : report.cross_validation)
      md << metricsRow(safeName(fold.held_out_name) + " before", fold.before)
         << metricsRow(safeName(fold.held_out_name) + " after", fold.after);
    md << metricsRow("mean before", combineMetrics(cv_before)) << metricsRow("mean after", combineMetrics(cv_after));
  }
  if (!pngs.empty()) {
    md << "\n## Trajectories\n\n";
    for (const auto& p : pngs)
      md << "![" << fs::path(p).filename().string() << "](" << fs::path(p).filename().string() << ")\n";
  }
  if (!r.warnings.empty() || !report.notes.empty() || !plot_notes.empty()) {
    md << "\n## Warnings\n\n";
    for (const auto& w : r.warnings) md << "- " << w << "\n";
    for (const auto& n : report.notes) md << "- " << n << "\n";
    for (const auto& n : plot_notes) md << "- " << n << "\n";
  }
  writeFile(base / "report.md", md.str());
  return pngs;
}

}  // namespace hmcl::calibration
