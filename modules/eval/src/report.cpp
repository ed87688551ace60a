#include "hmcl/eval/report.hpp"

#include "hmcl/geometry/geometry.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hmcl::eval {

namespace {

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.flush();
  if (!out) throw EvalError("cannot write " + path);
}

// Full precision, no locale, "nan" never (callers leave missing fields empty).
std::string num(double v) {
  if (v == 0) v = 0;  // no "-0"
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", v);
  return buffer;
}

void appendPose(std::ostringstream& out, const StampedPose& p) {
  const Eigen::Vector3d rpy = geometry::rollPitchYaw(p.orientation.toRotationMatrix());
  out << ',' << num(p.position.x()) << ',' << num(p.position.y()) << ',' << num(p.position.z()) << ',' << num(rpy[0])
      << ',' << num(rpy[1]) << ',' << num(rpy[2]);
}

void appendError(std::ostringstream& out, const PoseError& e) {
  out << ',' << num(e.xy) << ',' << num(e.z) << ',' << num(e.roll) << ',' << num(e.pitch) << ',' << num(e.yaw) << ','
      << num(e.angle);
}

void emitStats(YAML::Emitter& y, const ErrorStats& s) {
  y << YAML::Flow << YAML::BeginMap << YAML::Key << "count" << YAML::Value << s.count;
  if (s.count > 0) {
    y << YAML::Key << "mean" << YAML::Value << s.mean << YAML::Key << "std" << YAML::Value << s.stddev << YAML::Key
      << "rmse" << YAML::Value << s.rmse << YAML::Key << "max" << YAML::Value << s.max;
  }
  y << YAML::EndMap;
}

void emitPoseStats(YAML::Emitter& y, const std::string& key, const PoseErrorStats& s) {
  y << YAML::Key << key << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "xy" << YAML::Value;
  emitStats(y, s.xy);
  y << YAML::Key << "z" << YAML::Value;
  emitStats(y, s.z);
  y << YAML::Key << "roll" << YAML::Value;
  emitStats(y, s.roll);
  y << YAML::Key << "pitch" << YAML::Value;
  emitStats(y, s.pitch);
  y << YAML::Key << "yaw" << YAML::Value;
  emitStats(y, s.yaw);
  y << YAML::Key << "angle" << YAML::Value;
  emitStats(y, s.angle);
  y << YAML::EndMap;
}

std::string csvField(const std::string& s);

void emitError(YAML::Emitter& y, const PoseError& e) {
  y << YAML::Flow << YAML::BeginMap << YAML::Key << "xy" << YAML::Value << e.xy << YAML::Key << "z" << YAML::Value
    << e.z << YAML::Key << "roll" << YAML::Value << e.roll << YAML::Key << "pitch" << YAML::Value << e.pitch
    << YAML::Key << "yaw" << YAML::Value << e.yaw << YAML::Key << "angle" << YAML::Value << e.angle << YAML::EndMap;
}

}  // namespace

void writeErrorsCsv(const std::string& path, const EvaluationResult& result) {
  std::ostringstream out;
  out << "utime,time_s,distance_m,est_x,est_y,est_z,est_roll,est_pitch,est_yaw,gt_x,gt_y,gt_z,gt_roll,gt_pitch,gt_yaw,"
         "err_xy,err_z,err_roll,err_pitch,err_yaw,err_angle,odo_x,odo_y,odo_z,odo_roll,odo_pitch,odo_yaw,"
         "odo_err_xy,odo_err_z,odo_err_roll,odo_err_pitch,odo_err_yaw,odo_err_angle,mode,xy_mahalanobis2,yaw_sigmas,"
         "nees\n";
  for (const ErrorRow& row : result.rows) {
    out << row.estimate.utime << ',' << num(row.time_s) << ',' << num(row.distance_m);
    appendPose(out, row.estimate);
    appendPose(out, row.truth);
    appendError(out, row.error);
    if (row.odometry && row.odometry_error) {
      appendPose(out, *row.odometry);
      appendError(out, *row.odometry_error);
    } else {
      out << ",,,,,,,,,,,,";
    }
    out << ',' << csvField(row.mode);
    if (row.consistency && !row.consistency->degenerate)
      out << ',' << num(row.consistency->xy_mahalanobis2) << ',' << num(row.consistency->yaw_sigmas) << ','
          << num(row.consistency->nees);
    else
      out << (row.consistency ? ",inf,inf,inf" : ",,,");
    out << '\n';
  }
  writeFile(path, out.str());
}

