#include "hmcl/eval/plots.hpp"

#include "hmcl/geometry/geometry.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

#include <sys/wait.h>

namespace hmcl::eval {

namespace {

constexpr double kDeg = 180.0 / M_PI;

struct Box2 {
  double min_x = INFINITY, min_y = INFINITY, max_x = -INFINITY, max_y = -INFINITY;
  void extend(double x, double y) {
    min_x = std::min(min_x, x), max_x = std::max(max_x, x);
    min_y = std::min(min_y, y), max_y = std::max(max_y, y);
  }
  bool valid() const { return min_x <= max_x; }
  // Padded by `margin` and grown to at least `min_size` per axis around its centre.
  Box2 padded(double margin, double min_size) const {
    Box2 b = *this;
    for (auto [lo, hi] : {std::pair{&b.min_x, &b.max_x}, std::pair{&b.min_y, &b.max_y}}) {
      *lo -= margin, *hi += margin;
      const double grow = std::max(0.0, min_size - (*hi - *lo)) / 2;
      *lo -= grow, *hi += grow;
    }
    return b;
  }
  // Grown about its centre so that neither side is shorter than `ratio` times the other.
  Box2 atLeastAspect(double ratio) const {
    Box2 b = *this;
    const double w = max_x - min_x, h = max_y - min_y;
    const double grow_x = std::max(0.0, ratio * h - w) / 2, grow_y = std::max(0.0, ratio * w - h) / 2;
    b.min_x -= grow_x, b.max_x += grow_x, b.min_y -= grow_y, b.max_y += grow_y;
    return b;
  }
  bool contains(double x, double y) const { return x >= min_x && x <= max_x && y >= min_y && y <= max_y; }
};

std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// For titles inside a gnuplot double-quoted string (noenhanced, so only " and \ matter).
std::string gpString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

class DataFile {
 public:
  explicit DataFile(const std::filesystem::path& path) : path_(path), out_(path) {
    if (!out_) throw EvalError("cannot write plot data " + path.string());
  }
  ~DataFile() = default;
  template <class... T>
  void row(T... values) {
    bool first = true;
    ((out_ << (first ? "" : " ") << format(values), first = false), ...);
    out_ << '\n';
  }
  void close() {
    out_.close();
    if (!out_) throw EvalError("error writing plot data " + path_.string());
  }

 private:
  static std::string format(double v) {
    if (!std::isfinite(v)) return "NaN";
    char b[32];
    // Integers in full (rgb colours), the rest to 7 significant digits (0.1 mm at 100 m).
    std::snprintf(b, sizeof b, v == std::floor(v) && std::abs(v) < 1e15 ? "%.0f" : "%.7g", v);
    return b;
  }
  std::filesystem::path path_;
  std::ofstream out_;
};

void writeFloor(const std::filesystem::path& path, const FloorPlan& floor, const Box2& view) {
  DataFile f(path);
  const double h = floor.resolution / 2;
  const double span = std::max(floor.z_max - floor.z_min, 1e-9);
  for (size_t i = 0; i < floor.cells.size(); ++i) {
    const Eigen::Vector2d& c = floor.cells[i];
    if (!view.contains(c.x(), c.y())) continue;
    // Grey from light (low: steps, upper floors) to dark (reaching the top of the band: walls).
    const double top = i < floor.tops.size() ? floor.tops[i] : floor.z_max;
    const int grey = static_cast<int>(std::lround(215 - 125 * std::clamp((top - floor.z_min) / span, 0.0, 1.0)));
    f.row(c.x(), c.y(), c.x() - h, c.x() + h, c.y() - h, c.y() + h, double(grey * 65536 + grey * 256 + grey));
  }
  f.row(NAN, NAN, NAN, NAN, NAN, NAN, NAN);  // never empty: gnuplot refuses empty files
  f.close();
}

std::string floorPlot(const std::string& file) {
  return "'" + file +
         "' using 1:2:3:4:5:6:7 with boxxy fs solid 1.0 noborder lc rgb variable title 'map (occupied; darker = "
         "taller)'";
}

std::string range(const Box2& b) {
  char s[160];
  std::snprintf(s, sizeof s, "set xrange [%.3f:%.3f]\nset yrange [%.3f:%.3f]\n", b.min_x, b.max_x, b.min_y, b.max_y);
  return s;
}

void runGnuplot(const std::filesystem::path& dir, const std::string& gnuplot, const std::string& script) {
  const std::string log = "gnuplot/" + script + ".log";
  const std::string command =
      "cd " + shellQuote(dir.string()) + " && " + gnuplot + " gnuplot/" + script + ".gp > " + log + " 2>&1";
  const int status = std::system(command.c_str());
  if (status == 0) return;
  std::ifstream in(dir / log);
  std::stringstream text;
  text << in.rdbuf();
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 127)
    throw EvalError("cannot run '" + gnuplot + "' for " + (dir / "gnuplot" / (script + ".gp")).string() +
                    " (install gnuplot-nox, or pass --no-plots)");
  throw EvalError("gnuplot failed on " + (dir / "gnuplot" / (script + ".gp")).string() + ":\n" + text.str());
}

void writeScript(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) throw EvalError("cannot write " + path.string());
}

