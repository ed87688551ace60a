#include "synthetic_walk.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>

namespace hmcl::test {
namespace {

Eigen::Isometry3d planar(double x, double y, double z, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

Pose2 offset(const Pose2& c, double lateral) {
  return {c.x - lateral * std::sin(c.yaw), c.y + lateral * std::cos(c.yaw), c.yaw};
}

double smoothstep(double s) { return s * s * (3 - 2 * s); }

Eigen::Matrix<double, 6, 1> poseError(const Eigen::Isometry3d& actual, const Eigen::Isometry3d& wanted) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = actual.translation() - wanted.translation();
  const Eigen::AngleAxisd r(actual.linear() * wanted.linear().transpose());
  e.tail<3>() = r.angle() * r.axis();
  return e;
}

// Solves both legs for the given sole poses in the world, with the torso at `torso_guess` except
// for a free yaw. Unknowns: the union of both legs' joints, then the torso yaw.
class LegIk {
 public:
  LegIk(const kinematics::RobotModel& model, const kinematics::RobotConfig& robot,
        const kinematics::JointPositions& seed)
      : left_(model.chain(robot.torso_link, robot.left_sole_link)),
        right_(model.chain(robot.torso_link, robot.right_sole_link)) {
    for (const auto* chain : {&left_, &right_}) {
      for (const auto& j : chain->jointNames()) {
        if (std::find(joints_.begin(), joints_.end(), j) == joints_.end()) joints_.push_back(j);
      }
    }
    x_ = Eigen::VectorXd::Zero(static_cast<int>(joints_.size()) + 1);
    // Knees bent, so the solver starts on the right side of the singular stretched leg.
    for (size_t i = 0; i < joints_.size(); ++i) {
      const auto seeded = seed.find(joints_[i]);
      if (!seed.empty()) {
        if (seeded != seed.end()) x_[static_cast<int>(i)] = seeded->second;
        continue;
      }
      if (joints_[i].find("KneePitch") != std::string::npos) x_[static_cast<int>(i)] = 0.6;
      if (joints_[i].find("HipPitch") != std::string::npos || joints_[i].find("AnklePitch") != std::string::npos) {
        x_[static_cast<int>(i)] = -0.3;
      }
    }
  }
  const std::vector<std::string>& joints() const { return joints_; }

  // Returns the torso pose; the joint solution is in solution().
  Eigen::Isometry3d solve(const Eigen::Isometry3d& torso_guess, const Eigen::Isometry3d& left_sole,
                          const Eigen::Isometry3d& right_sole) {
    const int n = static_cast<int>(x_.size());
    x_[n - 1] = 0;
    Eigen::Matrix<double, 12, 1> r = residual(x_, torso_guess, left_sole, right_sole);
    for (int iter = 0; iter < 100 && r.norm() > 1e-13; ++iter) {
      Eigen::MatrixXd jac(12, n);
      const double h = 1e-7;
      for (int k = 0; k < n; ++k) {
        Eigen::VectorXd xp = x_;
        xp[k] += h;
        jac.col(k) = (residual(xp, torso_guess, left_sole, right_sole) - r) / h;
      }
      x_ -= jac.colPivHouseholderQr().solve(r);
      r = residual(x_, torso_guess, left_sole, right_sole);
    }
    if (!(r.norm() <= 1e-10)) {
      throw std::runtime_error("synthetic walk IK did not converge: |r| = " + std::to_string(r.norm()));
    }
    return torso(x_, torso_guess);
  }
  double solution(size_t i) const { return x_[static_cast<int>(i)]; }

 private:
  static Eigen::Isometry3d torso(const Eigen::VectorXd& x, const Eigen::Isometry3d& guess) {
    return guess * planar(0, 0, 0, x[x.size() - 1]);
  }
  std::vector<double> legValues(const kinematics::KinematicChain& chain, const Eigen::VectorXd& x) const {
    std::vector<double> v;
    for (const auto& j : chain.jointNames()) {
      v.push_back(x[static_cast<int>(std::find(joints_.begin(), joints_.end(), j) - joints_.begin())]);
    }
    return v;
  }
  Eigen::Matrix<double, 12, 1> residual(const Eigen::VectorXd& x, const Eigen::Isometry3d& guess,
                                        const Eigen::Isometry3d& left_sole, const Eigen::Isometry3d& right_sole) const {
    const Eigen::Isometry3d t = torso(x, guess);
    Eigen::Matrix<double, 12, 1> r;
    r.head<6>() = poseError(t * left_.pose(legValues(left_, x)), left_sole);
    r.tail<6>() = poseError(t * right_.pose(legValues(right_, x)), right_sole);
    return r;
  }