void writeSummaryYaml(const std::string& path, const EvaluationResult& result, const EvaluationParams& params,
                      const RunInfo& info) {
  YAML::Emitter y;
  y.SetDoublePrecision(9);
  y << YAML::Comment("hmcl-eval summary. Units: m, rad, s. Statistics of absolute errors; std is the population std.");
  y << YAML::BeginMap;
  y << YAML::Key << "log" << YAML::Value << info.log_path;
  y << YAML::Key << "map" << YAML::Value << info.map_path;
  y << YAML::Key << "label" << YAML::Value << info.label;
  y << YAML::Key << "command" << YAML::Value << info.command;
  y << YAML::Key << "estimates" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "total" << YAML::Value
    << result.estimates_total << YAML::Key << "matched" << YAML::Value << result.rows.size() << YAML::Key << "unmatched"
    << YAML::Value << result.estimates_unmatched << YAML::EndMap;
  y << YAML::Key << "start_utime" << YAML::Value << result.rows.front().estimate.utime;
  y << YAML::Key << "duration_s" << YAML::Value << result.duration_s;
  y << YAML::Key << "distance_m" << YAML::Value << result.distance_m;
  y << YAML::Key << "max_gap_s" << YAML::Value << static_cast<double>(params.max_gap_us) * 1e-6;
  emitPoseStats(y, "estimate", result.estimate);
  y << YAML::Key << "final_error" << YAML::Value;
  emitError(y, result.rows.back().error);
  y << YAML::Key << "odometry" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "available" << YAML::Value << result.has_odometry;
  if (result.has_odometry) {
    y << YAML::Key << "alignment" << YAML::Value << "T_map_odom = GT(t0) * odo(t0)^-1";
    y << YAML::Key << "alignment_utime" << YAML::Value << result.alignment_utime;
    const Eigen::Vector3d t = result.map_from_odom.translation();
    const Eigen::Vector3d rpy = geometry::rollPitchYaw(result.map_from_odom.rotation());
    y << YAML::Key << "map_from_odom_xyz_rpy" << YAML::Value << YAML::Flow
      << std::vector<double>{t.x(), t.y(), t.z(), rpy[0], rpy[1], rpy[2]};
    emitPoseStats(y, "errors", result.odometry);
    for (auto it = result.rows.rbegin(); it != result.rows.rend(); ++it) {
      if (!it->odometry_error) continue;
      y << YAML::Key << "final_error" << YAML::Value;
      emitError(y, *it->odometry_error);
      break;
    }
  }
  y << YAML::EndMap;
  const Convergence& c = result.convergence;
  y << YAML::Key << "convergence" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "threshold_xy" << YAML::Value << params.convergence_xy;
  y << YAML::Key << "converged" << YAML::Value << c.converged;
  if (c.converged) {
    y << YAML::Key << "utime" << YAML::Value << c.utime << YAML::Key << "time_s" << YAML::Value << c.time_s << YAML::Key
      << "distance_m" << YAML::Value << c.distance_m;
  }
  y << YAML::EndMap;
  emitPoseStats(y, "after_convergence", result.after_convergence);
  const TrackingFigures& t = result.tracking;
  y << YAML::Key << "tracking" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "threshold_xy" << YAML::Value << t.threshold_xy;
  y << YAML::Key << "within_fraction" << YAML::Value << t.within_fraction;
  y << YAML::Key << "median_xy" << YAML::Value << t.median_xy;
  y << YAML::Key << "estimates_with_mode" << YAML::Value << t.with_mode;
  y << YAML::Key << "lost_while_within" << YAML::Value << t.lost_while_within;
  y << YAML::EndMap;
  const Consistency& k = result.consistency;
  y << YAML::Key << "consistency" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "quantities" << YAML::Value << "x y yaw";
  y << YAML::Key << "count" << YAML::Value << k.count;
  y << YAML::Key << "degenerate" << YAML::Value << k.degenerate;
  if (k.count > 0) {
    y << YAML::Key << "in_xy95" << YAML::Value << k.in_xy95;
    y << YAML::Key << "in_yaw95" << YAML::Value << k.in_yaw95;
  }
  if (k.count > k.degenerate)
    y << YAML::Key << "mean_nees" << YAML::Value << k.mean_nees << YAML::Key << "median_nees" << YAML::Value
      << k.median_nees;
  y << YAML::Key << "nees_dof" << YAML::Value << 3;
  y << YAML::Key << "truth_sigma_xy" << YAML::Value << k.truth_sigma_xy;
  y << YAML::Key << "truth_sigma_yaw" << YAML::Value << k.truth_sigma_yaw;
  y << YAML::EndMap;
  if (info.filter) {
    const FilterStats& f = *info.filter;
    y << YAML::Key << "filter" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "updates" << YAML::Value << f.updates;
    y << YAML::Key << "num_particles" << YAML::Value << f.num_particles;
    y << YAML::Key << "update_ms" << YAML::Value;
    emitStats(y, f.update_ms);
    y << YAML::Key << "effective_sample_size" << YAML::Value;
    emitStats(y, f.effective_sample_size);
    y << YAML::Key << "modes" << YAML::Value << YAML::Flow << f.modes;
    y << YAML::EndMap;
  }
  y << YAML::Key << "particle_messages" << YAML::Value << info.particle_messages;
  y << YAML::Key << "outputs" << YAML::Value << YAML::Flow << info.outputs;
  y << YAML::EndMap;
  if (!y.good()) throw EvalError("cannot format " + path + ": " + y.GetLastError());
  writeFile(path, std::string(y.c_str()) + "\n");
}

