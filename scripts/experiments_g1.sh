#!/usr/bin/env bash
# The Unitree G1 with its Livox MID-360 and RealSense D435 on the simulator worlds, in one command:
#   tracking from the first ground-truth pose (500 particles) with four configs of config/robots/g1/:
#   the lidar alone (localization_lidar.yaml: endpoint model, localization_lidar_raycasting.yaml:
#   ray casting, on the voxel-subsampled cloud), the D435 alone (localization_depth.yaml, endpoint)
#   and both fused in one filter (localization_lidar_depth.yaml, an endpoint term on each), 10 walks
#   per world: office (office_random_5m, seeds 1-10), geb079 (the real OctoMap, geb079_corridor_5m)
#   and two_level (g1/two_level_lower); global localization (lidar endpoint, 300 particles per m² of
#   standable floor until converged: the config's filter.global_particles_per_m2) in every world.
# Walks: hmcl-sim --config config/sim/g1.yaml, then hmcl-odometry --config config/robots/g1/odometry.yaml.
# Everything goes to runs/g1-<time>/ (logs, per-run reports, runs.csv, results_g1.md); a full run
# then replaces the G1 section of docs/results.md with results_g1.md.
#
#   bash scripts/experiments_g1.sh            # the full evaluation
#   bash scripts/experiments_g1.sh --quick    # 2 walks per world, tracking only (docs untouched)
#   HMCL_G1_RUNS=N bash scripts/experiments_g1.sh   # N walks per world instead of 10 (docs untouched)
#   bash scripts/experiments_g1.sh --table runs/g1-TIME   # the table (and docs) again from a run's runs.csv
#
# HMCL_BUILD_DIR=DIR uses the apps in DIR (default build/); HMCL_JOBS (2) runs at a time.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
quick=0
for arg in "$@"; do
  case "$arg" in
    --quick) quick=1 ;;
    --table) table_only=1 ;;
    -h | --help) sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) [ "${table_only:-0}" = 1 ] && [ -z "${table_dir:-}" ] && { table_dir=$arg; continue; }
       echo "experiments_g1: unknown option '$arg' (see --help)" >&2; exit 2 ;;
  esac