const char* kTerminal = "set terminal pngcairo size %d,%d enhanced font 'DejaVu Sans,11'\n";

std::string terminal(int w, int h, const std::string& png) {
  char s[200];
  std::snprintf(s, sizeof s, kTerminal, w, h);
  return std::string(s) + "set output '" + png + "'\nset grid lc rgb '#dddddd'\n";
}

std::string trajectoryPlot(const std::filesystem::path& dir, const PlotInputs& in) {
  const EvaluationResult& r = *in.result;
  Box2 box;
  {
    DataFile truth(dir / "gnuplot" / "truth.dat");
    if (in.truth && !in.truth->empty()) {
      // Only the matched stretch, so the view does not include long idle parts before/after.
      const int64_t t0 = r.rows.front().estimate.utime, t1 = r.rows.back().estimate.utime;
      for (const StampedPose& p : *in.truth)
        if (p.utime >= t0 && p.utime <= t1)
          truth.row(p.position.x(), p.position.y()), box.extend(p.position.x(), p.position.y());
    }
    for (const ErrorRow& row : r.rows) box.extend(row.truth.position.x(), row.truth.position.y());
    if (!in.truth)
      for (const ErrorRow& row : r.rows) truth.row(row.truth.position.x(), row.truth.position.y());
    truth.close();
  }
  {
    DataFile est(dir / "gnuplot" / "estimate.dat");
    for (const ErrorRow& row : r.rows) {
      est.row(row.estimate.position.x(), row.estimate.position.y());
      box.extend(row.estimate.position.x(), row.estimate.position.y());
    }
    est.close();
    DataFile odo(dir / "gnuplot" / "odometry.dat");
    for (const ErrorRow& row : r.rows)
      if (row.odometry)
        odo.row(row.odometry->position.x(), row.odometry->position.y()),
            box.extend(row.odometry->position.x(), row.odometry->position.y());
    odo.row(NAN, NAN);
    odo.close();
    DataFile start(dir / "gnuplot" / "start.dat");
    const StampedPose& s = r.rows.front().truth;
    const double yaw = geometry::rollPitchYaw(s.orientation.toRotationMatrix())[2];
    start.row(s.position.x(), s.position.y(), 0.3 * std::cos(yaw), 0.3 * std::sin(yaw));
    start.close();
  }
  const Box2 view = box.padded(1.0, 3.0);
  writeFloor(dir / "gnuplot" / "floor.dat", in.floor, view);
  std::ostringstream gp;
  // Canvas shaped like the view (equal aspect), plus room for the title, labels and key.
  const double aspect = (view.max_y - view.min_y) / (view.max_x - view.min_x);
  const int width = aspect > 1.2 ? 900 : 1100;
  const int height = static_cast<int>(std::clamp((width - 120) * aspect + 200, 450.0, 1500.0));
  gp << terminal(width, height, "trajectory.png");
  gp << "set title " << gpString(in.title + " — top view") << " noenhanced\n";
  gp << "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset size ratio -1\n" << range(view);
  gp << "set key below horizontal box opaque\n";
  gp << "plot ";
  if (!in.floor.cells.empty()) gp << floorPlot("gnuplot/floor.dat") << ", \\\n  ";
  gp << "'gnuplot/truth.dat' using 1:2 with lines lw 1.5 lc rgb 'black' title 'ground truth', \\\n"
     << "  'gnuplot/odometry.dat' using 1:2 with lines lw 1.8 dt 2 lc rgb '#d62728' title 'odometry (aligned at t0)', "
        "\\\n"
     << "  'gnuplot/estimate.dat' using 1:2 with lines lw 1.8 lc rgb '#1f77b4' title 'estimate', \\\n"
     << "  'gnuplot/start.dat' using 1:2:3:4 with vectors lw 2.5 lc rgb '#2ca02c' title 'start (heading)', \\\n"
     << "  'gnuplot/start.dat' using 1:2 with points pt 7 ps 1.5 lc rgb '#2ca02c' notitle\n";
  writeScript(dir / "gnuplot" / "trajectory.gp", gp.str());
  return "trajectory";
}