namespace {

// CSV field: quoted when it holds a comma, quote or newline.
std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string numOrEmpty(double v) { return std::isfinite(v) ? num(v) : ""; }

const std::vector<std::pair<const char*, ErrorStats PoseErrorStats::*>> kQuantities = {
    {"xy", &PoseErrorStats::xy},       {"z", &PoseErrorStats::z},     {"roll", &PoseErrorStats::roll},
    {"pitch", &PoseErrorStats::pitch}, {"yaw", &PoseErrorStats::yaw}, {"angle", &PoseErrorStats::angle}};

}  // namespace

std::string runCsvHeader() {
  std::string h = "label,log,matched,unmatched,duration_s,distance_m";
  for (const char* who : {"est", "odo"})
    for (const auto& [name, member] : kQuantities)
      for (const char* stat : {"mean", "std", "rmse", "max"}) h += std::string(",") + who + "_" + name + "_" + stat;
  h += ",converged,convergence_time_s,convergence_distance_m,after_convergence_xy_mean,after_convergence_yaw_mean,"
       "final_xy,final_z,final_yaw,updates,update_ms_mean,update_ms_max,num_particles,within_xy_fraction,median_xy,"
       "lost_while_within,in_xy95,in_yaw95,mean_nees,median_nees";
  return h;
}

