"""Turns hmcl's LCM messages into Rerun entities. Time is the messages' utime, never receive time.

Entities (all positions in the map frame, metres):
  world/map, world/map_above      occupied cell centres, coloured by height (static); above = more
                                  than 1.8 m over the floor (ceilings), hidden by default
  world/particles                 particle positions coloured by weight; world/particles/heading arrows
  world/estimate                  POSE_ESTIMATE heading arrow; world/estimate/ellipse the 95 % xy ellipse
  world/trails/{estimate,ground_truth,odometry}   trails (odometry aligned to the first ground truth
                                  or, without one, to the first TRACKING estimate)
  world/scan                      the current scan's endpoints at the estimate, coloured by fit
  world/depth                     the current depth cloud at the estimate
  status/*                        every numeric LOCALIZATION_STATUS field; status/mode_change text
  error/{xy_m,yaw_deg}            estimate vs GROUND_TRUTH (interpolated at the estimate's utime)
  height/{odometry_torso_height,estimate_z,ground_truth_z}
"""
import bisect
import collections
import math

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from scipy.spatial import cKDTree

import hmcl

from . import colors, geometry

MODE_NAMES = {0: "TRACKING", 1: "GLOBAL", 2: "LOST", 3: "UNINITIALIZED"}
TIMELINE = "utime"
# utimes from 2001-09 on are wall-clock time (shown as dates); smaller ones are durations from 0.
_WALL_CLOCK_UTIME = 10 ** 15
# Rerun reads negative radii as screen sizes (UI points): particles and scans stay visible in big maps.
UI_POINTS = -1.0


def map_cut_height(cells, above_floor=1.8):
    """Cells above this z (the floor, i.e. the 2nd z percentile, + 1.8 m: ceilings) are hidden by default."""
    return float(np.percentile(cells[:, 2], 2)) + above_floor if len(cells) else 0.0


def blueprint(cells):
    """3D view looking down on the whole map at an angle (ceiling hidden), the plots beside it."""
    lo, hi = cells.min(axis=0).astype(float), cells.max(axis=0).astype(float)
    centre, size = (lo + hi) / 2, hi - lo
    extent = max(size[0], size[1], 1.0)
    eye = rrb.EyeControls3D(position=[centre[0], centre[1] - 0.35 * extent, lo[2] + 0.55 * extent],
                            look_target=[centre[0], centre[1], lo[2]], eye_up=[0, 0, 1])
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="world", name="map, particles, estimate, scan", eye_controls=eye,
                              overrides={"world/map_above": rrb.EntityBehavior(visible=False)}),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="status", name="LOCALIZATION_STATUS",
                                   contents=["+ /status/**", "- /status/num_particles",
                                             "- /status/effective_sample_size", "- /status/num_updates"]),
                rrb.TimeSeriesView(origin="status", name="particles and N_eff",
                                   contents=["+ /status/num_particles", "+ /status/effective_sample_size"]),
                rrb.TimeSeriesView(origin="error", name="error vs GROUND_TRUTH"),
                rrb.TimeSeriesView(origin="height", name="torso height [m]"),
            ),
            column_shares=[3, 1],
        ),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(state="collapsed"),
    )


def _fast_point_cloud(data):
    """point_cloud_t without per-point Python work: fingerprint, utime, n, n x 3 big-endian floats."""
    if data[:8] != hmcl.point_cloud_t._get_packed_fingerprint():
        raise ValueError("not a point_cloud_t")
    utime = int.from_bytes(data[8:16], "big", signed=True)
    n = int.from_bytes(data[16:20], "big", signed=True)
    if n < 0 or len(data) < 20 + 12 * n:
        raise ValueError("truncated point_cloud_t")
    return utime, np.frombuffer(data, dtype=">f4", count=3 * n, offset=20).reshape(n, 3).astype(np.float32)


class Trail:
    """A growing polyline, thinned to `min_step` metres, logged at most every `interval_us`."""

    # The whole polyline is logged each time: at most 5000 points x 4 Hz keeps long live runs cheap.
    def __init__(self, entity, color, min_step=0.01, interval_us=250_000, max_points=5000):
        self.entity, self.color = entity, color
        self.min_step, self.interval_us, self.max_points = min_step, interval_us, max_points
        self.points = []
        self.last_logged_utime = None
        self.logged_points = 0

    def add(self, utime, p, transform=None, log=True):
        p = np.asarray(p, dtype=float)
        if self.points and np.linalg.norm(p - self.points[-1]) < self.min_step:
            return False
        self.points.append(p)
        del self.points[:-self.max_points]
        return log and self.maybe_log(utime, transform)

    def maybe_log(self, utime, transform=None, force=False):
        if not self.points or not (force or self.last_logged_utime is None
                                   or utime - self.last_logged_utime >= self.interval_us):
            return False
        pts = np.array(self.points)
        if transform is not None:
            pts = geometry.transform_points(transform, pts)
        rr.log(self.entity, rr.LineStrips3D([pts], colors=[self.color], radii=[UI_POINTS * 2.5]))
        self.last_logged_utime = utime
        self.logged_points = len(pts)
        return True


