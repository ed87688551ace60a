#include "hmcl/kinematics/robot_model.hpp"

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace hmcl::kinematics {
namespace {

Eigen::Isometry3d toIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

bool isMoving(const urdf::Joint& joint) {
  return joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS ||
         joint.type == urdf::Joint::PRISMATIC;
}

// Applies the motion of one joint on the right of `t` (t = t * M(value)).
void applyMotion(Eigen::Isometry3d& t, bool rotate, const Eigen::Vector3d& axis, double value) {
  if (rotate) {
    t.linear() = t.linear() * Eigen::AngleAxisd(value, axis).toRotationMatrix();
  } else {
    t.translation() += t.linear() * (axis * value);
  }
}

}  // namespace

Eigen::Isometry3d KinematicChain::pose(const double* q) const {
  Eigen::Isometry3d t = fixed_[0];
  for (size_t i = 0; i < motions_.size(); ++i) {
    const JointMotion& m = motions_[i];
    applyMotion(t, m.type == Motion::Rotate, m.axis, m.multiplier * q[m.index] + m.offset);
    t = t * fixed_[i + 1];
  }
  return t;
}

Eigen::Isometry3d KinematicChain::pose(const std::vector<double>& q) const {
  if (q.size() != joint_names_.size()) {
    throw KinematicsError("chain " + from_link_ + " -> " + to_link_ + " takes " +
                          std::to_string(joint_names_.size()) + " joint positions, got " + std::to_string(q.size()));
  }
  return pose(q.data());
}

Eigen::Isometry3d KinematicChain::pose(const JointPositions& q) const {
  std::vector<double> values(joint_names_.size());
  std::string missing;
  for (size_t i = 0; i < joint_names_.size(); ++i) {
    const auto it = q.find(joint_names_[i]);
    if (it == q.end()) {
      missing += (missing.empty() ? "" : ", ") + joint_names_[i];
    } else {
      values[i] = it->second;
    }
  }
  if (!missing.empty()) {
    throw KinematicsError("chain " + from_link_ + " -> " + to_link_ + ": missing joint positions for " + missing);
  }
  return pose(values.data());
}

RobotModel::RobotModel(std::shared_ptr<const urdf::ModelInterface> model, std::string source)
    : model_(std::move(model)), source_(std::move(source)) {}

RobotModel RobotModel::fromUrdfFile(const std::string& path, const std::vector<FixedFrame>& extra_frames) {
  std::ifstream file(path);
  if (!file) throw KinematicsError("cannot read URDF file '" + path + "'");
  std::stringstream text;
  text << file.rdbuf();
  return fromUrdfString(text.str(), path, extra_frames);
}

RobotModel RobotModel::fromUrdfString(const std::string& xml, const std::string& origin,
                                      const std::vector<FixedFrame>& extra_frames) {
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) {
    throw KinematicsError("invalid URDF '" + origin + "' (urdfdom could not parse it; see its message above)");
  }
  if (!model->getRoot()) throw KinematicsError("invalid URDF '" + origin + "': no root link");
  if (extra_frames.empty()) return RobotModel(model, origin);
  // Extra frames become a fixed joint and an empty link each, added to the URDF text in memory.
  std::ostringstream added;
  added.precision(17);
  for (const FixedFrame& f : extra_frames) {
    if (model->getLink(f.name)) {
      throw KinematicsError("URDF '" + origin + "' already has a link '" + f.name + "' (robot.frames." + f.name + ")");
    }
    if (!model->getLink(f.parent)) {
      throw KinematicsError("URDF '" + origin + "' has no link '" + f.parent + "' (robot.frames." + f.name +
                            ".parent)");
    }
    added << "<link name=\"" << f.name << "\"/><joint name=\"" << f.name << "_hmcl_fixed_joint\" type=\"fixed\">"
          << "<parent link=\"" << f.parent << "\"/><child link=\"" << f.name << "\"/><origin xyz=\"" << f.xyz.x()
          << " " << f.xyz.y() << " " << f.xyz.z() << "\" rpy=\"" << f.rpy.x() << " " << f.rpy.y() << " " << f.rpy.z()
          << "\"/></joint>\n";
  }
  const size_t end = xml.rfind("</robot>");
  if (end == std::string::npos) throw KinematicsError("invalid URDF '" + origin + "': no </robot>");
  const std::string extended = xml.substr(0, end) + added.str() + xml.substr(end);
  return fromUrdfString(extended, origin);
}

const std::string& RobotModel::name() const { return model_->getName(); }
bool RobotModel::hasLink(const std::string& name) const { return model_->getLink(name) != nullptr; }
bool RobotModel::hasJoint(const std::string& name) const { return model_->getJoint(name) != nullptr; }
const std::string& RobotModel::rootLink() const { return model_->getRoot()->name; }

std::string RobotModel::requireLink(const std::string& name) const {
  if (!hasLink(name)) throw KinematicsError("URDF '" + source_ + "' has no link '" + name + "'");
  return name;
}