std::string runCsvRow(const EvaluationResult& r, const RunInfo& info) {
  std::ostringstream out;
  out << csvField(info.label) << ',' << csvField(info.log_path) << ',' << r.rows.size() << ',' << r.estimates_unmatched
      << ',' << num(r.duration_s) << ',' << num(r.distance_m);
  for (const PoseErrorStats* who : {&r.estimate, &r.odometry})
    for (const auto& [name, member] : kQuantities) {
      const ErrorStats& e = who->*member;
      out << ',' << numOrEmpty(e.mean) << ',' << numOrEmpty(e.stddev) << ',' << numOrEmpty(e.rmse) << ','
          << numOrEmpty(e.max);
    }
  const Convergence& c = r.convergence;
  out << ',' << (c.converged ? 1 : 0) << ',' << (c.converged ? num(c.time_s) : "") << ','
      << (c.converged ? num(c.distance_m) : "") << ',' << numOrEmpty(r.after_convergence.xy.mean) << ','
      << numOrEmpty(r.after_convergence.yaw.mean);
  const PoseError& last = r.rows.back().error;
  out << ',' << num(last.xy) << ',' << num(last.z) << ',' << num(last.yaw);
  if (info.filter)
    out << ',' << info.filter->updates << ',' << numOrEmpty(info.filter->update_ms.mean) << ','
        << numOrEmpty(info.filter->update_ms.max) << ',' << info.filter->num_particles;
  else
    out << ",,,,";
  out << ',' << num(r.tracking.within_fraction) << ',' << num(r.tracking.median_xy) << ','
      << (r.tracking.with_mode ? std::to_string(r.tracking.lost_while_within) : "") << ','
      << numOrEmpty(r.consistency.in_xy95) << ',' << numOrEmpty(r.consistency.in_yaw95) << ','
      << numOrEmpty(r.consistency.mean_nees) << ',' << numOrEmpty(r.consistency.median_nees);
  return out.str();
}

void appendRunCsv(const std::string& path, const EvaluationResult& result, const RunInfo& info) {
  const bool fresh = !std::filesystem::exists(path) || std::filesystem::file_size(path) == 0;
  // One write per call, so runs appending to the same file from parallel processes stay whole lines.
  const std::string text = (fresh ? runCsvHeader() + "\n" : "") + runCsvRow(result, info) + "\n";
  std::ofstream out(path, std::ios::app);
  out << text;
  out.flush();
  if (!out) throw EvalError("cannot append to " + path);
}

