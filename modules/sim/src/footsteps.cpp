#include "hmcl/sim/footsteps.hpp"

#include "yaml_items.hpp"

#include <cmath>
#include <filesystem>
#include <optional>
#include <random>
#include <sstream>

namespace hmcl::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;
double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }
}  // namespace

Pose2 Pose2::compose(const Pose2& d) const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {x + c * d.x - s * d.y, y + s * d.x + c * d.y, wrapAngle(yaw + d.yaw)};
}

Pose2 Pose2::between(const Pose2& to) const {
  const double c = std::cos(yaw), s = std::sin(yaw), dx = to.x - x, dy = to.y - y;
  return {c * dx + s * dy, -s * dx + c * dy, wrapAngle(to.yaw - yaw)};
}

Eigen::Isometry3d Footstep::pose() const {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = position;
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

void GaitParams::read(const Config& gait) {
  step_length = gait.getInRange<double>("step_length", 0.01, 0.4, step_length);
  step_width = gait.getInRange<double>("step_width", 0.02, 0.4, step_width);
  turn_step_deg = gait.getInRange<double>("turn_step_deg", 1.0, 60.0, turn_step_deg);
  side_step = gait.getInRange<double>("side_step", 0.005, 0.2, side_step);
  step_duration = gait.getInRange<double>("step_duration", 0.1, 5.0, step_duration);
  double_support_fraction = gait.getInRange<double>("double_support_fraction", 0.05, 0.9, double_support_fraction);
  swing_height = gait.getInRange<double>("swing_height", 0.0, 0.2, swing_height);
  torso_height = gait.getInRange<double>("torso_height", 0.05, 2.0, torso_height);
  sway = gait.getInRange<double>("sway", 0.0, 0.1, sway);
  bob = gait.getInRange<double>("bob", 0.0, 0.05, bob);
  torso_roll_deg = gait.getInRange<double>("torso_roll_deg", 0.0, 10.0, torso_roll_deg);
  torso_pitch_deg = gait.getInRange<double>("torso_pitch_deg", -20.0, 20.0, torso_pitch_deg);
  stand_time = gait.getInRange<double>("stand_time", 0.0, 60.0, stand_time);
  max_step_height = gait.getInRange<double>("max_step_height", 0.0, 0.5, max_step_height);
  body_radius = gait.getInRange<double>("body_radius", 0.0, 1.0, body_radius);
  sole_back = gait.getInRange<double>("sole_back", 0.0, 1.0, sole_back);
  sole_front = gait.getInRange<double>("sole_front", 0.0, 1.0, sole_front);
  sole_half_width = gait.getInRange<double>("sole_half_width", 0.0, 1.0, sole_half_width);
}

namespace {

class Planner {
 public:
  Planner(const World& world, const GaitParams& gait, std::string file)
      : world_(world), g_(gait), file_(std::move(file)) {}

  void start(const Pose2& w, double z_hint) {
    frame_ = w;
    plan_.initial_left = place(Foot::Left, w, z_hint, "start");
    plan_.initial_right = place(Foot::Right, w, z_hint, "start");
    feet_[0] = plan_.initial_left;
    feet_[1] = plan_.initial_right;
  }

  // Walks the frame through `n` equal relative increments `d`.
  void walk(const Pose2& d, int n, bool step_to, const std::string& what) {
    if (n <= 0) return;
    Foot lead;
    if (d.y > 1e-9 || d.yaw > 1e-9) {
      lead = Foot::Left;
    } else if (d.y < -1e-9 || d.yaw < -1e-9) {
      lead = Foot::Right;
    } else {
      lead = last_ ? otherFoot(*last_) : Foot::Left;
    }
    Foot next = lead;
    for (int i = 0; i < n; ++i) {
      frame_ = frame_.compose(d);
      plan_.length += std::hypot(d.x, d.y);
      plan_.turned += std::abs(d.yaw);
      if (step_to) {
        step(lead, what);
        step(otherFoot(lead), what);
      } else {
        step(next, what);
        next = otherFoot(next);
      }
    }
    if (!step_to) step(next, what);  // close: both feet beside the final frame
  }

  const Pose2& frame() const { return frame_; }
  double groundZ() const { return 0.5 * (feet_[0].position.z() + feet_[1].position.z()); }
  FootstepPlan take() { return std::move(plan_); }

 private:
  void step(Foot foot, const std::string& what) {
    Footstep& current = feet_[static_cast<int>(foot)];
    Footstep target = place(foot, frame_, current.position.z(), what);
    if (std::abs(target.position.z() - current.position.z()) > g_.max_step_height + 1e-9) {
      fail(what, footName(foot) + std::string(" footstep at (") + fmt(target.position.x()) + ", " +
                     fmt(target.position.y()) + ") changes height by " +
                     fmt(target.position.z() - current.position.z()) +
                     " m, more than gait.max_step_height (blocked by an obstacle or a step too high)");
    }
    current = target;
    plan_.steps.push_back(target);
    last_ = foot;
    checkBodyClearance(what);
  }

  // The legs and hips around the walking frame must not cut through furniture: short horizontal
  // rays in 16 directions at several heights above the soles.
  void checkBodyClearance(const std::string& what) const {
    if (g_.body_radius <= 0.0) return;
    const double z = groundZ();
    for (double h : {0.1, 0.25, 0.45}) {
      for (int i = 0; i < 16; ++i) {
        const double a = i * M_PI / 8;
        const Eigen::Vector3d o(frame_.x, frame_.y, z + h), d(std::cos(a), std::sin(a), 0.0);
        if (world_.castRay(o, d, g_.body_radius) != kNoHit) {
          fail(what, "the robot at (" + fmt(frame_.x) + ", " + fmt(frame_.y) +
                         ") comes closer than gait.body_radius = " + fmt(g_.body_radius) + " m to an obstacle " +
                         fmt(h) + " m above the floor");
        }
      }
    }
  }

  Footstep place(Foot foot, const Pose2& w, double z_hint, const std::string& what) const {
    const double side = foot == Foot::Left ? 0.5 : -0.5;
    const Pose2 p = w.compose({0.0, side * g_.step_width, 0.0});
    const double z_from = z_hint + g_.max_step_height + 0.02;
    const auto z = world_.groundHeight(p.x, p.y, z_from, 3.0);
    if (!z)
      fail(what,
           std::string("no ground below the ") + footName(foot) + " footstep at (" + fmt(p.x) + ", " + fmt(p.y) + ")");
    // The sole must rest on one flat surface: sample its footprint.
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    for (double fx : {-g_.sole_back, g_.sole_front}) {
      for (double fy : {-g_.sole_half_width, g_.sole_half_width}) {
        const auto zc = world_.groundHeight(p.x + c * fx - s * fy, p.y + s * fx + c * fy, z_from, 3.0);
        if (!zc || std::abs(*zc - *z) > 0.005) {
          const bool obstacle = !zc || std::abs(*zc - *z) > g_.max_step_height;
          fail(what,
               std::string("the ") + footName(foot) + " footstep at (" + fmt(p.x) + ", " + fmt(p.y) + ") " +
                   (obstacle ? "runs into an obstacle" : "straddles a height change (align the path with the steps)"));
        }
      }
    }
    Footstep f;
    f.foot = foot;
    f.position = Eigen::Vector3d(p.x, p.y, *z);
    f.yaw = p.yaw;
    return f;
  }

  [[noreturn]] void fail(const std::string& what, const std::string& msg) const {
    throw ConfigError(file_ + ": " + what + ": " + msg);
  }
  static std::string fmt(double v) {
    std::ostringstream s;
    s.precision(3);
    s << std::fixed << v;
    return s.str();
  }

  const World& world_;
  GaitParams g_;
  std::string file_;
  Pose2 frame_;
  Footstep feet_[2];
  std::optional<Foot> last_;
  FootstepPlan plan_;
};

int countFor(double amount, double per_step) { return static_cast<int>(std::ceil(std::abs(amount) / per_step - 1e-9)); }

void straight(Planner& planner, const GaitParams& g, double length, double step_length, bool step_to,
              const std::string& what) {
  const double per = step_to ? step_length : step_length / 2;
  const int n = countFor(length, per);
  if (n > 0) planner.walk({length / n, 0, 0}, n, step_to, what);
  (void)g;
}

void turn(Planner& planner, const GaitParams& g, double angle, const std::string& what) {
  const int n = countFor(angle, g.turn_step_deg * kDeg / 2);
  if (n > 0) planner.walk({0, 0, angle / n}, n, false, what);
}

void side(Planner& planner, const GaitParams& g, double distance, const std::string& what) {
  const int n = countFor(distance, g.side_step / 2);
  if (n > 0) planner.walk({0, distance / n, 0}, n, false, what);
}

void arc(Planner& planner, const GaitParams& g, double radius, double angle, const std::string& what) {
  const int n = std::max(countFor(radius * angle, g.step_length / 2), countFor(angle, g.turn_step_deg * kDeg / 2));
  if (n <= 0) return;
  const double theta = angle / n;
  planner.walk({radius * std::sin(std::abs(theta)), (angle > 0 ? 1.0 : -1.0) * radius * (1 - std::cos(theta)), theta},
               n, false, what);
}

// Turn towards (x, y) and walk there.
void goTo(Planner& planner, const GaitParams& g, double x, double y, const std::string& what) {
  const Pose2& w = planner.frame();
  const double dist = std::hypot(x - w.x, y - w.y);
  if (dist < 1e-6) return;
  turn(planner, g, wrapAngle(std::atan2(y - w.y, x - w.x) - w.yaw), what);
  straight(planner, g, dist, g.step_length, false, what);
}

// Free straight leg of `length` from `w` along its heading: clear of obstacles by `clearance`
// at several heights and across the body width, over flat ground at height z.
bool legIsFree(const World& world, const Pose2& w, double z, double length, double clearance) {
  const double c = std::cos(w.yaw), s = std::sin(w.yaw);
  const Eigen::Vector3d dir(c, s, 0.0);
  // Rays 4 cm apart across the body width, so that thin obstacles (table legs) are not missed.
  const int n = std::max(1, static_cast<int>(std::ceil(clearance / 0.04)));
  for (int i = -n; i <= n; ++i) {
    const double lateral = clearance * i / n;
    for (double h : {0.03, 0.3, 0.6}) {
      const Eigen::Vector3d o(w.x - s * lateral, w.y + c * lateral, z + h);
      if (world.castRay(o, dir, length + clearance) != kNoHit) return false;
    }
  }
  for (double d = 0.0; d <= length + clearance; d += 0.1) {
    const auto g = world.groundHeight(w.x + c * d, w.y + s * d, z + 0.05, 0.5);
    if (!g || std::abs(*g - z) > 0.003) return false;
  }
  return true;
}

}  // namespace

FootstepPlan planFootsteps(const Config& path_file, const GaitParams& defaults, const World& world, uint64_t seed) {
  const Config path = path_file.section("path");
  GaitParams gait = defaults;
  gait.read(path.sectionOrEmpty("gait"));
  const std::string file = path_file.file();
  Planner planner(world, gait, file);
  const Pose2 start{path.get<double>("start.x"), path.get<double>("start.y"),
                    path.get<double>("start.yaw_deg", 0.0) * kDeg};
  const double z_hint = path.get<double>("start.z", 0.0);
  planner.start(start, z_hint);
  const std::string name = path.get<std::string>("name", std::filesystem::path(file).stem().string());

  const int kinds = int(path.has("segments")) + int(path.has("waypoints")) + int(path.has("random"));
  if (kinds != 1) throw ConfigError(file + ": key 'path' needs exactly one of 'segments', 'waypoints' or 'random'");

  if (path.has("segments")) {
    int index = 0;
    for (const auto& item : detail::listItems(path, "segments")) {
      const std::string what = "path.segments[" + std::to_string(index++) + "]";
      if (!item.isMap() || item.node().size() != 1) item.fail("", "expected one of straight, turn, arc, side");
      const std::string kind = item.node().begin()->first.Scalar();
      const detail::YamlItem arg(item.node()[kind], file, what + "." + kind);
      if (kind == "straight") {
        if (arg.isScalar()) {
          straight(planner, gait, arg.scalarNumber(), gait.step_length, false, what);
        } else {
          const double length = arg.number("length");
          const double step_length = arg.positive("step_length", gait.step_length);
          const bool step_to = arg.flag("step_to", false);
          arg.finish();
          straight(planner, gait, length, step_length, step_to, what);
        }
      } else if (kind == "turn") {
        turn(planner, gait, arg.scalarNumber() * kDeg, what);
      } else if (kind == "side") {
        side(planner, gait, arg.scalarNumber(), what);
      } else if (kind == "arc") {
        const double radius = arg.positive("radius"), angle = arg.number("angle_deg") * kDeg;
        arg.finish();
        arc(planner, gait, radius, angle, what);
      } else {
        item.fail(kind, "unknown segment '" + kind + "' (straight, turn, arc, side)");
      }
    }
  } else if (path.has("waypoints")) {
    int index = 0;
    for (const auto& item : detail::listItems(path, "waypoints")) {
      const std::string what = "path.waypoints[" + std::to_string(index++) + "]";
      if (!item.node().IsSequence() || item.node().size() != 2) item.fail("", "expected [x, y]");
      goTo(planner, gait, item.node()[0].as<double>(), item.node()[1].as<double>(), what);
    }
    if (path.has("final_yaw_deg")) {
      turn(planner, gait, wrapAngle(path.get<double>("final_yaw_deg") * kDeg - planner.frame().yaw),
           "path.final_yaw_deg");
    }
  } else {
    const Config random = path.section("random");
    const double length = random.getInRange<double>("length", 0.1, 1000.0);
    const double min_leg = random.getInRange<double>("min_leg", 0.1, 100.0, 0.8);
    const double max_leg = random.getInRange<double>("max_leg", min_leg, 100.0, 2.0);
    const double clearance = random.getInRange<double>("clearance", 0.0, 5.0, 0.4);
    const double max_turn = random.getInRange<double>("max_turn_deg", 0.0, 180.0, 120.0) * kDeg;
    std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ULL + 17);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    double walked = 0.0;
    int leg = 0;
    while (walked < length - 1e-6) {
      bool found = false;
      for (int attempt = 0; attempt < 500 && !found; ++attempt) {
        const double remaining = length - walked;
        double leg_length = min_leg + (max_leg - min_leg) * unit(rng);
        if (remaining < leg_length + min_leg / 2) leg_length = remaining;  // no tiny last leg
        const double turn_angle = (2 * unit(rng) - 1) * max_turn;
        Pose2 w = planner.frame();
        w.yaw = wrapAngle(w.yaw + turn_angle);
        if (!legIsFree(world, w, planner.groundZ(), leg_length, clearance)) continue;
        const std::string what = "path.random leg " + std::to_string(leg++);
        turn(planner, gait, turn_angle, what);
        straight(planner, gait, leg_length, gait.step_length, false, what);
        walked += leg_length;
        found = true;
      }
      if (!found) {
        throw ConfigError(file + ": path.random: no free straight leg found from (" +
                          std::to_string(planner.frame().x) + ", " + std::to_string(planner.frame().y) +
                          ") after 500 tries (start in a more open place, or lower min_leg / clearance)");
      }
    }
  }
  path_file.requireAllKeysUsed();
  FootstepPlan plan = planner.take();
  plan.name = name;
  plan.gait = gait;
  return plan;
}

}  // namespace hmcl::sim
