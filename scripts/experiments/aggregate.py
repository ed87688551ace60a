#!/usr/bin/env python3
"""Aggregates an experiments run (scripts/experiments.sh) into results.md and gnuplot plots.

  aggregate.py --run-dir RUN [--root REPO] [--docs docs/results.md --images docs/images]

Reads RUN/runs.csv (one row per localization run, written by hmcl-eval --append-csv; labels
"<set>:<sensor>-<model>-<motion>-<particles>"), RUN/manifest.yaml and RUN/calibration/, writes
RUN/results.md and RUN/plots/ (data, .gp, .png). With --docs it also writes the markdown there,
with the PNGs copied to --images as results_*.png. Python 3 stdlib only; gnuplot for the PNGs.
Statistics over runs: mean and sample standard deviation (n - 1) of the per-run values.
"""
import argparse
import csv
import math
import os
import re
import shutil
import statistics
import subprocess

CM = 100.0
DEG = 180.0 / math.pi
TRACK = "track"


def mean_std(values):
    values = [v for v in values if v is not None and not math.isnan(v)]
    if not values:
        return None, None, 0
    return statistics.fmean(values), (statistics.stdev(values) if len(values) > 1 else 0.0), len(values)


def fmt(values, scale=1.0, digits=2):
    m, s, n = mean_std(values)
    if n == 0:
        return "–"
    return f"{m * scale:.{digits}f} ± {s * scale:.{digits}f}"


class Run:
    def __init__(self, row):
        self.label = row["label"]
        self.set, config = self.label.split(":", 1)
        self.sensor, self.model, self.motion, particles = config.split("-")
        self.particles = int(particles)
        self.run_id = os.path.basename(os.path.dirname(row["log"]))
        self.row = row

    def __getitem__(self, key):
        value = self.row[key]
        return float(value) if value not in ("", None) else float("nan")

    @property
    def converged(self):
        return self.row["converged"].strip() in ("1", "true", "True")


def load_runs(path):
    with open(path, newline="") as f:
        return [Run(row) for row in csv.DictReader(f)]


def select(runs, **kw):
    return [r for r in runs if all(getattr(r, k) == v for k, v in kw.items())]


def read_manifest(path):
    manifest = {}
    with open(path) as f:
        for line in f:
            m = re.match(r"^(\w+): (.*)$", line.rstrip())
            if m:
                manifest[m.group(1)] = m.group(2).strip('"')
            m = re.match(r"^  (\w+): (\d+)$", line.rstrip())
            if m:
                manifest.setdefault("phases", []).append((m.group(1), int(m.group(2))))
    return manifest


def paired(runs_a, runs_b, key):
    """Per-run differences a - b over the runs both have, and how often a < b."""
    b_by_run = {r.run_id: r[key] for r in runs_b}
    diffs = [r[key] - b_by_run[r.run_id] for r in runs_a if r.run_id in b_by_run]
    return diffs, sum(d < 0 for d in diffs)


def gnuplot(plots_dir, name, script):
    gp = os.path.join(plots_dir, name + ".gp")
    with open(gp, "w") as f:
        f.write(f"set terminal pngcairo noenhanced size 1100,480 font 'sans,10'\nset output '{name}.png'\n" + script)
    subprocess.run(["gnuplot", name + ".gp"], cwd=plots_dir, check=True)
    return os.path.join(plots_dir, name + ".png")