KinematicChain RobotModel::chain(const std::string& from_link, const std::string& to_link) const {
  requireLink(from_link);
  requireLink(to_link);
  // Joints from a link up to the root, nearest first.
  auto jointsToRoot = [this](const std::string& link) {
    std::vector<urdf::JointConstSharedPtr> joints;
    for (urdf::LinkConstSharedPtr l = model_->getLink(link); l && l->parent_joint; l = l->getParent()) {
      joints.push_back(l->parent_joint);
    }
    return joints;
  };
  std::vector<urdf::JointConstSharedPtr> up = jointsToRoot(from_link);
  std::vector<urdf::JointConstSharedPtr> down = jointsToRoot(to_link);
  // Drop the joints the two paths share (above the lowest common ancestor).
  while (!up.empty() && !down.empty() && up.back() == down.back()) {
    up.pop_back();
    down.pop_back();
  }
  std::reverse(down.begin(), down.end());

  KinematicChain chain;
  chain.from_link_ = from_link;
  chain.to_link_ = to_link;
  chain.fixed_.push_back(Eigen::Isometry3d::Identity());

  auto sourceOf = [this](const urdf::Joint& joint, double& multiplier, double& offset) {
    const urdf::Joint* j = &joint;
    multiplier = 1.0;
    offset = 0.0;
    for (int depth = 0; j->mimic; ++depth) {
      const urdf::JointConstSharedPtr source = model_->getJoint(j->mimic->joint_name);
      if (!source || depth > 32) {
        throw KinematicsError("URDF '" + source_ + "': joint '" + j->name + "' mimics unknown joint '" +
                              j->mimic->joint_name + "'");
      }
      // value = k·j + c and j = m·source + o, so value = k·m·source + k·o + c
      offset = multiplier * j->mimic->offset + offset;
      multiplier *= j->mimic->multiplier;
      j = source.get();
    }
    return j->name;
  };

  auto addJoint = [&](const urdf::Joint& joint, bool upwards) {
    if (joint.type == urdf::Joint::FLOATING || joint.type == urdf::Joint::PLANAR) {
      throw KinematicsError("URDF '" + source_ + "': joint '" + joint.name + "' on the chain " + from_link + " -> " +
                            to_link + " is floating or planar, which has no joint position to compute with");
    }
    const Eigen::Isometry3d origin = toIsometry(joint.parent_to_joint_origin_transform);
    if (!isMoving(joint)) {
      chain.fixed_.back() = chain.fixed_.back() * (upwards ? origin.inverse() : origin);
      return;
    }
    KinematicChain::JointMotion motion;
    motion.type = joint.type == urdf::Joint::PRISMATIC ? KinematicChain::Motion::Translate
                                                       : KinematicChain::Motion::Rotate;
    motion.axis = Eigen::Vector3d(joint.axis.x, joint.axis.y, joint.axis.z);
    if (motion.axis.norm() < 1e-12) {
      throw KinematicsError("URDF '" + source_ + "': joint '" + joint.name + "' has a zero axis");
    }
    motion.axis.normalize();
    const std::string source_name = sourceOf(joint, motion.multiplier, motion.offset);
    auto it = std::find(chain.joint_names_.begin(), chain.joint_names_.end(), source_name);
    motion.index = static_cast<int>(it - chain.joint_names_.begin());
    if (it == chain.joint_names_.end()) chain.joint_names_.push_back(source_name);
    if (upwards) {
      // (O * M(v))^-1 = M(-v) * O^-1: the motion of a joint about (along) a fixed axis inverts by negation.
      motion.multiplier = -motion.multiplier;
      motion.offset = -motion.offset;
      chain.motions_.push_back(motion);
      chain.fixed_.push_back(origin.inverse());
    } else {
      chain.fixed_.back() = chain.fixed_.back() * origin;
      chain.motions_.push_back(motion);
      chain.fixed_.push_back(Eigen::Isometry3d::Identity());
    }
  };
  for (const auto& joint : up) addJoint(*joint, true);
  for (const auto& joint : down) addJoint(*joint, false);
  return chain;
}

std::vector<std::string> RobotModel::movableJointNames() const {
  std::vector<std::string> names;
  for (const auto& [name, joint] : model_->joints_) {
    if (isMoving(*joint) && !joint->mimic) names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<MimicJoint> RobotModel::mimicJoints() const {
  std::vector<MimicJoint> mimics;
  for (const auto& [name, joint] : model_->joints_) {
    if (!joint->mimic || !isMoving(*joint)) continue;
    MimicJoint m{name, joint->mimic->joint_name, joint->mimic->multiplier, joint->mimic->offset};
    for (int depth = 0;; ++depth) {
      const urdf::JointConstSharedPtr source = model_->getJoint(m.source);
      if (!source || depth > 32) {
        throw KinematicsError("URDF '" + source_ + "': joint '" + name + "' mimics unknown joint '" + m.source + "'");
      }
      if (!source->mimic) break;
      m.offset = m.multiplier * source->mimic->offset + m.offset;
      m.multiplier *= source->mimic->multiplier;
      m.source = source->mimic->joint_name;
    }
    mimics.push_back(m);
  }
  return mimics;  // std::map order: sorted by name
}

JointPositions RobotModel::withMimicJoints(const JointPositions& q) const {
  JointPositions out = q;
  for (const MimicJoint& m : mimicJoints()) {
    const auto it = q.find(m.source);
    if (it != q.end()) out[m.joint] = m.multiplier * it->second + m.offset;
  }
  return out;
}

std::pair<double, double> RobotModel::jointLimits(const std::string& name) const {
  const urdf::JointConstSharedPtr joint = model_->getJoint(name);
  if (!joint) throw KinematicsError("URDF '" + source_ + "' has no joint '" + name + "'");
  if (joint->type == urdf::Joint::CONTINUOUS) {
    return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  }
  if (!isMoving(*joint)) throw KinematicsError("URDF '" + source_ + "': joint '" + name + "' does not move");
  if (!joint->limits) throw KinematicsError("URDF '" + source_ + "': joint '" + name + "' has no limits");
  return {joint->limits->lower, joint->limits->upper};
}

double RobotModel::totalMass() const {
  double mass = 0.0;
  for (const auto& [name, link] : model_->links_) {
    if (link->inertial) mass += link->inertial->mass;
  }
  return mass;
}

}  // namespace hmcl::kinematics
