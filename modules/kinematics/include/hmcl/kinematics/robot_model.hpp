// A robot's kinematic tree from a URDF (parsed by urdfdom) and forward kinematics along the chain
// between any two of its links.
#pragma once

#include <Eigen/Geometry>

#include <memory>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace urdf {
class ModelInterface;
}

namespace hmcl::kinematics {

// Any kinematics problem; the message names the file, link or joint at fault.
class KinematicsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Joint positions by URDF joint name: rad for revolute/continuous, m for prismatic.
using JointPositions = std::unordered_map<std::string, double>;

// The joints between two links, compiled for fast forward kinematics: a product of fixed
// transforms (joint origins, merged where no joint moves between them) and joint motions.
class KinematicChain {
 public:
  const std::string& fromLink() const { return from_link_; }
  const std::string& toLink() const { return to_link_; }
  // Independent movable joints this chain depends on (mimic joints resolved to their source), in a fixed order.
  const std::vector<std::string>& jointNames() const { return joint_names_; }
  // Pose of toLink's frame expressed in fromLink's frame. Missing joints -> KinematicsError naming them.
  Eigen::Isometry3d pose(const JointPositions& q) const;
  // Fast path: q[i] is the position of jointNames()[i].
  Eigen::Isometry3d pose(const double* q) const;
  Eigen::Isometry3d pose(const std::vector<double>& q) const;
  // Number of moving joints along the chain (mimic joints included).
  size_t numMovingJoints() const { return motions_.size(); }

 private:
  friend class RobotModel;
  enum class Motion { Rotate, Translate };
  struct JointMotion {
    Motion type;
    Eigen::Vector3d axis;  // unit vector
    int index;             // into joint_names_
    double multiplier;     // value = multiplier * q[index] + offset (sign folded in for chains run upwards)
    double offset;
  };

  std::string from_link_, to_link_;
  std::vector<std::string> joint_names_;
  // pose = fixed_[0] * M(motions_[0]) * fixed_[1] * ... * M(motions_[n-1]) * fixed_[n]
  std::vector<Eigen::Isometry3d> fixed_;
  std::vector<JointMotion> motions_;
};

// A joint that follows another: position = multiplier · source + offset.
struct MimicJoint {
  std::string joint, source;
  double multiplier, offset;
};

// A frame the URDF lacks, fixed to one of its links (e.g. a sole below the ankle roll link).
struct FixedFrame {
  std::string name, parent;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();  // origin in the parent frame [m]
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();  // fixed-axis roll, pitch, yaw as in URDF [rad]
};

class RobotModel {
 public:
  // KinematicsError naming the file when it is missing or not a valid URDF. `extra_frames` are
  // added to the model (the file is not changed); each must be new and hang from an existing link.
  static RobotModel fromUrdfFile(const std::string& path, const std::vector<FixedFrame>& extra_frames = {});
  // From URDF text; `origin` names it in messages.
  static RobotModel fromUrdfString(const std::string& xml, const std::string& origin = "<string>",
                                   const std::vector<FixedFrame>& extra_frames = {});

  const std::string& source() const { return source_; }
  const std::string& name() const;
  bool hasLink(const std::string& name) const;
  bool hasJoint(const std::string& name) const;
  const std::string& rootLink() const;
  // Any two links (up and down the tree). KinematicsError naming an absent link or an unsupported
  // joint type (floating, planar) on the way.
  KinematicChain chain(const std::string& from_link, const std::string& to_link) const;
  // All non-fixed, non-mimic joints, sorted by name.
  std::vector<std::string> movableJointNames() const;
  // All mimic joints, resolved to their independent source (chains of mimics folded), sorted by name.
  std::vector<MimicJoint> mimicJoints() const;
  // `q` plus the position of every mimic joint whose source is in `q` (e.g. for a joint_state).
  JointPositions withMimicJoints(const JointPositions& q) const;
  // Joint limits (lower, upper) in rad or m; ±infinity for continuous joints. KinematicsError for an
  // unknown or fixed joint.
  std::pair<double, double> jointLimits(const std::string& joint) const;
  // Sum of the links' inertial masses [kg]; 0 for a URDF without <inertial> (e.g. hmcl's Nao).
  double totalMass() const;

 private:
  RobotModel(std::shared_ptr<const urdf::ModelInterface> model, std::string source);
  std::string requireLink(const std::string& name) const;

  std::shared_ptr<const urdf::ModelInterface> model_;
  std::string source_;
};

}  // namespace hmcl::kinematics