done
jobs=${HMCL_JOBS:-2}
num_runs=${HMCL_G1_RUNS:-10}
[ "$quick" = 0 ] || num_runs=2
[[ "$num_runs" =~ ^[1-9][0-9]*$ ]] || { echo "experiments_g1: HMCL_G1_RUNS='$num_runs' is not a positive count" >&2; exit 2; }
build_dir=${HMCL_BUILD_DIR:-build}
bin=$root/$build_dir/apps
[[ "$build_dir" = /* ]] && bin=$build_dir/apps
for app in hmcl-sim hmcl-odometry hmcl-localize hmcl-eval; do
  [ -x "$bin/$app/$app" ] || { echo "experiments_g1: $bin/$app/$app missing (build first)" >&2; exit 1; }
done
table_only=${table_only:-0}
if [ "$table_only" = 1 ]; then
  # The run's facts as it recorded them (run_info.txt: commit, loads, seconds, walks per world).
  [ -f "${table_dir:-}/runs.csv" ] && [ -f "$table_dir/run_info.txt" ] ||
    { echo "experiments_g1: --table needs a run directory with runs.csv and run_info.txt" >&2; exit 2; }
  exp_dir=$(cd "$table_dir" && pwd)
  read -r commit load_start load_end seconds num_runs quick <<<"$(tr '\n' ' ' <"$exp_dir/run_info.txt")"
  load_start=${load_start//_/ } load_end=${load_end//_/ }
else
stamp=$(date -u +%Y%m%d-%H%M%S)
exp_dir=$root/runs/g1-$stamp$([ "$quick" = 0 ] || echo -quick)
mkdir -p "$exp_dir/sim"
touch "$exp_dir/failures.txt"
echo "experiments_g1: run directory ${exp_dir#"$root"/}" >&2
tool="python3 $root/scripts/experiments/lcmlog_tool.py"
load_start=$(cut -d' ' -f1-3 /proc/loadavg)
t_start=$(date +%s)
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)

# world name, world file, path file
worlds="office:config/worlds/office.yaml:config/paths/office_random_5m.yaml
geb079:config/worlds/geb079.yaml:config/paths/geb079_corridor_5m.yaml
two_level:config/worlds/two_level.yaml:config/paths/g1/two_level_lower.yaml"

# ---- 1. maps, then every walk simulated once, odometry over each ----
sim_jobs=$exp_dir/sim/jobs.txt
: >"$sim_jobs"
while IFS=: read -r name world path; do
  "$bin/hmcl-sim/hmcl-sim" --world "$world" --map-out "$exp_dir/sim/$name.bt" --quiet
  for ((i = 1; i <= num_runs; i++)); do printf '%s %s %d %s_%02d\n' "$world" "$path" "$i" "$name" "$i" >>"$sim_jobs"; done
done <<<"$worlds"
export EXP_BIN=$bin EXP_SIM=$exp_dir/sim EXP_SIM_TOTAL
EXP_SIM_TOTAL=$(wc -l <"$sim_jobs")
simulate_one() {  # WORLD PATH SEED NAME
  local out=$EXP_SIM/$4
  "$EXP_BIN/hmcl-sim/hmcl-sim" --world "$1" --path "$2" --seed "$3" --config config/sim/g1.yaml \
    --out "$out.lcmlog" --quiet 2>"$out.sim.stderr" || { echo "experiments_g1: hmcl-sim failed for $4 (see $out.sim.stderr)" >&2; return 1; }
  "$EXP_BIN/hmcl-odometry/hmcl-odometry" --config config/robots/g1/odometry.yaml --log "$out.lcmlog" \
    --out "$out.odo.lcmlog" 2>"$out.odometry.stderr" || { echo "experiments_g1: hmcl-odometry failed for $4" >&2; return 1; }
  rm -f "$out.lcmlog"
  local n; n=$({ flock 9; echo "$4" >>"$EXP_SIM/done.txt"; wc -l <"$EXP_SIM/done.txt"; } 9>"$EXP_SIM/.lock")
  printf 'experiments_g1: [%2d/%d] simulated %-14s %s\n' "$n" "$EXP_SIM_TOTAL" "$4" \
    "$(grep -o '[0-9.]* m planned, [0-9.]* s simulated' "$out.sim.stderr" | tail -1)" >&2
}
export -f simulate_one
xargs -P "$jobs" -L 1 bash -c 'simulate_one "$@"' _ <"$sim_jobs"

# ---- 2. localize + evaluate (scripts/experiments/run_one.sh appends to runs.csv) ----
# label part:config in config/robots/g1/
models="lidar-endpoint:localization_lidar
lidar-raycasting:localization_lidar_raycasting
depth-endpoint:localization_depth
lidar-depth-endpoint:localization_lidar_depth"
while IFS=: read -r model base; do
  cat >"$exp_dir/$model.yaml" <<YAML
# scripts/experiments_g1.sh: config/robots/g1/$base.yaml, one filter thread per run
include: $root/config/robots/g1/$base.yaml
filter: {num_particles: 500, threads: 1}
YAML
done <<<"$models"
jobs_file=$exp_dir/jobs.txt
: >"$jobs_file"
while IFS=: read -r name world path; do
  for ((i = 1; i <= num_runs; i++)); do
    run=$(printf '%s_%02d' "$name" "$i") input=$exp_dir/sim/$(printf '%s_%02d' "$name" "$i").odo.lcmlog
    pose=$($tool first-pose "$input")
    while IFS=: read -r model _; do
      echo "track-$name:g1-$model-500 $exp_dir/$model.yaml $input $pose $exp_dir/sim/$name.bt $run $i" >>"$jobs_file"
    done <<<"$models"
    [ "$quick" = 1 ] ||
      echo "global-$name:g1-lidar-endpoint-500 $exp_dir/lidar-endpoint.yaml $input global $exp_dir/sim/$name.bt $run $i" >>"$jobs_file"
  done
done <<<"$worlds"
export EXP_DIR=$exp_dir EXP_TOTAL
EXP_TOTAL=$(wc -l <"$jobs_file")
echo "experiments_g1: $EXP_TOTAL localization runs, $jobs at a time" >&2
{ grep global "$jobs_file" || true; grep -v global "$jobs_file" || true; } | xargs -P "$jobs" -L 1 bash scripts/experiments/run_one.sh

load_end=$(cut -d' ' -f1-3 /proc/loadavg) seconds=$(( $(date +%s) - t_start ))
printf '%s\n' "$commit" "${load_start// /_}" "${load_end// /_}" "$seconds" "$num_runs" "$quick" >"$exp_dir/run_info.txt"
fi

# ---- 3. the table ----
regenerated=""
[ "$table_only" = 0 ] || regenerated=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
python3 - "$exp_dir" "$commit" "$load_start" "$load_end" "$seconds" "$regenerated" <<'PY' >"$exp_dir/results_g1.md"
import csv, statistics, sys
exp_dir, commit, load_start, load_end, seconds, regenerated = sys.argv[1:7]
rows = list(csv.DictReader(open(f"{exp_dir}/runs.csv")))
def ms(values, scale=1.0):
    v = [float(x) * scale for x in values]
    return f"{statistics.mean(v):.2f} ± {statistics.stdev(v) if len(v) > 1 else 0:.2f}" if v else "–"
def lost(r):  # as scripts/experiments/aggregate.py: not below 10 cm at the end
    return not (float(r["final_xy"]) < 0.10)
print("## Unitree G1 with the Livox MID-360 and the D435 (`scripts/experiments_g1.sh`)\n")
print(f"Made by `bash scripts/experiments_g1.sh` at {commit} in {seconds} s (load {load_start} → {load_end})"
      + (f", table redrawn from its runs.csv by `--table` at {regenerated}" if regenerated else "") + "; "
      "G1 walks from `config/sim/g1.yaml` (MID-360 2000 points per frame at 10 Hz), odometry "
      "`config/robots/g1/odometry.yaml` (load-share rule), localization with the lidar alone: "
      "`config/robots/g1/localization_lidar.yaml` (endpoint) and `localization_lidar_raycasting.yaml` "
      "(ray casting), both on a 25 cm voxel grid of the cloud, ≤ 200 points; the D435 alone "
      "(`localization_depth.yaml`: endpoint, 10 cm voxels, ≤ 150 points, 5 Hz); both fused in one filter "
      "(`localization_lidar_depth.yaml`: the two endpoint terms, each cloud updating with its own); "
      "uncalibrated motion model, 500 particles, tracking from the first ground-truth pose; global localization "
      "with the lidar endpoint config from particles over the whole map (600 per m² of standable floor, "
      "`filter.global_particles_per_m2`), converged: xy error below 10 cm from some estimate to the end; run i of "
      "every configuration with filter seed i. Per-run means, "
      "then mean ± std over the runs; lost: final xy error not below 10 cm; update: mean time of one filter "
      "update (the fused filter makes an update per cloud of either sensor).\n")
print("| world | path | model | runs | xy [cm] | xy max [cm] | z [cm] | yaw [deg] | lost | update [ms] |")
print("|---|---|---|---|---|---|---|---|---|---|")
paths = {"office": "office_random_5m", "geb079": "geb079_corridor_5m", "two_level": "g1/two_level_lower"}
models = {"lidar-endpoint": "lidar, endpoint", "lidar-raycasting": "lidar, ray casting",
          "depth-endpoint": "depth, endpoint", "lidar-depth-endpoint": "lidar + depth, endpoint"}
def track(world, model): return [r for r in rows if r["label"] == f"track-{world}:g1-{model}-500"]
for world, path in paths.items():
  for model, model_text in models.items():
    rs = track(world, model)
    if not rs: continue
    print(f"| {world} | {path} | {model_text} | {len(rs)} | {ms([r['est_xy_mean'] for r in rs], 100)} | "
          f"{ms([r['est_xy_max'] for r in rs], 100)} | {ms([r['est_z_mean'] for r in rs], 100)} | "
          f"{ms([r['est_yaw_mean'] for r in rs], 57.29577951308232)} | {sum(lost(r) for r in rs)} | "
          f"{ms([r['update_ms_mean'] for r in rs])} |")
globals_ = [(w, [r for r in rows if r["label"] == f"global-{w}:g1-lidar-endpoint-500"]) for w in paths]
import os, re
def run_dir(r):  # scripts/experiments/run_one.sh: localize/<label with : and / as _>/<run>/
    return os.path.dirname(r["log"])
def start_particles(r):  # hmcl-localize's "global localization: N particles over A m²"
    try: m = re.search(r"global localization: (\d+) particles over ([0-9.]+) m", open(run_dir(r) + "/localize.stderr").read())
    except OSError: m = None
    return (int(m.group(1)), float(m.group(2))) if m else None
def tracking_far_off(r):  # estimates reported TRACKING while more than 1 m off (report/errors.csv)
    try: return sum(1 for e in csv.DictReader(open(run_dir(r) + "/report/errors.csv"))
                    if e["mode"] == "TRACKING" and float(e["err_xy"]) > 1.0)
    except OSError: return None
if any(rs for _, rs in globals_):
    print("\n| global localization | runs | particles at start (floor) | converged | distance until convergence [m] | "
          "xy after convergence [cm] | final xy [cm] | runs TRACKING > 1 m off |")
    print("|---|---|---|---|---|---|---|---|")
    for world, rs in globals_:
        if not rs: continue
        conv = [r for r in rs if r["converged"] == "1"]
        starts = {start_particles(r) for r in rs} - {None}
        start = ", ".join(f"{n} ({a:.1f} m²)" for n, a in sorted(starts)) or "–"
        far = [tracking_far_off(r) for r in rs]
        far_text = "–" if None in far else str(sum(1 for n in far if n > 0))
        print(f"| {world} | {len(rs)} | {start} | {len(conv)} / {len(rs)} | {ms([r['convergence_distance_m'] for r in conv])} | "
              f"{ms([r['after_convergence_xy_mean'] for r in conv], 100)} | {ms([r['final_xy'] for r in rs], 100)} | {far_text} |")
# Fused vs each alone (endpoint model on every sensor), per world, from the rows above.
def mean_xy(rs): return statistics.mean(float(r["est_xy_mean"]) for r in rs) * 100
print("\nLidar + depth fused vs each alone (endpoint; mean xy over the runs, lost runs in parentheses; "
      "difference to the better one alone ± its standard error):\n")
for world in paths:
  lidar, depth, both = (track(world, m) for m in ("lidar-endpoint", "depth-endpoint", "lidar-depth-endpoint"))
  if not (lidar and depth and both): continue
  # Against the better sensor alone, with the run-to-run spread: a difference below twice its
  # standard error (of the difference of the two means) is no difference.
  alone = min((lidar, depth), key=mean_xy)
  def var_of_mean(rs): return statistics.variance([float(r["est_xy_mean"]) * 100 for r in rs]) / len(rs) if len(rs) > 1 else 0.0
  diff, se = mean_xy(both) - mean_xy(alone), (var_of_mean(both) + var_of_mean(alone)) ** 0.5
  name = "lidar" if alone is lidar else "depth"
  verdict = (f"the same as the {name} alone within the spread ({diff:+.2f} ± {se:.2f} cm)" if abs(diff) < 2 * se else
             f"{'better' if diff < 0 else 'worse'} than the {name} alone ({diff:+.2f} ± {se:.2f} cm)")
  print(f"- {world}: fused {mean_xy(both):.2f} cm ({sum(map(lost, both))}), lidar {mean_xy(lidar):.2f} cm "
        f"({sum(map(lost, lidar))}), depth {mean_xy(depth):.2f} cm ({sum(map(lost, depth))}): fused is {verdict}.")
failures = open(f"{exp_dir}/failures.txt").read().strip()
if failures: print("\nFailed runs:\n\n```\n" + failures + "\n```")
PY
cat "$exp_dir/results_g1.md"
if [ "$quick" = 0 ] && [ "$num_runs" = 10 ]; then
  # Replace (or append) the G1 section of docs/results.md: from its heading to the next "## ".
  python3 - "$exp_dir/results_g1.md" docs/results.md <<'PY'
import re, sys
section, doc = open(sys.argv[1]).read().strip() + "\n", open(sys.argv[2]).read()
pattern = re.compile(r"## Unitree G1 with the Livox MID-360.*?(?=^## |\Z)", re.S | re.M)
doc = pattern.sub(lambda _: section + "\n", doc) if pattern.search(doc) else doc.rstrip() + "\n\n" + section
open(sys.argv[2], "w").write(doc)
PY
  echo "experiments_g1: docs/results.md updated" >&2
fi
