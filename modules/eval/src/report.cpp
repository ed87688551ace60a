#include "hmcl/eval/report.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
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
  const Eigen::Vector3d rpy = rollPitchYaw(p.orientation);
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
    y << YAML::Key << "mean" << YAML::Value << s.mean << YAML::Key << "std" << YAML::Value << s.stddev
      << YAML::Key << "rmse" << YAML::Value << s.rmse << YAML::Key << "max" << YAML::Value << s.max;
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
         "odo_err_xy,odo_err_z,odo_err_roll,odo_err_pitch,odo_err_yaw,odo_err_angle\n";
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
  y << YAML::Key << "estimates" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "total" << YAML::Value
    << result.estimates_total << YAML::Key << "matched" << YAML::Value << result.rows.size() << YAML::Key
    << "unmatched" << YAML::Value << result.estimates_unmatched << YAML::EndMap;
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
    const Eigen::Vector3d rpy = rollPitchYaw(Eigen::Quaterniond(result.map_from_odom.rotation()));
    y << YAML::Key << "map_from_odom_xyz_rpy" << YAML::Value << YAML::Flow << std::vector<double>{t.x(), t.y(), t.z(),
                                                                                                 rpy[0], rpy[1], rpy[2]};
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
    y << YAML::Key << "utime" << YAML::Value << c.utime << YAML::Key << "time_s" << YAML::Value << c.time_s
      << YAML::Key << "distance_m" << YAML::Value << c.distance_m;
  }
  y << YAML::EndMap;
  emitPoseStats(y, "after_convergence", result.after_convergence);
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

std::string formatSummary(const EvaluationResult& r, const EvaluationParams& params, const RunInfo& info) {
  constexpr double kDeg = 180.0 / M_PI;
  std::ostringstream out;
  char line[256];
  out << "hmcl-eval: " << info.log_path << (info.label.empty() ? "" : "  [" + info.label + "]") << "\n";
  std::snprintf(line, sizeof line, "  %zu estimates matched to ground truth (%zu outside it), %.1f s, %.2f m walked\n",
                r.rows.size(), r.estimates_unmatched, r.duration_s, r.distance_m);
  out << line;
  if (r.has_odometry)
    std::snprintf(line, sizeof line,
                  "  odometry aligned to the map at t0 = %.2f s: T_map_odom = GT(t0)·odo(t0)⁻¹\n",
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
  if (r.convergence.converged)
    std::snprintf(line, sizeof line,
                  "  converged (xy < %.0f cm to the end) at %.2f s, after %.2f m walked; since then xy %.2f ± %.2f cm\n",
                  params.convergence_xy * 100, r.convergence.time_s, r.convergence.distance_m,
                  r.after_convergence.xy.mean * 100, r.after_convergence.xy.stddev * 100);
  else
    std::snprintf(line, sizeof line, "  not converged: xy error is not below %.0f cm at the end\n",
                  params.convergence_xy * 100);
  out << line;
  if (info.filter) {
    const FilterStats& f = *info.filter;
    std::snprintf(line, sizeof line, "  filter: %zu updates, %.2f ± %.2f ms (max %.2f), N_eff %.0f of %d particles", f.updates,
                  f.update_ms.mean, f.update_ms.stddev, f.update_ms.max, f.effective_sample_size.mean, f.num_particles);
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