std::string errorsPlot(const std::filesystem::path& dir, const PlotInputs& in) {
  const EvaluationResult& r = *in.result;
  DataFile data(dir / "gnuplot" / "errors.dat");
  for (const ErrorRow& row : r.rows) {
    const PoseError& e = row.error;
    const PoseError o = row.odometry_error.value_or(PoseError{NAN, NAN, NAN, NAN, NAN, NAN});
    data.row(row.time_s, e.xy * 100, e.z * 100, e.roll * kDeg, e.pitch * kDeg, e.yaw * kDeg, o.xy * 100, o.z * 100,
             o.roll * kDeg, o.pitch * kDeg, o.yaw * kDeg);
  }
  data.close();
  std::ostringstream gp;
  gp << terminal(1100, 1200, "errors.png");
  gp << "set multiplot layout 4,1 title " << gpString(in.title + " — error over time (estimate − ground truth)")
     << " noenhanced\n";
  gp << "set key outside right top vertical\nset xrange [0:" << std::max(r.duration_s, 1e-3) << "]\n";
  gp << "set lmargin at screen 0.08\nset rmargin at screen 0.76\n";
  char conv[200] = "";
  if (r.convergence.converged && r.convergence.time_s > 0)
    std::snprintf(conv, sizeof conv, "set arrow 1 from %.6g, graph 0 to %.6g, graph 1 nohead dt 3 lc rgb '#2ca02c'\n",
                  r.convergence.time_s, r.convergence.time_s);
  const std::string est = "'gnuplot/errors.dat' using 1:%d with lines lw 1.5 lc rgb '#1f77b4' title 'estimate'";
  const std::string odo = "'gnuplot/errors.dat' using 1:%d with lines lw 1.5 dt 2 lc rgb '#d62728' title 'odometry'";
  auto two = [&](int est_col, int odo_col) {
    char a[200], b[200];
    std::snprintf(a, sizeof a, est.c_str(), est_col);
    std::snprintf(b, sizeof b, odo.c_str(), odo_col);
    return std::string(a) + (r.has_odometry ? ", \\\n  " + std::string(b) : "") + "\n";
  };
  // Global localization: metres before convergence, centimetres after; a log axis shows both.
  if (r.estimate.xy.max > 1.0)
    gp << conv << "set logscale y\nset ylabel 'xy error [cm] (log)'\nset yrange [0.1:*]\n";
  else
    gp << conv << "set ylabel 'xy error [cm]'\nset yrange [0:*]\n";
  char threshold[160];
  std::snprintf(threshold, sizeof threshold,
                "%.6g with lines dt 3 lc rgb '#2ca02c' title 'convergence (%.3g cm)', \\\n  ", 100 * in.convergence_xy,
                100 * in.convergence_xy);
  gp << "plot " << threshold << two(2, 7);
  gp << "unset logscale y\nset yrange [*:*]\nset ylabel 'z error [cm]'\nplot " << two(3, 8);
  gp << "set ylabel 'yaw error [deg]'\nplot " << two(6, 11);
  gp << "set xlabel 'time since the first estimate [s]'\nset ylabel 'roll, pitch error [deg]'\n"
     << "plot 'gnuplot/errors.dat' using 1:4 with lines lw 1.5 lc rgb '#1f77b4' title 'roll (estimate)', \\\n"
     << "  'gnuplot/errors.dat' using 1:5 with lines lw 1.5 lc rgb '#9467bd' title 'pitch (estimate)'";
  if (r.has_odometry)
    gp << ", \\\n  'gnuplot/errors.dat' using 1:9 with lines lw 1.2 dt 2 lc rgb '#d62728' title 'roll (odometry)', \\\n"
       << "  'gnuplot/errors.dat' using 1:10 with lines lw 1.2 dt 2 lc rgb '#ff7f0e' title 'pitch (odometry)'";
  gp << "\nunset multiplot\n";
  writeScript(dir / "gnuplot" / "errors.gp", gp.str());
  return "errors";
}