def write_dat(plots_dir, name, header, rows):
    with open(os.path.join(plots_dir, name), "w") as f:
        f.write("# " + header + "\n")
        for row in rows:
            f.write(" ".join(str(v) for v in row) + "\n")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--run-dir", required=True)
    parser.add_argument("--root", default=".")
    parser.add_argument("--docs")
    parser.add_argument("--images")
    args = parser.parse_args()
    run_dir = os.path.abspath(args.run_dir)
    plots_dir = os.path.join(run_dir, "plots")
    os.makedirs(plots_dir, exist_ok=True)
    runs = load_runs(os.path.join(run_dir, "runs.csv"))
    manifest = read_manifest(os.path.join(run_dir, "manifest.yaml"))
    pngs = {}

    track = select(runs, set=TRACK)
    particle_counts = sorted({r.particles for r in track if r.sensor == "laser" and r.model == "raycasting"})

    # ---- sensor / observation model table (500 particles, uncalibrated, plus calibrated) ----
    model_rows = [("laser", "raycasting", "uncalibrated"), ("laser", "endpoint", "uncalibrated"),
                  ("depth", "raycasting", "uncalibrated"), ("depth", "endpoint", "uncalibrated"),
                  ("laser", "raycasting", "calibrated")]
    model_table = ["| sensor | model | motion model | runs | xy [cm] | xy RMSE [cm] | xy max [cm] | z [cm] "
                   "| yaw [deg] | roll/pitch [deg] | lost | update [ms] |",
                   "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    model_dat = []
    for i, (sensor, model, motion) in enumerate(model_rows):
        rs = select(track, sensor=sensor, model=model, motion=motion, particles=500)
        if not rs:
            continue
        lost = sum(not r.converged for r in rs)
        model_table.append(
            f"| {sensor} | {model} | {motion} | {len(rs)} | {fmt([r['est_xy_mean'] for r in rs], CM)} "
            f"| {fmt([r['est_xy_rmse'] for r in rs], CM)} | {fmt([r['est_xy_max'] for r in rs], CM)} "
            f"| {fmt([r['est_z_mean'] for r in rs], CM)} | {fmt([r['est_yaw_mean'] for r in rs], DEG)} "
            f"| {fmt([(r['est_roll_mean'] + r['est_pitch_mean']) / 2 for r in rs], DEG)} | {lost} "
            f"| {fmt([r['update_ms_mean'] for r in rs], 1, 1)} |")
        xy_m, xy_s, _ = mean_std([r["est_xy_mean"] for r in rs])
        yaw_m, yaw_s, _ = mean_std([r["est_yaw_mean"] for r in rs])
        name = f"{sensor}" + (", calibrated" if motion == "calibrated" else "") + f"\\n{model}"
        model_dat.append((i, f'"{name}"', xy_m * CM, xy_s * CM, yaw_m * DEG, yaw_s * DEG))
    odo = select(track, sensor="laser", model="raycasting", motion="uncalibrated", particles=500)
    odometry_line = (f"Walking odometry alone over the same runs (aligned at the start): xy "
                     f"{fmt([r['odo_xy_mean'] for r in odo], CM)} cm, yaw {fmt([r['odo_yaw_mean'] for r in odo], DEG)}"
                     f" deg (mean error per run), largest xy error per run {fmt([r['odo_xy_max'] for r in odo], CM)} cm; "
                     f"torso path {fmt([r['distance_m'] for r in odo])} m per run.") if odo else ""
    if model_dat:
        write_dat(plots_dir, "models.dat", "index name xy_mean_cm xy_std_cm yaw_mean_deg yaw_std_deg", model_dat)
        pngs["results_models.png"] = gnuplot(plots_dir, "results_models", f"""
set xrange [-0.6:{len(model_rows) - 0.4}]
set multiplot layout 1,2 title 'Tracking in the office, 500 particles: mean error per run, mean ± std over runs'
set style fill solid 0.5 border -1
set boxwidth 0.6
set yrange [0:*]
set grid y
set xtics font ',9'
set bmargin 4
set ylabel 'xy error [cm]'
plot 'models.dat' using 1:3:4:xtic(2) with boxerrorbars lc rgb '#4477aa' notitle
set ylabel 'yaw error [deg]'
plot 'models.dat' using 1:5:6:xtic(2) with boxerrorbars lc rgb '#cc6677' notitle
unset multiplot
""")

    # ---- particle counts, motion models (laser ray casting) ----
    motions = [("uncalibrated", "uncalibrated", "#cc6677", 7), ("calibrated", "calibrated", "#4477aa", 5),
               ("identity", "identity M, calibrated noise", "#999933", 9)]
    motions = [m for m in motions if select(track, sensor="laser", model="raycasting", motion=m[0])]
    particle_table = ["| particles | " + " | ".join(f"{title} xy [cm]" for _, title, _, _ in motions) + " | "
                      + " | ".join(f"{title} yaw [deg]" for _, title, _, _ in motions) + " | lost ("
                      + " / ".join(m for m, _, _, _ in motions) + ") | update [ms] (" + " / ".join(m for m, _, _, _ in motions) + ") |",
                      "|---" * (2 + 2 * len(motions) + 1) + "|"]
    particle_dat = []
    sweep = {}
    for n in particle_counts:
        sets = [select(track, sensor="laser", model="raycasting", motion=m, particles=n) for m, _, _, _ in motions]
        sweep[n] = sets
        particle_table.append(
            f"| {n} | " + " | ".join(fmt([r['est_xy_mean'] for r in rs], CM) for rs in sets) + " | "
            + " | ".join(fmt([r['est_yaw_mean'] for r in rs], DEG) for rs in sets) + " | "
            + " / ".join(str(sum(not r.converged for r in rs)) for rs in sets) + " | "
            + " / ".join(fmt([r['update_ms_mean'] for r in rs], 1, 1) for rs in sets) + " |")
        row = [n]
        for rs in sets:
            for key, scale in (("est_xy_mean", CM), ("est_yaw_mean", DEG)):
                m, sd, k = mean_std([r[key] for r in rs])
                row += [m * scale, sd * scale] if k else ["NaN", "NaN"]
        particle_dat.append(row)
    if particle_dat:
        write_dat(plots_dir, "particles.dat", "particles, then per motion model (" + ", ".join(m for m, _, _, _ in motions)
                  + "): xy_mean xy_std (cm) yaw_mean yaw_std (deg)", particle_dat)
        offsets = [0.96, 1.0, 1.04]

        def series(column):
            return ", \\\n     ".join(
                f"'particles.dat' using ($1*{offsets[i]}):{2 + 4 * i + column}:{3 + 4 * i + column} with yerrorlines "
                f"lw 2 pt {pt} lc rgb '{colour}' title '{title}'" for i, (_, title, colour, pt) in enumerate(motions))

        pngs["results_particles.png"] = gnuplot(plots_dir, "results_particles", f"""
set multiplot layout 1,2 title 'Laser ray casting in the office: error vs particle count (mean ± std over runs)'
set logscale x
set xrange [{min(particle_counts) * 0.7}:{max(particle_counts) * 1.4}]
set xtics ({', '.join(str(n) for n in particle_counts)})
set grid
set key top right
set xlabel 'particles'
set logscale y
set ylabel 'xy error [cm] (log)'
plot {series(0)}
set ylabel 'yaw error [deg] (log)'
plot {series(2)}
unset multiplot
""")

    # ---- global localization ----
    global_table = ["| world | path | runs | converged | distance walked until convergence [m] "
                    "| time until convergence [s] | xy after convergence [cm] | final xy [cm] |",
                    "|---|---|---|---|---|---|---|---|"]
    global_dat = {}
    worlds = [("office", "office_random_5m"), ("two_level", "two_level_stairs")]
    for world, path in worlds:
        rs = sorted(select(runs, set=f"global-{world}"), key=lambda r: r.run_id)
        if not rs:
            continue
        ok = [r for r in rs if r.converged]
        global_table.append(
            f"| {world} | {path} | {len(rs)} | {len(ok)} / {len(rs)} ({100.0 * len(ok) / len(rs):.0f} %) "
            f"| {fmt([r['convergence_distance_m'] for r in ok])} | {fmt([r['convergence_time_s'] for r in ok], 1, 1)} "
            f"| {fmt([r['after_convergence_xy_mean'] for r in ok], CM)} | {fmt([r['final_xy'] for r in rs], CM)} |")
        global_dat[world] = [(i + 1, r["convergence_distance_m"] if r.converged else "NaN",
                              "NaN" if r.converged else r["distance_m"]) for i, r in enumerate(rs)]
    if global_dat:
        for world, rows in global_dat.items():
            write_dat(plots_dir, f"global_{world}.dat", "run converged_distance_m not_converged_total_distance_m", rows)
        series = []
        colours = {"office": "#4477aa", "two_level": "#228833"}
        for k, world in enumerate(global_dat):
            off = -0.12 if k == 0 else 0.12
            series.append(f"'global_{world}.dat' using ($1{off:+}):2 with impulses lw 6 lc rgb '{colours[world]}' "
                          f"title '{world}: converged after'")
            series.append(f"'global_{world}.dat' using ($1{off:+}):3 with points pt 2 ps 2 lw 2 lc rgb "
                          f"'{colours[world]}' title '{world}: not converged (path length)'")
        pngs["results_global.png"] = gnuplot(plots_dir, "results_global", f"""
set title 'Global localization (laser ray casting, 20000 particles until converged): distance walked until the xy error stays < 10 cm'
set xlabel 'run'
set ylabel 'distance walked [m]'
set xrange [0.3:{max(len(v) for v in global_dat.values()) + 0.7}]
set yrange [0:*]
set xtics 1
set grid y
set key outside right top
plot {', '.join(series)}
""")

    # ---- worlds that differ from their maps, with the clean office beside them ----
    mismatch_table = ["| world | model | runs | xy [cm] | within 0.3 m (worst run) | LOST while within | lost "
                      "| truth in 95 % xy ellipse | in 95 % yaw interval | NEES median |",
                      "|---|---|---|---|---|---|---|---|---|---|"]
    mismatch_worlds = [("office (clean)", TRACK), ("office_mismatch", "mismatch-office"),
                       ("geb079_mismatch", "mismatch-geb079")]
    for world, set_name in mismatch_worlds:
        for model in ("raycasting", "endpoint"):
            rs = select(runs, set=set_name, sensor="laser", model=model, motion="uncalibrated", particles=500)
            if not rs:
                continue
            within = [r["within_xy_fraction"] for r in rs]
            mismatch_table.append(
                f"| {world} | {model} | {len(rs)} | {fmt([r['est_xy_mean'] for r in rs], CM)} "
                f"| {100 * min(within):.1f} % | {sum(0 if math.isnan(r['lost_while_within']) else int(r['lost_while_within']) for r in rs)} "
                f"| {sum(not r.converged for r in rs)} | {fmt([r['in_xy95'] for r in rs], 100, 1)} % "
                f"| {fmt([r['in_yaw95'] for r in rs], 100, 1)} % | {fmt([r['median_nees'] for r in rs])} |")
    has_mismatch = len(mismatch_table) > 2 + 2

    # ---- example figures of single runs ----
    examples = [("tracking_office", "results_tracking_office"), ("global_two_level", "results_global_two_level")]
    for folder, prefix in examples:
        for kind in ("trajectory", "errors", "particles"):
            src = os.path.join(run_dir, "examples", folder, f"{kind}.png")
            if os.path.exists(src):
                pngs[f"{prefix}_{kind}.png"] = src

    # ---- findings, computed from the numbers above ----
    findings = []

    def compare_models(sensor):
        rc = select(track, sensor=sensor, model="raycasting", motion="uncalibrated", particles=500)
        ep = select(track, sensor=sensor, model="endpoint", motion="uncalibrated", particles=500)
        if not rc or not ep:
            return
        diffs, wins = paired(rc, ep, "est_xy_mean")
        rc_m, _, _ = mean_std([r["est_xy_mean"] for r in rc])
        ep_m, _, _ = mean_std([r["est_xy_mean"] for r in ep])
        d_m, d_s, n = mean_std(diffs)
        verdict = ("agrees with the seed (ray casting more accurate)" if d_m < 0 and wins > n / 2 else
                   "does not agree with the seed: endpoint is as accurate or more accurate here")
        yaw_diffs, yaw_wins = paired(rc, ep, "est_yaw_mean")
        y_m, y_s, _ = mean_std(yaw_diffs)
        rc_ms, _, _ = mean_std([r["update_ms_mean"] for r in rc])
        ep_ms, _, _ = mean_std([r["update_ms_mean"] for r in ep])
        findings.append(
            f"- **{sensor}, ray casting vs endpoint**: xy {rc_m * CM:.2f} vs {ep_m * CM:.2f} cm; per-run difference "
            f"(ray casting − endpoint) {d_m * CM:+.2f} ± {d_s * CM:.2f} cm, ray casting better in {wins} of {n} runs; "
            f"yaw difference {y_m * DEG:+.3f} ± {y_s * DEG:.3f} deg (better in {yaw_wins} of {n}). This {verdict}. "
            f"Ray casting costs {rc_ms:.1f} ms per update against {ep_ms:.1f} ms.")

    compare_models("laser")
    compare_models("depth")
    lr = select(track, sensor="laser", model="raycasting", motion="uncalibrated", particles=500)
    dr = select(track, sensor="depth", model="raycasting", motion="uncalibrated", particles=500)
    if lr and dr:
        diffs, wins = paired(lr, dr, "est_xy_mean")
        d_m, d_s, n = mean_std(diffs)
        findings.append(f"- **laser vs depth (ray casting)**: per-run xy difference (laser − depth) {d_m * CM:+.2f} ± "
                        f"{d_s * CM:.2f} cm, laser better in {wins} of {n} runs.")
    if sweep:
        largest = max(sweep)

        def enough(which):
            """Smallest particle count whose mean xy error is within 10 % (or 2 mm) of the largest count's
            and that loses no run."""
            ref, _, _ = mean_std([r["est_xy_mean"] for r in sweep[largest][which]])
            if ref is None:  # no run of the largest count finished (see failures.txt)
                return None, None, None
            for n in sorted(sweep):
                rs = sweep[n][which]
                m, _, k = mean_std([r["est_xy_mean"] for r in rs])
                if k and all(r.converged for r in rs) and m <= max(ref * 1.1, ref + 0.002):
                    return n, m, ref
            return None, None, ref

        needed = {motions[i][0]: enough(i) for i in range(len(motions))}
        parts = [f"{n if n else 'none'} {m}" + (f" ({e * CM:.2f} cm vs {ref * CM:.2f} cm)" if n else "")
                 for m, (n, e, ref) in needed.items()]
        nu, nc = needed.get("uncalibrated", (None,))[0], needed.get("calibrated", (None,))[0]
        if nu and nc:
            verdict = ("agrees with the seed (the calibrated model needs fewer particles)" if nc < nu else
                       "does not show the seed's finding (the calibrated model does not need fewer particles here)")
        else:
            verdict = "cannot be decided from these runs (a model never reached its own large-count error without losses)"

        def per_count(a, b):
            out = []
            for n in sorted(sweep):
                diffs, wins = paired(sweep[n][a], sweep[n][b], "est_xy_mean")
                d_m, d_s, k = mean_std(diffs)
                if k:
                    out.append(f"{n}: {d_m * CM:+.2f} ± {d_s * CM:.2f} cm ({wins}/{k})")
            return "; ".join(out)

        findings.append(
            f"- **calibrated vs uncalibrated motion model** (laser ray casting): the smallest particle count within "
            f"10 % (or 2 mm) of its own {largest}-particle error without losing a run is " + ", ".join(parts)
            + f": this {verdict}. Per-run xy difference calibrated − uncalibrated (calibrated better in k of n runs) "
            f"per particle count: {per_count(1, 0)}.")
        if len(motions) == 3:
            lost_identity = sum(not r.converged for n in sweep for r in sweep[n][2])
            findings.append(
                f"- **the drift matrix alone** (identity M with the calibrated, narrower noise, against the calibrated "
                f"model; both learn the drift online): per-run xy difference identity − calibrated (identity better in k of n runs) per particle count: "
                f"{per_count(2, 1)}; "
                f"lost runs with identity M: {lost_identity} of {sum(len(sweep[n][2]) for n in sweep)}. "
                + (f"At equal (narrow) noise the calibrated drift matrix reaches its own {largest}-particle accuracy with "
                   f"{nc} particles and the identity matrix with {needed['identity'][0]}: in that sense the seed's finding "
                   f"holds; the repository's uncalibrated model (identity M, wider noise) gets by with few particles because "
                   f"its noise covers the drift."
                   if nc and needed["identity"][0] and nc < needed["identity"][0] else
                   "At equal noise the calibrated drift matrix does not need fewer particles than the identity either."))

    lost = sorted(f"{r.label.split(':')[1]} {r.run_id} (final xy {r['final_xy'] * CM:.1f} cm, max {r['est_xy_max'] * CM:.1f} cm)"
                  for r in track if not r.converged)
    findings.append("- **lost tracks** (xy error not below 10 cm at the end): " + ("; ".join(lost) if lost else "none") + ".")
    if sweep:
        findings.append(
            "- The uncalibrated model's noise (common.yaml, per increment (dx, dy, dyaw): σx = 0.15|dx| + 0.02|dy| + 0.02|dyaw|, σyaw = 0.1|dx| + 0.05|dy| + 0.2|dyaw|) is wider than the "
            "simulated slip it has to absorb (8 % short steps, 2 cm/m lateral, 3°/m yaw, docs/simulator.md), and the "
            "laser corrects every 5 cm; a likely reason why even small particle sets track here with either model.")

    # ---- calibration of this run ----
    calibration_text = ""
    motion_path = os.path.join(run_dir, "calibration", "motion.yaml")
    if os.path.exists(motion_path):
        with open(motion_path) as f:
            motion = f.read()
        drift = re.search(r"drift_matrix: (.*)", motion)
        noise = re.search(r"noise_matrix: (.*)", motion)
        out = ""
        for name in ("stdout.txt", "stderr.txt"):
            p = os.path.join(run_dir, "calibration", name)
            if os.path.exists(p):
                out += open(p).read()
        lines = [line for line in out.splitlines() if "drift per metre" in line]
        calibration_text = (
            "The calibrated motion model was fitted in this run by `hmcl-calibrate` on two simulated calibration "
            "sessions (`config/calibration/session_office.yaml`, seeds 101 and 102, never used for testing): "
            f"drift matrix M = `{drift.group(1) if drift else '?'}`, noise matrix A = `{noise.group(1) if noise else '?'}` "
            "(the uncalibrated model: M = identity, A = common.yaml's `[[0.15, 0.02, 0.02], [0.05, 0.1, 0.02], "
            "[0.1, 0.05, 0.2]]`). It printed:\n\n```\n" + "\n".join(re.sub(r"/\S*/", "", l) for l in lines) + "\n```\n")

    phases = ", ".join(f"{name} {secs} s" for name, secs in manifest.get("phases", []))
    host = manifest.get("host", "")
    wall = int(manifest.get("wall_time_s", "0"))
    failures = manifest.get("failures", "0")
    runs_per = manifest.get("runs_per_configuration", "?")

    def image(name, alt):
        return f"![{alt}](images/{name})\n" if name in pngs else ""

    mismatch_section = f"""## Worlds that differ from their maps (tracking, 500 particles)

The sensors see a variant world, the filter has the mapped one (docs/simulator.md): office_mismatch (4 unmapped
boxes, 2 mapped ones gone, the door open, a glass pane, 2 people) over the office's {runs_per} walks, and
geb079_mismatch (doors open and closed against the real geb079 OctoMap, cabinets and a box pile in the corridor, a
glass door, 3 people, no return beyond 4.5 m; map: the real 8 cm OctoMap) over {runs_per} walks of
`config/paths/geb079_corridor_5m.yaml`. Same configurations as above (shipped defaults, 500 particles). "within":
share of estimates with xy error < 0.3 m, of the worst run; "LOST while within": estimates reported LOST while
within 0.3 m, summed over runs; consistency: share of estimates whose ground truth lies inside the reported 95 %
region (mean ± std over runs), and the median NEES on (x, y, yaw) (2.37 if consistent).

{chr(10).join(mismatch_table)}

""" if has_mismatch else ""

    md = f"""# Results: the seed's experiments on simulator data

Generated by `{manifest.get('command', 'bash scripts/experiments.sh')}` at commit `{manifest.get('commit', '?')}` on
{manifest.get('date', '?')} ({manifest.get('runs_per_configuration', '?')} runs per configuration,
{manifest.get('localization_runs', '?')} localization runs, {failures} failed). Wall time **{wall // 60} min {wall % 60} s**
on a 2-core machine, {manifest.get('parallel_jobs', '2')} runs at a time ({phases}); host: {host}. The machine was
shared with other engineers' builds and tests while this ran (load averages above), so wall times and the
per-update times below are inflated against an idle machine; the errors do not depend on the load (fixed seeds).
Do not edit by hand: rerun the command (`--quick`: 3 runs, 100/500 particles, leaves this file alone).

## Set-up

- **Data**: `hmcl-sim`, office world (`config/worlds/office.yaml`, 8 × 6 m, map: its OctoMap at 5 cm), {runs_per} random
  5 m walks (`config/paths/office_random_5m.yaml`, seeds 1–{runs_per}; random legs joined by turns in place) with the
  default slip, sensor and encoder noise (docs/simulator.md). Each walk is simulated once; every configuration
  runs on the same logs. Ground truth is the simulator's motion capture (`GROUND_TRUTH`, 1 mm / 0.1° noise).
- **Odometry**: `hmcl-odometry` (config/robots/nao/odometry.yaml) over each log.
- **Tracking**: `hmcl-localize` in batch mode from the first ground-truth pose (as the seed, which starts from a
  known pose), one filter thread per run, run i with filter seed i (`--set filter.seed=i`: with one seed for
  all, the walks share the filter's random draws and their errors are not independent). Configurations are the repository's
  (`config/localization/nao_laser.yaml` laser ray casting, `nao_laser_endpoint.yaml`, `nao_depth_raycasting.yaml`,
  `nao_depth.yaml` depth endpoint) with only `filter.num_particles` changed; "calibrated" adds the motion model
  fitted in the run (below); "identity M, calibrated noise" takes its noise but leaves M at the identity, to
  separate the two. Every configuration learns the odometry's drift while tracking (`motion.learn_drift`, on in
  common.yaml), so with M = identity the drift is corrected online only. The particle-count sweep uses **laser ray casting**.
- **Errors** by `hmcl-eval` (docs/evaluation.md): per run the mean absolute error over all estimates; the tables
  give **mean ± standard deviation over the runs** of those per-run means. "lost": runs whose xy error is not
  below 10 cm at the end. "update": the filter's mean time per update (LOCALIZATION_STATUS), under load.
- **Global localization**: `--global` (common.yaml: 600 particles per m² of standable floor and at least 20000,
  over every standable cell of all levels, reduced to 500 when the xy spread stays below 15 cm), laser ray casting, uncalibrated; in the office over the same {runs_per} walks and
  in the two-level world over {runs_per} walks of `config/paths/two_level_stairs.yaml` (7.3 m: up 8 steps, along the
  upper level, back down; seeds 1–{runs_per} vary slip and sensor noise, the path is the same), filter seed i for
  run i as above: which hypothesis wins the first updates depends on the initial draw far more than on a walk's
  noise (with `filter.seed: 1` for all, the ten two-level walks ended the same way ten times). Success = the xy error
  stays below 10 cm from some estimate to the end; the distance is the ground-truth torso path walked until then.

{calibration_text}
## Sensor and observation model (tracking, office, 500 particles)

{chr(10).join(model_table)}

{odometry_line}

{image('results_models.png', 'error per configuration')}
## Particle count and motion model (laser ray casting, office)

{chr(10).join(particle_table)}

{image('results_particles.png', 'error vs particle count')}
## Global localization

{chr(10).join(global_table)}

{image('results_global.png', 'global localization convergence')}
{mismatch_section}## Findings, checked against the seed's

{chr(10).join(findings)}

## Example runs

Run office_01 tracked with laser ray casting (500 particles, uncalibrated): top view of ground truth, odometry and
estimate over the floor plan, and the error over time (the seed's "trajectory and error over time" figures).

{image('results_tracking_office_trajectory.png', 'office trajectory')}{image('results_tracking_office_errors.png', 'office errors over time')}
Global localization in the two-level world, run two_level_01: top view (stairs and upper level light), particle
clouds from the spread over both levels to the converged set, and the error over time (log axis above 1 m).

{image('results_global_two_level_trajectory.png', 'two-level trajectory')}{image('results_global_two_level_particles.png', 'two-level particles')}{image('results_global_two_level_errors.png', 'two-level errors over time')}
## Reproducing, and the files of a run

`bash scripts/experiments.sh` (builds what is missing with scripts/build.sh; `HMCL_BUILD_DIR=DIR` uses another
build folder, `HMCL_JOBS` the number of parallel runs). Everything of a run is in `runs/experiments-<time>/`:
`manifest.yaml` (command, commit, date, seeds, timings), `configs/` (every configuration used, copies of the world,
path and base files), `sim/` (maps, odometry logs, simulator manifests), `calibration/` (motion.yaml, report),
`jobs.txt` (every localization run's command arguments), `localize/<label>/<run>/` (stderr, hmcl-eval's report:
summary.yaml, errors.csv, TUM trajectories), `runs.csv` (one row per run), `results.md`, `plots/` (data and gnuplot
scripts behind the PNGs), `examples/` (hmcl-eval reports with plots of the two example runs).
"""
    md = re.sub(r"\n{3,}", "\n\n", md)
    with open(os.path.join(run_dir, "results.md"), "w") as f:
        f.write(md.replace("](images/", "](plots/"))
    for name, src in pngs.items():
        dst = os.path.join(plots_dir, name)
        if os.path.abspath(src) != os.path.abspath(dst):
            shutil.copyfile(src, dst)
    if args.docs:
        # The G1 section comes from scripts/experiments_g1.sh: keep it.
        old = open(args.docs).read() if os.path.exists(args.docs) else ""
        g1 = re.search(r"^## Unitree G1 with the Livox MID-360.*?(?=^## |\Z)", old, re.S | re.M)
        with open(args.docs, "w") as f:
            f.write(md if not g1 else md.rstrip() + "\n\n" + g1.group(0).rstrip() + "\n")
        os.makedirs(args.images, exist_ok=True)
        for name in pngs:
            shutil.copyfile(os.path.join(plots_dir, name), os.path.join(args.images, name))
    print(f"aggregate: {len(runs)} runs -> {os.path.join(run_dir, 'results.md')}"
          + (f" and {args.docs} ({len(pngs)} images in {args.images})" if args.docs else ""))


if __name__ == "__main__":
    main()