std::string formatSummary(const EvaluationResult& r, const EvaluationParams& params, const RunInfo& info) {
  constexpr double kDeg = 180.0 / M_PI;
  std::ostringstream out;
  char line[256];
  out << "hmcl-eval: " << info.log_path << (info.label.empty() ? "" : "  [" + info.label + "]") << "\n";
  std::snprintf(line, sizeof line, "  %zu estimates matched to ground truth (%zu outside it), %.1f s, %.2f m walked\n",
                r.rows.size(), r.estimates_unmatched, r.duration_s, r.distance_m);
  out << line;
  if (r.has_odometry)
    std::snprintf(line, sizeof line, "  odometry aligned to the map at t0 = %.2f s: T_map_odom = GT(t0)·odo(t0)⁻¹\n",
                  static_cast<double>(r.alignment_utime - r.rows.front().estimate.utime) * 1e-6);
  else
    std::snprintf(line, sizeof line, "  no odometry in the log (no comparison)\n");
  out << line;
  out << "  absolute error        estimate: mean ±   std    RMSE     max"
      << (r.has_odometry ? " │ odometry: mean ±   std    RMSE     max" : "") << "\n";
  auto row = [&](const char* name, const ErrorStats& e, const ErrorStats& o, double scale) {
    auto cell = [&](const ErrorStats& s) {
      char c[96];
      if (s.count == 0)
        std::snprintf(c, sizeof c, "%38s", "-");
      else
        std::snprintf(c, sizeof c, "%16.2f ± %5.2f %7.2f %7.2f", s.mean * scale, s.stddev * scale, s.rmse * scale,
                      s.max * scale);
      return std::string(c);
    };
    out << "  " << name << cell(e) << (r.has_odometry ? " │" + cell(o) : "") << "\n";
  };
  row("xy [cm]     ", r.estimate.xy, r.odometry.xy, 100);
  row("z [cm]      ", r.estimate.z, r.odometry.z, 100);
  row("roll [deg]  ", r.estimate.roll, r.odometry.roll, kDeg);
  row("pitch [deg] ", r.estimate.pitch, r.odometry.pitch, kDeg);
  row("yaw [deg]   ", r.estimate.yaw, r.odometry.yaw, kDeg);
  row("rot. [deg]  ", r.estimate.angle, r.odometry.angle, kDeg);
  const PoseError& last = r.rows.back().error;
  std::snprintf(line, sizeof line, "  final error: xy %.2f cm, z %.2f cm, yaw %.2f deg\n", last.xy * 100, last.z * 100,
                last.yaw * kDeg);
  out << line;
  if (r.convergence.converged && r.convergence.row == 0 && info.global_start)
    std::snprintf(line, sizeof line,
                  "  converged at the first estimate of a global start: xy < %.0f cm from it to the end, xy %.2f ± %.2f cm\n",
                  params.convergence_xy * 100, r.after_convergence.xy.mean * 100, r.after_convergence.xy.stddev * 100);
  else if (r.convergence.converged && r.convergence.row == 0)
    std::snprintf(line, sizeof line,
                  "  started from a known pose: xy < %.0f cm from the first estimate to the end, xy %.2f ± %.2f cm\n",
                  params.convergence_xy * 100, r.after_convergence.xy.mean * 100, r.after_convergence.xy.stddev * 100);
  else if (r.convergence.converged)
    std::snprintf(
        line, sizeof line,
        "  converged (xy < %.0f cm to the end) at %.2f s, after %.2f m walked; since then xy %.2f ± %.2f cm\n",
        params.convergence_xy * 100, r.convergence.time_s, r.convergence.distance_m, r.after_convergence.xy.mean * 100,
        r.after_convergence.xy.stddev * 100);
  else
    std::snprintf(line, sizeof line, "  not converged: xy error is not below %.0f cm at the end\n",
                  params.convergence_xy * 100);
  out << line;
  const TrackingFigures& t = r.tracking;
  std::snprintf(line, sizeof line, "  within %.0f cm: %.1f %% of estimates, median xy %.2f cm", t.threshold_xy * 100,
                t.within_fraction * 100, t.median_xy * 100);
  out << line;
  if (t.with_mode) out << ", LOST while within: " << t.lost_while_within;
  out << "\n";
  const Consistency& k = r.consistency;
  if (k.count > 0) {
    std::snprintf(line, sizeof line,
                  "  consistency (x, y, yaw; %zu estimates%s): truth in 95 %% xy ellipse %.1f %%, in 95 %% yaw "
                  "interval %.1f %%, NEES mean %.3g, median %.3g (3, 2.37 if consistent)\n",
                  k.count, k.degenerate ? (", " + std::to_string(k.degenerate) + " degenerate").c_str() : "",
                  k.in_xy95 * 100, k.in_yaw95 * 100, k.mean_nees, k.median_nees);
    out << line;
    if (k.truth_sigma_xy > 0 || k.truth_sigma_yaw > 0) {
      std::snprintf(line, sizeof line,
                    "    (covariances widened by the ground truth's own error: %.3g m in x and y, %.3g deg in yaw)\n",
                    k.truth_sigma_xy, k.truth_sigma_yaw * 180 / M_PI);
      out << line;
    }
  }
  if (info.filter) {
    const FilterStats& f = *info.filter;
    std::snprintf(line, sizeof line, "  filter: %zu updates, %.2f ± %.2f ms (max %.2f), N_eff %.0f of %d particles",
                  f.updates, f.update_ms.mean, f.update_ms.stddev, f.update_ms.max, f.effective_sample_size.mean,
                  f.num_particles);
    out << line;
    for (const auto& [mode, count] : f.modes) out << ", " << mode << " " << count;
    out << "\n";
  }
  if (!info.outputs.empty()) {
    out << "  wrote:";
    for (const std::string& o : info.outputs) out << ' ' << o;
    out << "\n";
  }
  return out.str();
}

}  // namespace hmcl::eval