std::string particlesPlot(const std::filesystem::path& dir, const PlotInputs& in) {
  const size_t n = in.snapshots.size();
  const int cols = n <= 3 ? static_cast<int>(n) : (n == 4 ? 2 : 3);
  const int rows = static_cast<int>((n + cols - 1) / cols);
  std::ostringstream gp;
  gp << terminal(520 * cols, 500 * rows + 90, "particles.png");
  gp << "set multiplot layout " << rows << "," << cols << " title "
     << gpString(in.title +
                 " — particle cloud (zoomed on its 95 % ellipse)\ndots + heading lines: particles (dark = heavy); "
                 "dashed orange: 95 % ellipse; black arrow: ground truth; red arrow: estimate; bar: scale; grey: map")
     << " noenhanced\n";
  gp << "set size ratio -1\nset xlabel 'x [m]'\nset ylabel 'y [m]'\nunset key\n"
     << "set palette defined (0 '#9ecae1', 1 '#08306b')\nset cbrange [0:1]\nunset colorbox\n";
  const int64_t t0 = in.result->rows.front().estimate.utime;
  for (size_t i = 0; i < n; ++i) {
    const ParticleSnapshot& s = in.snapshots[i];
    // Weights, the weighted mean and covariance of the cloud, and its 95 % ellipse (chi² 2 dof).
    const float max_lw = s.log_weights.empty() ? 0.f : *std::max_element(s.log_weights.begin(), s.log_weights.end());
    std::vector<double> w(s.positions.size(), 1.0);
    for (size_t k = 0; k < w.size() && k < s.log_weights.size(); ++k)
      w[k] = std::exp(double(s.log_weights[k]) - max_lw);
    auto moments = [&](const std::vector<double>& weights, Eigen::Vector2d& mean, Eigen::Matrix2d& cov) {
      double sum_w = 0;
      mean.setZero();
      cov.setZero();
      for (size_t k = 0; k < weights.size(); ++k)
        sum_w += weights[k], mean += weights[k] * s.positions[k].head<2>().cast<double>();
      if (!(sum_w > 0)) return;
      mean /= sum_w;
      for (size_t k = 0; k < weights.size(); ++k) {
        const Eigen::Vector2d d = s.positions[k].head<2>().cast<double>() - mean;
        cov += weights[k] * d * d.transpose();
      }
      cov /= sum_w;
    };
    Eigen::Vector2d mean, mean_plain;
    Eigen::Matrix2d cov, cov_plain;
    moments(w, mean, cov);
    moments(std::vector<double>(w.size(), 1.0), mean_plain, cov_plain);
    const double spread_weighted = std::sqrt(cov.trace()), spread_plain = std::sqrt(cov_plain.trace());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    const double kChi2_95 = 5.991;  // 95 % of a 2D Gaussian lies inside
    std::vector<Eigen::Vector2d> ellipse;
    for (int k = 0; k <= 72; ++k) {
      const double a = 2 * M_PI * k / 72;
      const Eigen::Vector2d unit(std::cos(a), std::sin(a));
      ellipse.push_back(mean + eig.eigenvectors() *
                                   (eig.eigenvalues().cwiseMax(0.0).cwiseSqrt() * std::sqrt(kChi2_95)).cwiseProduct(unit));
    }

    // Zoom on the 95 % ellipse, the truth and the estimate (not on stray particles), at least 12 cm.
    Box2 box;
    for (const Eigen::Vector2d& e : ellipse) box.extend(e.x(), e.y());
    for (const auto& p : {s.truth, s.estimate})
      if (p) box.extend(p->position.x(), p->position.y());
    if (!box.valid()) box.extend(0, 0);
    const double extent = std::max(box.max_x - box.min_x, box.max_y - box.min_y);
    const Box2 view = box.padded(std::max(0.02, 0.25 * extent), 0.12).atLeastAspect(0.6);
    const double view_size = std::max(view.max_x - view.min_x, view.max_y - view.min_y);
    const double arrow = 0.04 * view_size;
    // A scale bar of a round length, about a fifth of the view.
    double bar = 0.01;
    for (double b : {0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0})
      if (b <= 0.25 * (view.max_x - view.min_x)) bar = b;
    const double bar_x = view.min_x + 0.05 * (view.max_x - view.min_x), bar_y = view.min_y + 0.06 * (view.max_y - view.min_y);

    const std::string name = "particles_" + std::to_string(i);
    DataFile data(dir / "gnuplot" / (name + ".dat"));
    for (size_t k = 0; k < s.positions.size(); ++k) {
      const double yaw = k < s.yaws.size() ? s.yaws[k] : 0.0;
      data.row(s.positions[k].x(), s.positions[k].y(), arrow * std::cos(yaw), arrow * std::sin(yaw), w[k]);
    }
    data.row(NAN, NAN, NAN, NAN, NAN);
    data.close();
    for (const auto& [suffix, pose] : {std::pair{"_truth", s.truth}, std::pair{"_estimate", s.estimate}}) {
      DataFile f(dir / "gnuplot" / (name + suffix + ".dat"));
      if (pose) {
        const double yaw = geometry::rollPitchYaw(pose->orientation.toRotationMatrix())[2];
        f.row(pose->position.x(), pose->position.y(), 3 * arrow * std::cos(yaw), 3 * arrow * std::sin(yaw));
      }
      f.row(NAN, NAN, NAN, NAN);
      f.close();
    }
    {
      DataFile f(dir / "gnuplot" / (name + "_ellipse.dat"));
      for (const Eigen::Vector2d& e : ellipse) f.row(e.x(), e.y());
      f.close();
    }
    writeFloor(dir / "gnuplot" / (name + "_floor.dat"), in.floor, view);
    char title[240];
    std::snprintf(title, sizeof title, "t = %.1f s%s: %zu particles, xy std %.1f cm (weighted %.1f cm)",
                  static_cast<double>(s.utime - t0) * 1e-6,
                  s.before_first_correction ? " (before the first correction)" : "", s.positions.size(),
                  100 * spread_plain, 100 * spread_weighted);
    char scale[320];
    std::snprintf(scale, sizeof scale,
                  "unset arrow\nunset label\nset arrow from %.4f,%.4f to %.4f,%.4f nohead lw 4 lc rgb 'black' front\n"
                  "set label '%s' at %.4f,%.4f front\n",
                  bar_x, bar_y, bar_x + bar, bar_y,
                  (bar < 1 ? std::to_string(static_cast<int>(std::lround(bar * 100))) + " cm" : std::to_string(static_cast<int>(bar)) + " m").c_str(),
                  bar_x, bar_y + 0.04 * (view.max_y - view.min_y));
    gp << "set title '" << title << "'\n" << range(view) << scale;
    gp << "plot ";
    if (!in.floor.cells.empty()) gp << floorPlot("gnuplot/" + name + "_floor.dat") << ", \\\n  ";
    gp << "'gnuplot/" << name << ".dat' using 1:2:3:4:5 with vectors nohead lw 1 lc palette notitle, \\\n"
       << "  'gnuplot/" << name
       << ".dat' using 1:2:5 with points pt 7 ps 0.35 lc palette title 'particles (heading; dark = heavy)', \\\n"
       << "  'gnuplot/" << name << "_ellipse.dat' using 1:2 with lines lw 2 dt 2 lc rgb '#ff7f0e' title '95 % ellipse', \\\n"
       << "  'gnuplot/" << name
       << "_truth.dat' using 1:2:3:4 with vectors lw 2.5 lc rgb 'black' title 'ground truth', \\\n"
       << "  'gnuplot/" << name << "_estimate.dat' using 1:2:3:4 with vectors lw 2 lc rgb '#d62728' title 'estimate'\n";
  }
  gp << "unset multiplot\n";
  writeScript(dir / "gnuplot" / "particles.gp", gp.str());
  return "particles";
}

}  // namespace