  kinematics::KinematicChain left_, right_;
  std::vector<std::string> joints_;
  Eigen::VectorXd x_;
};

}  // namespace

std::vector<WalkSample> simulateWalk(const kinematics::RobotModel& model, const kinematics::RobotConfig& robot,
                                     const std::vector<Pose2>& centres, const WalkParams& p) {
  LegIk ik(model, robot, p.ik_seed);
  std::vector<WalkSample> samples;
  Pose2 left = offset(centres.front(), p.half_stance_width);
  Pose2 right = offset(centres.front(), -p.half_stance_width);
  int64_t utime = p.start_utime;
  double walked = 0;
  Eigen::Vector3d last_torso = Eigen::Vector3d::Zero();

  auto emit = [&](const Eigen::Isometry3d& l, const Eigen::Isometry3d& r, odometry::Support support,
                  double left_share) {
    // The torso over the midpoint of the soles, its yaw between theirs (refined by the IK).
    const double yaw_l = std::atan2(l.linear()(1, 0), l.linear()(0, 0));
    const double yaw_r = std::atan2(r.linear()(1, 0), r.linear()(0, 0));
    const double yaw = yaw_r + 0.5 * std::remainder(yaw_l - yaw_r, 2 * M_PI);
    const Eigen::Vector3d mid = 0.5 * (l.translation() + r.translation());
    WalkSample s;
    s.utime = utime;
    s.left_sole_in_world = l;
    s.right_sole_in_world = r;
    s.torso_in_world = ik.solve(planar(mid.x(), mid.y(), p.torso_height, yaw), l, r);
    for (const auto& name : model.movableJointNames()) s.q[name] = 0.0;
    for (size_t i = 0; i < ik.joints().size(); ++i) s.q[ik.joints()[i]] = ik.solution(i);
    if (s.q.count("LHipYawPitch") && model.hasJoint("RHipYawPitch")) s.q["RHipYawPitch"] = s.q["LHipYawPitch"];
    s.support = support;
    s.left_force_n = support == odometry::Support::Right  ? 0.0
                     : support == odometry::Support::Left ? p.weight_n
                                                          : left_share * p.weight_n;
    s.right_force_n = p.weight_n - s.left_force_n;
    if (!samples.empty()) walked += (s.torso_in_world.translation() - last_torso).norm();
    last_torso = s.torso_in_world.translation();
    s.walked_m = walked;
    samples.push_back(s);
    utime += p.period_us;
  };
  auto sole = [](const Pose2& f, double z) { return planar(f.x, f.y, z, f.yaw); };

  // Heel up about the toe line: the sole frame turned by `angle` about y through (toe_x, 0, 0).
  auto rolled = [&p](const Eigen::Isometry3d& flat_sole, double angle) {
    Eigen::Isometry3d roll = Eigen::Isometry3d::Identity();
    roll.translate(Eigen::Vector3d(p.toe_x, 0, 0));
    roll.rotate(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()));
    roll.translate(Eigen::Vector3d(-p.toe_x, 0, 0));
    return flat_sole * roll;
  };
  for (int k = 0; k < p.initial_samples; ++k) emit(sole(left, 0), sole(right, 0), odometry::Support::Double, 0.5);
  bool swing_left = p.left_foot_first;
  const size_t steps = centres.size();  // centres.size() - 1 steps to the centres + the closing step
  for (size_t i = 1; i <= steps; ++i) {
    const Pose2& target_centre = centres[std::min(i, centres.size() - 1)];
    const Pose2 from = swing_left ? left : right;
    const Pose2 to = offset(target_centre, swing_left ? p.half_stance_width : -p.half_stance_width);
    for (int k = 1; k <= p.single_support_samples; ++k) {
      const double s = static_cast<double>(k) / (p.single_support_samples + 1);
      const double a = smoothstep(s);
      const Pose2 f{from.x + a * (to.x - from.x), from.y + a * (to.y - from.y),
                    from.yaw + a * std::remainder(to.yaw - from.yaw, 2 * M_PI)};
      const double z = p.lift_height * std::pow(std::sin(M_PI * s), 2);
      if (swing_left) {
        emit(sole(f, z), sole(right, 0), odometry::Support::Right, 0.0);
      } else {
        emit(sole(left, 0), sole(f, z), odometry::Support::Left, 1.0);
      }
    }
    (swing_left ? left : right) = to;
    // Double support: the sole that just landed takes over the load from the other one, which
    // (late in the phase) may roll onto its toe before it lifts for the next step.
    const bool last = i == steps;
    for (int k = 0; k < p.double_support_samples; ++k) {
      const double progress = static_cast<double>(k + 1) / (p.double_support_samples + 1);
      const double new_share = p.load_transfer && !last ? progress : 0.5;
      const double left_share = swing_left ? new_share : 1.0 - new_share;
      const double roll =
          last || progress <= p.toe_roll_from ? 0.0 : p.toe_roll_deg * M_PI / 180 * (progress - p.toe_roll_from) / (1 - p.toe_roll_from);
      Eigen::Isometry3d l = sole(left, 0), r = sole(right, 0);
      (swing_left ? r : l) = rolled(swing_left ? r : l, roll);
      emit(l, r, odometry::Support::Double, left_share);
    }
    swing_left = !swing_left;
  }
  return samples;
}

std::vector<Pose2> straightLine(double length_m, double step_m) {
  std::vector<Pose2> c;
  const int n = std::max(1, static_cast<int>(std::ceil(length_m / step_m - 1e-9)));
  for (int i = 0; i <= n; ++i) c.push_back({length_m * i / n, 0, 0});
  return c;
}

std::vector<Pose2> turnInPlace(double angle_rad, double step_rad) {
  std::vector<Pose2> c;
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(angle_rad) / step_rad - 1e-9)));
  for (int i = 0; i <= n; ++i) c.push_back({0, 0, angle_rad * i / n});
  return c;
}

std::vector<Pose2> sideways(double distance_m, double step_m) {
  std::vector<Pose2> c;
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(distance_m) / step_m - 1e-9)));
  for (int i = 0; i <= n; ++i) c.push_back({0, distance_m * i / n, 0});
  return c;
}

std::vector<Pose2> arc(double radius_m, double angle_rad, double step_m) {
  std::vector<Pose2> c;
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(radius_m * angle_rad) / step_m - 1e-9)));
  for (int i = 0; i <= n; ++i) {
    const double a = angle_rad * i / n;
    c.push_back({radius_m * std::sin(a), radius_m * (1 - std::cos(a)), a});
  }
  return c;
}

}  // namespace hmcl::test
