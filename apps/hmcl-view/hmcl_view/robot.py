"""The robot's sensor frames relative to the torso, from an hmcl robot config and its URDF.

Reads the same keys as hmcl-localize (robot.urdf, torso_link, laser_frame, depth_frame,
channels.*) with hmcl's `include:` rule (the including file wins), and evaluates the URDF joint
chain torso -> sensor frame for given joint positions (the head joints move the sensors).
"""
import math
import os
import xml.etree.ElementTree as ET

import numpy as np
import yaml

from . import geometry

DEFAULT_CHANNELS = {
    "joint_state": "JOINT_STATE", "imu": "IMU", "foot_contact": "FOOT_CONTACT", "scan": "SCAN",
    "depth_points": "DEPTH_POINTS", "odometry": "ODOMETRY", "pose_estimate": "POSE_ESTIMATE",
    "particles": "PARTICLES", "localization_status": "LOCALIZATION_STATUS",
    "initial_pose": "INITIAL_POSE", "ground_truth": "GROUND_TRUTH",
}


class ConfigError(Exception):
    pass


def _merge(base, override):
    out = dict(base)
    for key, value in override.items():
        out[key] = _merge(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


class UsageError(ConfigError):
    """A bad command line (exit code 2, as hmcl's apps)."""


# The keys hmcl-view reads; --set of any other key is refused (the C++ apps refuse unknown keys).
VIEWER_KEYS = ("robot.urdf", "robot.torso_link", "robot.laser_frame", "robot.depth_frame", "robot.frames",
               "channels", "beams.min_range", "beams.max_range", "raycast.sigma_hit")


def parse_overrides(assignments):
    """["channels.scan=SCAN2", ...] -> a YAML layer above the config file, with the rules of the C++
    apps' --set (hmcl/core/config_overrides.hpp): KEY=VALUE, a dotted key, the value read as YAML."""
    layer, seen = {}, {}
    for text in assignments:
        key, eq, value_text = text.partition("=")
        if not eq:
            raise UsageError(f"--set '{text}': expected KEY=VALUE, e.g. channels.scan=SCAN2")
        parts = key.split(".")
        if not all(p and all(c.isalnum() or c in "_-" for c in p) for p in parts):
            raise UsageError(f"--set '{text}': '{key}' is not a dotted config key like channels.scan")
        if not any(key == k or key.startswith(k + ".") or k.startswith(key + ".") for k in VIEWER_KEYS):
            raise UsageError(f"--set {key}: not a key hmcl-view reads ({', '.join(VIEWER_KEYS)})")
        for other in seen:
            if other.startswith(key + ".") or key.startswith(other + "."):
                raise UsageError(f"--set {other} and --set {key} conflict (one contains the other)")
        if key in seen:
            if seen[key] != value_text:
                raise UsageError(f"--set {key} given twice with different values ('{seen[key]}' and '{value_text}')")
            continue
        seen[key] = value_text
        try:
            value = yaml.safe_load(value_text)
        except yaml.YAMLError as e:
            raise UsageError(f"--set {key}={value_text}: YAML syntax error in the value: {e}") from e
        node = layer
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = value_text if value is None else value  # "" stays an empty string
    return layer


def load_config(path, overrides=None, _seen=None):
    """A YAML config with its includes resolved (paths relative to the including file), and the
    --set layer of parse_overrides above it."""
    if overrides:
        merged = _merge(load_config(path, None, _seen), overrides)
        merged["_set"] = overrides
        return merged
    path = os.path.abspath(path)
    seen = set() if _seen is None else _seen
    if path in seen:
        raise ConfigError(f"{path}: include cycle")
    seen.add(path)
    try:
        with open(path) as f:
            data = yaml.safe_load(f) or {}
    except (OSError, yaml.YAMLError) as e:
        raise ConfigError(f"{path}: {e}") from e
    includes = data.pop("include", [])
    merged = {}
    for inc in [includes] if isinstance(includes, str) else includes:
        merged = _merge(merged, load_config(os.path.join(os.path.dirname(path), inc), None, seen))
    merged = _merge(merged, data)
    merged.setdefault("_files", {})[path] = True
    merged["_path"] = path
    return merged


class _Joint:
    def __init__(self, element, file):
        self.name = element.get("name")
        self.type = element.get("type")
        self.parent = element.find("parent").get("link")
        self.child = element.find("child").get("link")
        origin = element.find("origin")
        xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
        rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
        self.origin = np.eye(4)
        self.origin[:3, :3] = geometry.rpy_matrix(*rpy)
        self.origin[:3, 3] = xyz
        axis = element.find("axis")
        self.axis = [float(v) for v in axis.get("xyz").split()] if axis is not None else [1.0, 0.0, 0.0]
        if self.type not in ("fixed", "revolute", "continuous", "prismatic"):
            raise ConfigError(f"{file}: joint {self.name}: type {self.type} not supported")

    def transform(self, position):
        m = self.origin.copy()
        if self.type in ("revolute", "continuous"):
            motion = np.eye(4)
            motion[:3, :3] = geometry.axis_angle_matrix(self.axis, position)
            m = m @ motion
        elif self.type == "prismatic":
            motion = np.eye(4)
            motion[:3, 3] = np.asarray(self.axis) / np.linalg.norm(self.axis) * position
            m = m @ motion
        return m


class SensorChain:
    """torso -> sensor frame through the URDF joints; moving joints read from JOINT_STATE."""

    def __init__(self, joints):
        self.joints = joints
        self.moving = [j.name for j in joints if j.type != "fixed"]

    def pose(self, joint_positions):
        m = np.eye(4)
        for j in self.joints:
            m = m @ j.transform(joint_positions.get(j.name, 0.0))
        return m


def _configured_frame(name, spec, file):
    """robot.frames.NAME {parent, xyz, rpy}: a fixed frame the URDF lacks (as hmcl's RobotConfig)."""
    if not isinstance(spec, dict) or "parent" not in spec:
        raise ConfigError(f"{file}: robot.frames.{name} needs a parent")
    xyz = " ".join(str(float(v)) for v in spec.get("xyz", [0, 0, 0]))
    rpy = " ".join(str(float(v)) for v in spec.get("rpy", [0, 0, 0]))
    return ET.fromstring(f'<joint name="{name}_configured" type="fixed"><parent link="{spec["parent"]}"/>'
                         f'<child link="{name}"/><origin xyz="{xyz}" rpy="{rpy}"/></joint>')


def _chain(urdf_path, root_link, tip_link, frames=None, file=""):
    try:
        tree = ET.parse(urdf_path)
    except (OSError, ET.ParseError) as e:
        raise ConfigError(f"{urdf_path}: {e}") from e
    elements = list(tree.getroot().iter("joint"))
    elements += [_configured_frame(name, spec, file) for name, spec in (frames or {}).items()]
    by_child = {}
    for element in elements:
        joint = _Joint(element, urdf_path)
        by_child[joint.child] = joint
    joints, link = [], tip_link
    while link != root_link:
        if link not in by_child:
            raise ConfigError(f"{urdf_path}: no joint chain from {root_link} to {tip_link} (stuck at {link})")
        joints.append(by_child[link])
        link = by_child[link].parent
    return SensorChain(list(reversed(joints)))


class Robot:
    """Sensor chains and channel names of one robot config."""

    def __init__(self, config_path, overrides=None):
        config = load_config(config_path, overrides)
        self.config_path = config["_path"]
        robot = config.get("robot") or {}
        self.channels = dict(DEFAULT_CHANNELS)
        self.channels.update(config.get("channels") or {})
        self.chains = {}
        urdf = robot.get("urdf")
        torso = robot.get("torso_link")
        if not urdf or not torso:
            raise ConfigError(f"{self.config_path}: robot.urdf and robot.torso_link are required")
        # The URDF path is relative to the file that names it; hmcl's robot files sit beside their URDF.
        urdf_path = urdf if os.path.isabs(urdf) else None
        if urdf_path is None:
            # A relative path from --set is relative to the working directory, as in the C++ apps.
            from_set = "urdf" in ((config.get("_set") or {}).get("robot") or {})
            for folder in [os.getcwd()] if from_set else [os.path.dirname(f) for f in config["_files"]]:
                candidate = os.path.join(folder, urdf)
                if os.path.exists(candidate):
                    urdf_path = candidate
                    break
        if urdf_path is None:
            raise ConfigError(f"--set robot.urdf={urdf}: not found in the working directory" if from_set else
                              f"{self.config_path}: robot.urdf {urdf} not found beside the config files")
        for sensor, key in (("laser", "laser_frame"), ("depth", "depth_frame")):
            if robot.get(key):
                self.chains[sensor] = _chain(urdf_path, torso, robot[key], robot.get("frames"), self.config_path)


def parse_pose6(text):
    """x,y,z,roll,pitch,yaw (m, rad) -> 4x4."""
    try:
        v = [float(s) for s in text.split(",")]
    except ValueError:
        v = []
    if len(v) != 6 or not all(math.isfinite(x) for x in v):
        raise ConfigError(f"'{text}' is not six comma-separated numbers x,y,z,roll,pitch,yaw")
    m = np.eye(4)
    m[:3, :3] = geometry.rpy_matrix(v[3], v[4], v[5])
    m[:3, 3] = v[:3]
    return m
