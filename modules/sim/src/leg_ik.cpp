#include "hmcl/sim/leg_ik.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace hmcl::sim {

LegIk::LegIk(const kinematics::RobotModel& model, const kinematics::RobotConfig& robot,
             const kinematics::JointPositions& seed) {
  robot.requireSoles("the walking simulator");
  chains_[0] = model.chain(robot.torso_link, robot.left_sole_link);
  chains_[1] = model.chain(robot.torso_link, robot.right_sole_link);
  for (int leg = 0; leg < 2; ++leg) {
    for (const std::string& name : chains_[leg].jointNames()) {
      auto it = std::find(names_.begin(), names_.end(), name);
      if (it == names_.end()) {
        names_.push_back(name);
        it = names_.end() - 1;
      }
      index_[leg].push_back(static_cast<int>(it - names_.begin()));
    }
  }
  for (const std::string& name : names_) {
    const auto [lo, hi] = model.jointLimits(name);
    lower_.push_back(lo);
    upper_.push_back(hi);
    const auto seeded = seed.find(name);
    q_.push_back(std::clamp(seeded == seed.end() ? 0.0 : seeded->second, lo, hi));
  }
}

Eigen::Isometry3d LegIk::chainPose(int leg, const std::vector<double>& q) const {
  double values[32];
  for (size_t i = 0; i < index_[leg].size(); ++i) values[i] = q[static_cast<size_t>(index_[leg][i])];
  return chains_[leg].pose(values);
}

Eigen::Isometry3d LegIk::leftSoleInTorso() const { return chainPose(0, q_); }
Eigen::Isometry3d LegIk::rightSoleInTorso() const { return chainPose(1, q_); }

LegIk::Result LegIk::solve(const Eigen::Isometry3d& torso, const Eigen::Isometry3d& left_sole,
                           const Eigen::Isometry3d& right_sole) {
  // Unknowns: the joints, then a torso yaw offset and a torso height offset. The offsets carry a
  // weak prior towards zero: where the soles are reachable from the desired torso they stay ~0;
  // near the edge of the workspace the torso turns or dips a little instead of the soles missing.
  const int nq = static_cast<int>(q_.size());
  const int n = nq + 2;
  constexpr double kPrior = 1e-3;
  const Eigen::Isometry3d* targets[2] = {&left_sole, &right_sole};

  auto residual = [&](const std::vector<double>& q, double yaw, double dz) {
    Eigen::Isometry3d t = torso;
    t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * torso.linear();
    t.translation().z() += dz;
    Eigen::Matrix<double, 14, 1> e;
    for (int leg = 0; leg < 2; ++leg) {
      const Eigen::Isometry3d p = t * chainPose(leg, q);
      e.segment<3>(6 * leg) = p.translation() - targets[leg]->translation();
      const Eigen::AngleAxisd r(targets[leg]->linear().transpose() * p.linear());
      e.segment<3>(6 * leg + 3) = r.axis() * r.angle();
    }
    e[12] = kPrior * yaw;
    e[13] = kPrior * dz;
    return e;
  };

  Result result;
  std::vector<double> q = q_, probe;
  double yaw = yaw_offset_, dz = height_offset_;
  Eigen::Matrix<double, 14, 1> e = residual(q, yaw, dz);
  Eigen::MatrixXd jacobian(14, n);
  constexpr double h = 1e-7;
  for (int iteration = 0; iteration < 60; ++iteration) {
    for (int j = 0; j < n; ++j) {
      probe = q;
      double yaw_probe = yaw, dz_probe = dz;
      if (j < nq) {
        probe[static_cast<size_t>(j)] += h;
      } else if (j == nq) {
        yaw_probe += h;
      } else {
        dz_probe += h;
      }
      jacobian.col(j) = (residual(probe, yaw_probe, dz_probe) - e) / h;
    }
    // Joints at a limit that the step would push further out are held (their columns dropped),
    // so the other unknowns take up the motion instead of the clamp silently eating it.
    Eigen::VectorXd delta;
    for (int pass = 0; pass < 3; ++pass) {
      const Eigen::MatrixXd normal = jacobian.transpose() * jacobian + 1e-12 * Eigen::MatrixXd::Identity(n, n);
      delta = -normal.ldlt().solve(jacobian.transpose() * e);
      bool held = false;
      for (int j = 0; j < nq; ++j) {
        const double next = q[static_cast<size_t>(j)] + delta[j];
        if ((next < lower_[static_cast<size_t>(j)] || next > upper_[static_cast<size_t>(j)]) &&
            jacobian.col(j).squaredNorm() > 0) {
          jacobian.col(j).setZero();
          held = true;
        }
      }
      if (!held) break;
    }
    const double largest = delta.cwiseAbs().maxCoeff();
    if (largest > 0.3) delta *= 0.3 / largest;
    for (int j = 0; j < nq; ++j) {
      q[static_cast<size_t>(j)] = std::clamp(q[static_cast<size_t>(j)] + delta[j], lower_[static_cast<size_t>(j)],
                                             upper_[static_cast<size_t>(j)]);
    }
    yaw += delta[nq];
    dz += delta[nq + 1];
    e = residual(q, yaw, dz);
    result.iterations = iteration + 1;
    if (largest < 1e-11) break;
  }
  q_ = q;
  yaw_offset_ = yaw;
  height_offset_ = dz;
  result.torso_yaw_offset = yaw;
  result.torso_height_offset = dz;
  for (int leg = 0; leg < 2; ++leg) {
    result.position_error = std::max(result.position_error, e.segment<3>(6 * leg).norm());
    result.rotation_error = std::max(result.rotation_error, e.segment<3>(6 * leg + 3).norm());
  }
  return result;
}

}  // namespace hmcl::sim