FloorPlan floorPlan(const std::vector<Eigen::Vector3f>& occupied, double resolution, double z_min, double z_max) {
  FloorPlan plan;
  plan.resolution = resolution;
  plan.z_min = z_min, plan.z_max = z_max;
  std::vector<std::tuple<int64_t, int64_t, double>> keys;  // x key, y key, z
  for (const Eigen::Vector3f& p : occupied) {
    if (!(p.z() >= z_min && p.z() <= z_max) || !p.allFinite()) continue;
    keys.emplace_back(static_cast<int64_t>(std::floor(p.x() / resolution)),
                      static_cast<int64_t>(std::floor(p.y() / resolution)), p.z());
  }
  std::sort(keys.begin(), keys.end());
  for (size_t i = 0; i < keys.size(); ++i) {
    const auto& [kx, ky, z] = keys[i];
    // Sorted by z within a column: the column's last entry is its top.
    if (i + 1 < keys.size() && std::get<0>(keys[i + 1]) == kx && std::get<1>(keys[i + 1]) == ky) continue;
    plan.cells.emplace_back((kx + 0.5) * resolution, (ky + 0.5) * resolution);
    plan.tops.push_back(z);
  }
  return plan;
}

std::vector<size_t> pickSnapshots(size_t num_messages, size_t count) {
  std::vector<size_t> picked;
  if (num_messages == 0 || count == 0) return picked;
  count = std::min(count, num_messages);
  if (count == 1) return {0};  // (also a log with one PARTICLES message: no division by zero)
  for (size_t i = 0; i < count; ++i) picked.push_back(i * (num_messages - 1) / (count - 1));
  picked.erase(std::unique(picked.begin(), picked.end()), picked.end());
  return picked;
}

std::vector<std::string> writePlots(const std::string& dir_path, const PlotInputs& in) {
  if (!in.result || in.result->rows.empty()) throw EvalError("writePlots: nothing to plot (no matched estimates)");
  const std::filesystem::path dir(dir_path);
  std::filesystem::remove_all(dir / "gnuplot");  // hmcl-eval's own folder: no stale data from an earlier run
  std::filesystem::create_directories(dir / "gnuplot");
  std::vector<std::string> scripts = {trajectoryPlot(dir, in), errorsPlot(dir, in)};
  if (!in.snapshots.empty()) scripts.push_back(particlesPlot(dir, in));
  std::vector<std::string> pngs;
  for (const std::string& s : scripts) {
    runGnuplot(dir, in.gnuplot, s);
    pngs.push_back(s + ".png");
  }
  return pngs;
}

}  // namespace hmcl::eval