class Scene:
    def __init__(self, robot, cells, resolution, options):
        self.robot = robot
        self.channels = robot.channels
        self.options = options
        self.cells = cells
        self.tree = cKDTree(cells) if len(cells) else None
        self.resolution = resolution
        self.wall_clock = None
        self.last_utime = None
        self.message_index = 0
        self.counts = collections.Counter()
        self.joints = {}
        self.odometry = []  # (utime, 4x4 torso in odom), time-ordered
        self.odometry_utimes = []
        self.estimate = None  # (utime, 4x4 torso in map, mode at the time)
        self.mode = None
        self.ground_truth = []  # (utime, pos, yaw)
        self.pending_errors = []
        self.odometry_alignment = None  # map <- odom
        self.trails = {
            "estimate": Trail("world/trails/estimate", [255, 0, 255]),
            "ground_truth": Trail("world/trails/ground_truth", [0, 200, 0]),
            "odometry": Trail("world/trails/odometry", [255, 140, 0]),
        }
        self.handlers = {
            self.channels["odometry"]: self._on_odometry,
            self.channels["joint_state"]: self._on_joint_state,
            self.channels["pose_estimate"]: self._on_pose_estimate,
            self.channels["particles"]: self._on_particles,
            self.channels["localization_status"]: self._on_status,
            self.channels["ground_truth"]: self._on_ground_truth,
            self.channels["scan"]: self._on_scan,
            self.channels["depth_points"]: self._on_depth,
        }

    # ---- setup --------------------------------------------------------------------------------
    def log_static(self):
        rr.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        # Two entities so the ceiling can be hidden (by default) without losing it from the recording.
        cell_colors = colors.height_colors(self.cells[:, 2])
        below = self.cells[:, 2] <= map_cut_height(self.cells)
        for entity, keep in (("world/map", below), ("world/map_above", ~below)):
            rr.log(entity, rr.Points3D(self.cells[keep], colors=cell_colors[keep], radii=[self.resolution * 0.5]),
                   static=True)
        rr.log("legend", rr.TextDocument(
            "particles: colour = weight relative to the best (blue 1/1000 ... red best), arrows = heading\n"
            "estimate: magenta, ellipse = 95 % xy; ground truth: green; odometry: orange\n"
            "map: cells more than 1.8 m above the floor are in world/map_above, hidden (toggle it in the blueprint)\n"
            f"scan endpoints: green on the map ... red >= {3 * self.options.fit_sigma:.2f} m from any "
            "occupied cell centre\nmap: colour = height"), static=True)

    def _set_time(self, utime):
        self.last_utime = utime if self.last_utime is None else max(self.last_utime, utime)
        if self.wall_clock is None:
            self.wall_clock = utime >= _WALL_CLOCK_UTIME
        # Integer microseconds, so utimes survive exactly (float seconds would round them).
        if self.wall_clock:
            rr.set_time(TIMELINE, timestamp=np.datetime64(int(utime), "us"))
        else:
            rr.set_time(TIMELINE, duration=np.timedelta64(int(utime), "us"))

    # ---- dispatch -----------------------------------------------------------------------------
    def handle(self, channel, data):
        handler = self.handlers.get(channel)
        if handler is None:
            return
        # A second timeline, the message count, tells apart messages of equal utime (the global
        # filter publishes its prior cloud and its first update at one utime).
        self.message_index += 1
        rr.set_time("message", sequence=self.message_index)
        try:
            handler(data)
        except ValueError as e:  # wrong fingerprint or truncated: count, never crash the viewer
            self.counts["undecodable " + channel] += 1
            if self.counts["undecodable " + channel] == 1:
                print(f"hmcl-view: {channel}: cannot decode ({e}); further errors on it are counted")
            return
        self.counts[channel] += 1

    def finish(self):
        for name, trail in self.trails.items():
            if name == "odometry" and self.odometry_alignment is None:
                continue  # never aligned to the map: nothing honest to draw
            trail.maybe_log(self.last_utime, self.odometry_alignment if name == "odometry" else None, force=True)
        self._resolve_errors(final=True)

    # ---- messages -----------------------------------------------------------------------------
    def _on_joint_state(self, data):
        m = hmcl.joint_state_t.decode(data)
        self.joints.update(zip(m.joint_name, m.joint_position))

    def _on_odometry(self, data):
        m = hmcl.odometry_t.decode(data)
        self._set_time(m.utime)
        pose = geometry.pose_matrix(m.pos, m.orientation)
        if self.odometry_utimes and m.utime < self.odometry_utimes[-1]:
            return  # out of order: keep the history sorted
        self.odometry.append((m.utime, pose))
        self.odometry_utimes.append(m.utime)
        rr.log("height/odometry_torso_height", rr.Scalars(m.torso_height))
        trail = self.trails["odometry"]
        if self.odometry_alignment is None:
            trail.add(m.utime, m.pos, log=False)  # kept in odom, drawn once aligned
        else:
            trail.add(m.utime, m.pos, self.odometry_alignment)

    def _odometry_at(self, utime):
        i = bisect.bisect_left(self.odometry_utimes, utime)
        if not self.odometry:
            return None
        if i == len(self.odometry):
            i -= 1
        elif i > 0 and utime - self.odometry_utimes[i - 1] < self.odometry_utimes[i] - utime:
            i -= 1
        return self.odometry[i][1]

    def _align_odometry(self, utime, map_pose):
        odom = self._odometry_at(utime)
        if odom is None or self.odometry_alignment is not None:
            return
        self.odometry_alignment = map_pose @ np.linalg.inv(odom)
        self.trails["odometry"].maybe_log(utime, self.odometry_alignment, force=True)

    def _on_ground_truth(self, data):
        m = hmcl.pose_t.decode(data)
        self._set_time(m.utime)
        pose = geometry.pose_matrix(m.pos, m.orientation)
        self.ground_truth.append((m.utime, np.array(m.pos), geometry.yaw_of(m.orientation)))
        self.trails["ground_truth"].add(m.utime, m.pos)
        rr.log("height/ground_truth_z", rr.Scalars(m.pos[2]))
        rr.log("world/ground_truth", rr.Arrows3D(origins=[m.pos], vectors=[pose[:3, 0] * 0.3],
                                                 colors=[[0, 200, 0]], radii=[UI_POINTS * 3]))
        self._align_odometry(m.utime, pose)
        self._resolve_errors()

    def _on_pose_estimate(self, data):
        m = hmcl.pose_cov_t.decode(data)
        self._set_time(m.utime)
        pose = geometry.pose_matrix(m.pos, m.orientation)
        self.estimate = (m.utime, pose)
        cov = np.array(m.covariance).reshape(6, 6)
        rr.log("world/estimate", rr.Arrows3D(origins=[m.pos], vectors=[pose[:3, 0] * 0.3],
                                             colors=[[255, 0, 255]], radii=[UI_POINTS * 4]))
        rr.log("world/estimate/ellipse", rr.LineStrips3D([geometry.ellipse_95(cov[:2, :2], m.pos, m.pos[2])],
                                                         colors=[[255, 0, 255]], radii=[UI_POINTS * 2]))
        rr.log("height/estimate_z", rr.Scalars(m.pos[2]))
        self.trails["estimate"].add(m.utime, m.pos)
        if not self.ground_truth and self.mode == 0:
            self._align_odometry(m.utime, pose)
        self.pending_errors.append((m.utime, np.array(m.pos), geometry.yaw_of(m.orientation)))
        self._resolve_errors()

    def _resolve_errors(self, final=False):
        """Logs xy/yaw errors for estimates once ground truth brackets their utime."""
        if not self.ground_truth:
            if final:
                self.pending_errors.clear()
            return
        last_gt = self.ground_truth[-1][0]
        still = []
        for utime, pos, yaw in self.pending_errors:
            if utime > last_gt and not final:
                still.append((utime, pos, yaw))
                continue
            gt = self._ground_truth_at(utime)
            if gt is not None:
                self._set_time(utime)
                rr.log("error/xy_m", rr.Scalars(float(np.linalg.norm(pos[:2] - gt[0][:2]))))
                rr.log("error/yaw_deg", rr.Scalars(abs(math.degrees(geometry.wrap_angle(yaw - gt[1])))))
                self.counts["errors"] += 1
        self.pending_errors = still

    def _ground_truth_at(self, utime, max_gap_us=200_000):
        utimes = [g[0] for g in self.ground_truth[-2000:]]
        base = len(self.ground_truth) - len(utimes)
        i = bisect.bisect_left(utimes, utime)
        if 0 < i < len(utimes):
            (u0, p0, y0), (u1, p1, y1) = self.ground_truth[base + i - 1], self.ground_truth[base + i]
            if u1 - u0 <= max_gap_us:
                f = (utime - u0) / max(u1 - u0, 1)
                return p0 + f * (p1 - p0), y0 + f * geometry.wrap_angle(y1 - y0)
        nearest = min(((abs(g[0] - utime), g) for g in self.ground_truth[base:][max(i - 1, 0):i + 1]),
                      key=lambda x: x[0], default=None)
        if nearest is not None and nearest[0] <= max_gap_us:
            return nearest[1][1], nearest[1][2]
        return None

    def _on_particles(self, data):
        m = hmcl.particle_cloud_t.decode(data)
        self._set_time(m.utime)
        pos = np.array(m.pos, dtype=np.float32).reshape(-1, 3)
        quat = np.array(m.orientation, dtype=np.float32).reshape(-1, 4)
        c = colors.weight_colors(m.log_weight)
        rr.log("world/particles", rr.Points3D(pos, colors=c, radii=[UI_POINTS * 4]))
        rr.log("world/particles/heading", rr.Arrows3D(origins=pos, vectors=geometry.quats_to_x_axes(quat) * 0.2,
                                                      colors=c, radii=[UI_POINTS * 1]))

    def _on_status(self, data):
        m = hmcl.localization_status_t.decode(data)
        self._set_time(m.utime)
        # Every numeric field, so fields added to localization_status_t show up without a viewer change.
        for field in m.__slots__:
            value = getattr(m, field)
            if field != "utime" and isinstance(value, (int, float)) and not isinstance(value, bool):
                rr.log(f"status/{field}", rr.Scalars(float(value)))
        if m.mode != self.mode:
            before = "start" if self.mode is None else MODE_NAMES.get(self.mode, self.mode)
            rr.log("status/mode_change", rr.TextLog(f"{before} -> {MODE_NAMES.get(m.mode, m.mode)}"))
            self.mode = m.mode

    def _sensor_in_map(self, sensor, utime):
        """Sensor pose at `utime`: latest estimate moved on by odometry, times the URDF chain."""
        if self.estimate is None:
            return None
        est_utime, est_pose = self.estimate
        torso = est_pose
        odom_then, odom_now = self._odometry_at(est_utime), self._odometry_at(utime)
        if odom_then is not None and odom_now is not None:
            torso = est_pose @ np.linalg.inv(odom_then) @ odom_now
        override = self.options.sensor_pose.get(sensor)
        if override is not None:
            return torso @ override
        chain = self.robot.chains.get(sensor)
        return torso @ chain.pose(self.joints) if chain is not None else torso

    def _on_scan(self, data):
        m = hmcl.planar_lidar_t.decode(data)
        self._set_time(m.utime)
        sensor = self._sensor_in_map("laser", m.utime)
        if sensor is None:
            return
        # Compared in float32 like hmcl's BeamFilter: a no-return at float(max_range) must not pass.
        ranges = np.array(m.ranges, dtype=np.float32)
        angles = m.rad0 + m.radstep * np.arange(len(ranges))
        lo, hi = (np.float32(v) for v in self.options.scan_range)
        ok = np.isfinite(ranges) & (ranges > lo) & (ranges < hi)
        ranges = ranges.astype(float)
        local = np.column_stack([ranges[ok] * np.cos(angles[ok]), ranges[ok] * np.sin(angles[ok]),
                                 np.zeros(int(ok.sum()))])
        points = geometry.transform_points(sensor, local)
        self._log_fit("world/scan", points, radius=UI_POINTS * 3)

    def _on_depth(self, data):
        utime, points = _fast_point_cloud(data)
        self._set_time(utime)
        sensor = self._sensor_in_map("depth", utime)
        if sensor is None:
            return
        points = points[np.all(np.isfinite(points), axis=1)]
        step = max(1, math.ceil(len(points) / self.options.depth_max_points))
        self._log_fit("world/depth", geometry.transform_points(sensor, points[::step].astype(float)), radius=UI_POINTS * 1.5)

    def _log_fit(self, entity, points, radius):
        if self.tree is not None and len(points):
            distances, _ = self.tree.query(points, distance_upper_bound=1.0)
        else:
            distances = np.full(len(points), np.inf)
        rr.log(entity, rr.Points3D(points, colors=colors.fit_colors(distances, self.options.fit_sigma),
                                   radii=[radius]))
