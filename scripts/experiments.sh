#!/usr/bin/env bash
# Reproduces the seed's evaluation (Hornung et al. 2014) on simulator data, in one command:
#   office, 10 random 5 m walks (seeds 1-10), tracking from the first ground-truth pose:
#     laser ray casting vs endpoint, depth ray casting vs endpoint (500 particles, uncalibrated);
#     laser ray casting, calibrated vs uncalibrated motion model, 25/50/100/250/500/1000/2000 particles
#     (the model is calibrated in the run on two separate calibration sessions, seeds 101 and 102),
#     and a third model with the calibrated noise but the identity drift matrix (M's share alone);
#   global localization (laser ray casting, 20000 particles until converged): success rate and
#     distance walked until convergence, office (the same 10 walks) and two-level world (10 walks
#     up the stairs, along the upper level and back down, seeds 1-10).
#   worlds that differ from their maps (unmapped furniture, doors, glass, people; docs/simulator.md):
#     laser ray casting and endpoint tracking in office_mismatch (the same 10 walks) and
#     geb079_mismatch (10 corridor walks; needs ../shared/data), with the consistency figures.
# Each walk is simulated once and reused by every configuration; runs execute $HMCL_JOBS (2) at a
# time. Everything goes to runs/experiments-<time>/ (configs, manifest, logs, per-run reports,
# runs.csv, results.md, plots); a full run then rewrites docs/results.md and docs/images/results_*.png.
#
#   bash scripts/experiments.sh            # the full evaluation
#   bash scripts/experiments.sh --quick    # 3 walks, 100 and 500 particles: a smoke test (docs untouched)
#
# HMCL_BUILD_DIR=DIR uses (and incrementally builds) the apps in DIR instead of scripts/build.sh's build/.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
command_line="bash scripts/experiments.sh${*:+ $*}"

quick=0
for arg in "$@"; do
  case "$arg" in
    --quick) quick=1 ;;
    -h | --help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "experiments: unknown option '$arg' (see --help)" >&2; exit 2 ;;
  esac
done
jobs=${HMCL_JOBS:-2}
if [ "$quick" = 1 ]; then
  num_runs=3 particle_counts="100 500"
else
  num_runs=10 particle_counts="25 50 100 250 500 1000 2000"
fi
t_start=$(date +%s)
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
dirty=$(git status --porcelain -- modules apps config scripts 2>/dev/null | head -1)
load_start=$(cut -d' ' -f1-3 /proc/loadavg)
phase_times=""
phase() {  # phase NAME: closes the previous phase's timer
  local now; now=$(date +%s)
  [ -z "${phase_name:-}" ] || phase_times+="  ${phase_name}: $((now - phase_start))"$'\n'
  phase_name=$1 phase_start=$now
  [ "$1" = end ] || echo "experiments: == $1" >&2
}

phase build
apps="hmcl-sim hmcl-odometry hmcl-localize hmcl-eval hmcl-calibrate"
if [ -n "${HMCL_BUILD_DIR:-}" ]; then
  build_dir=$HMCL_BUILD_DIR
  [ -f "$build_dir/CMakeCache.txt" ] || cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build_dir" -j"$jobs" --target $apps >"/tmp/hmcl-experiments-build.log" 2>&1 ||
    { tail -30 /tmp/hmcl-experiments-build.log; exit 1; }
else
  build_dir=build
  bash scripts/build.sh >/tmp/hmcl-experiments-build.log 2>&1 || { tail -30 /tmp/hmcl-experiments-build.log; exit 1; }
fi
bin=$root/$build_dir/apps
[[ "$build_dir" = /* ]] && bin=$build_dir/apps
for app in $apps; do [ -x "$bin/$app/$app" ] || { echo "experiments: $bin/$app/$app missing" >&2; exit 1; }; done
command -v gnuplot >/dev/null || { echo "experiments: gnuplot is needed for the plots" >&2; exit 1; }

stamp=$(date -u +%Y%m%d-%H%M%S)
suffix=""
[ "$quick" = 0 ] || suffix=-quick
exp_dir=$root/runs/experiments-$stamp$suffix
mkdir -p "$exp_dir"/{configs,sim,calibration}
touch "$exp_dir/failures.txt"
echo "experiments: run directory ${exp_dir#"$root"/}" >&2
tool="python3 $root/scripts/experiments/lcmlog_tool.py"
office_world=config/worlds/office.yaml office_path=config/paths/office_random_5m.yaml
two_level_world=config/worlds/two_level.yaml two_level_path=config/paths/two_level_stairs.yaml
session_path=config/calibration/session_office.yaml
cp "$office_world" "$office_path" "$two_level_world" "$two_level_path" "$session_path" config/worlds/*_mismatch.yaml \
  config/localization/*.yaml config/robots/nao/odometry.yaml config/calibration/calibration.yaml "$exp_dir/configs/"

# ---- 1. simulate every walk once, odometry over each, laser-only copies ----
phase simulate
sim_jobs=$exp_dir/sim/jobs.txt
: >"$sim_jobs"
for ((i = 1; i <= num_runs; i++)); do
  printf 'office %s %s %d office_%02d\n' "$office_world" "$office_path" "$i" "$i" >>"$sim_jobs"
  printf 'two_level %s %s %d two_level_%02d\n' "$two_level_world" "$two_level_path" "$i" "$i" >>"$sim_jobs"
done
for seed in 101 102; do printf 'calibration %s %s %d session_%d\n' "$office_world" "$session_path" "$seed" "$seed" >>"$sim_jobs"; done
# Worlds that differ from their maps (docs/simulator.md): the office variant over the same random
# walks, geb079's over its corridor walk (needs ../shared/data: the real OctoMap is both its world and map).
office_mismatch_world=config/worlds/office_mismatch.yaml geb079_mismatch_world=config/worlds/geb079_mismatch.yaml
geb079_path=config/paths/geb079_corridor_5m.yaml geb079_map=$root/../shared/data/maps/geb079.bt
[ -f "$geb079_map" ] || echo "experiments: $geb079_map not found: the geb079 mismatch runs are left out" >&2
for ((i = 1; i <= num_runs; i++)); do
  printf 'office_mismatch %s %s %d office_mismatch_%02d\n' "$office_mismatch_world" "$office_path" "$i" "$i" >>"$sim_jobs"
  [ ! -f "$geb079_map" ] ||
    printf 'geb079_mismatch %s %s %d geb079_mismatch_%02d\n' "$geb079_mismatch_world" "$geb079_path" "$i" "$i" >>"$sim_jobs"
done
"$bin/hmcl-sim/hmcl-sim" --world "$office_world" --map-out "$exp_dir/sim/office.bt" --quiet
"$bin/hmcl-sim/hmcl-sim" --world "$two_level_world" --map-out "$exp_dir/sim/two_level.bt" --quiet
sim_total=$(wc -l <"$sim_jobs")
export EXP_BIN=$bin EXP_SIM=$exp_dir/sim EXP_TOOL=$tool EXP_SIM_TOTAL=$sim_total
simulate_one() {  # WORLD_NAME WORLD PATH SEED NAME: sensors -> odometry -> laser-only copy
  local out=$EXP_SIM/$5
  "$EXP_BIN/hmcl-sim/hmcl-sim" --world "$2" --path "$3" --seed "$4" --out "$out.lcmlog" \
    2>"$out.sim.stderr" || { echo "experiments: hmcl-sim failed for $5 (see $out.sim.stderr)" >&2; return 1; }
  "$EXP_BIN/hmcl-odometry/hmcl-odometry" --config config/robots/nao/odometry.yaml --log "$out.lcmlog" \
    --out "$out.odo.lcmlog" 2>"$out.odometry.stderr" || { echo "experiments: hmcl-odometry failed for $5" >&2; return 1; }
  rm -f "$out.lcmlog"  # the odometry log holds every input message too
  $EXP_TOOL drop "$out.odo.lcmlog" "$out.laser.lcmlog" DEPTH_POINTS
  local n; n=$({ flock 9; echo "$5" >>"$EXP_SIM/done.txt"; wc -l <"$EXP_SIM/done.txt"; } 9>"$EXP_SIM/.lock")
  printf 'experiments: [%2d/%d] simulated %-14s %s\n' "$n" "$EXP_SIM_TOTAL" "$5" \
    "$(grep -o '[0-9.]* m planned, [0-9.]* s simulated' "$out.sim.stderr" | tail -1)" >&2
}
export -f simulate_one
xargs -P "$jobs" -L 1 bash -c 'simulate_one "$@"' _ <"$sim_jobs"

# ---- 2. calibrate the motion model on the two sessions (never on the test walks) ----
phase calibrate
"$bin/hmcl-calibrate/hmcl-calibrate" --log "$exp_dir/sim/session_101.odo.lcmlog" \
  --log "$exp_dir/sim/session_102.odo.lcmlog" --holdout "$exp_dir/sim/office_01.odo.lcmlog" \
  --out "$exp_dir/calibration/motion.yaml" --report "$exp_dir/calibration/report" \
  >"$exp_dir/calibration/stdout.txt" 2>"$exp_dir/calibration/stderr.txt" ||
  { tail -20 "$exp_dir/calibration/stderr.txt"; exit 1; }
cat "$exp_dir/calibration/stdout.txt" "$exp_dir/calibration/stderr.txt" | grep -A3 'M =' | head -4 >&2 || true

# ---- 3. configurations: the repository's, with particle count and one filter thread per run ----
# The calibrated noise with the identity drift matrix: separates what M does from the narrower noise.
sed 's/^\( *drift_matrix:\).*/\1 [[1, 0, 0], [0, 1, 0], [0, 0, 1]]/' "$exp_dir/calibration/motion.yaml" \
  >"$exp_dir/calibration/motion_identity.yaml"
grep -q 'drift_matrix: \[\[1, 0, 0\]' "$exp_dir/calibration/motion_identity.yaml" ||
  { echo "experiments: no drift_matrix in calibration/motion.yaml" >&2; exit 1; }
make_config() {  # NAME BASE PARTICLES MOTION(uncalibrated|calibrated|identity)
  local includes="$root/config/localization/$2.yaml" note=""
  # Among includes the first listed wins, so the motion file goes before the base config.
  case "$4" in
    calibrated) includes="$exp_dir/calibration/motion.yaml, $includes" note=" with the motion model calibrated in this run" ;;
    identity) includes="$exp_dir/calibration/motion_identity.yaml, $includes"
      note=" with the calibrated noise but the identity drift matrix" ;;
  esac
  cat >"$exp_dir/configs/$1.yaml" <<YAML
# scripts/experiments.sh: config/localization/$2.yaml$note, $3 particles
include: [$includes]
filter: {num_particles: $3, threads: 1}
YAML
  echo "$exp_dir/configs/$1.yaml"
}
jobs_file=$exp_dir/jobs.txt
: >"$jobs_file"
: >"$exp_dir/keep_labels.txt"
# Run i of every configuration has filter seed i: with one seed for all, the ten walks share the
# filter's random draws (the initial cloud's offsets, the motion noise), so their errors are not
# independent, and for global localization the draw decides the outcome (docs/results.md).
add_job() {  # LABEL CONFIG INPUT(laser|odo) INIT MAP RUN_NAME (the seed is the global $i)
  local input=$exp_dir/sim/$6.$3.lcmlog init=$4
  [ "$init" = truth ] && init=$($tool first-pose "$input")
  echo "$1 $2 $input $init $5 $6 $i" >>"$jobs_file"
}
office_map=$exp_dir/sim/office.bt two_level_map=$exp_dir/sim/two_level.bt
for ((i = 1; i <= num_runs; i++)); do
  run=$(printf 'office_%02d' "$i")
  for sensor_model in laser-raycasting:nao_laser:laser laser-endpoint:nao_laser_endpoint:laser \
    depth-raycasting:nao_depth_raycasting:odo depth-endpoint:nao_depth:odo; do
    IFS=: read -r name base input <<<"$sensor_model"
    add_job "track:$name-uncalibrated-500" "$(make_config "$name-uncalibrated-500" "$base" 500 uncalibrated)" "$input" truth "$office_map" "$run"
  done
  for n in $particle_counts; do
    for motion in uncalibrated calibrated identity; do
      [ "$n-$motion" = 500-uncalibrated ] || add_job "track:laser-raycasting-$motion-$n" \
        "$(make_config "laser-raycasting-$motion-$n" nao_laser "$n" "$motion")" laser truth "$office_map" "$run"
    done
  done
  add_job "global-office:laser-raycasting-uncalibrated-500" "$exp_dir/configs/laser-raycasting-uncalibrated-500.yaml" \
    laser global "$office_map" "$run"
  add_job "global-two_level:laser-raycasting-uncalibrated-500" "$exp_dir/configs/laser-raycasting-uncalibrated-500.yaml" \
    laser global "$two_level_map" "$(printf 'two_level_%02d' "$i")"
  for name in laser-raycasting laser-endpoint; do  # the configurations made above, on the mismatch worlds
    add_job "mismatch-office:$name-uncalibrated-500" "$exp_dir/configs/$name-uncalibrated-500.yaml" laser truth \
      "$office_map" "$(printf 'office_mismatch_%02d' "$i")"
    [ ! -f "$geb079_map" ] || add_job "mismatch-geb079:$name-uncalibrated-500" "$exp_dir/configs/$name-uncalibrated-500.yaml" \
      laser truth "$geb079_map" "$(printf 'geb079_mismatch_%02d' "$i")"
  done
done
# Result logs kept for the example figures (hmcl-eval with plots over them below).
echo "track:laser-raycasting-uncalibrated-500 office_01" >>"$exp_dir/keep_labels.txt"
echo "global-two_level:laser-raycasting-uncalibrated-500 two_level_01" >>"$exp_dir/keep_labels.txt"

# ---- 4. localize + evaluate, $jobs at a time; the slow ones (depth ray casting, 2000) first ----
phase localize
export EXP_DIR=$exp_dir EXP_TOTAL
EXP_TOTAL=$(wc -l <"$jobs_file")
echo "experiments: $EXP_TOTAL localization runs, $jobs at a time" >&2
{ grep -e depth-raycasting -e -2000 -e global "$jobs_file" || true; grep -v -e depth-raycasting -e -2000 -e global "$jobs_file" || true; } |
  xargs -P "$jobs" -L 1 bash scripts/experiments/run_one.sh

# ---- 5. example figures, tables and plots ----
phase report
example() {  # LABEL RUN MAP NAME
  local work="$exp_dir/localize/${1//[:\/]/_}/$2"
  "$bin/hmcl-eval/hmcl-eval" --log "$work/result.lcmlog" --map "$3" --report "$exp_dir/examples/$4" -q \
    --label "$1 $2" && rm -f "$work/result.lcmlog"
}
example track:laser-raycasting-uncalibrated-500 office_01 "$office_map" tracking_office
example global-two_level:laser-raycasting-uncalibrated-500 two_level_01 "$two_level_map" global_two_level
phase end
t_end=$(date +%s)

cat >"$exp_dir/manifest.yaml" <<MANIFEST
# hmcl experiments run
command: "$command_line"
commit: $commit$([ -n "$dirty" ] && echo " (the tree had uncommitted changes in modules/apps/config/scripts)")
date: $(date -u +%Y-%m-%dT%H:%M:%SZ)
host: {cpus: $(nproc), load_average_at_start: "$load_start", load_average_at_end: "$(cut -d' ' -f1-3 /proc/loadavg)"}
build_dir: $build_dir
parallel_jobs: $jobs
runs_per_configuration: $num_runs
particle_counts: [${particle_counts// /, }]
office: {world: $office_world, path: $office_path, seeds: 1-$num_runs, map: sim/office.bt}
two_level: {world: $two_level_world, path: $two_level_path, seeds: 1-$num_runs, map: sim/two_level.bt}
office_mismatch: {world: $office_mismatch_world, path: $office_path, seeds: 1-$num_runs, map: sim/office.bt}
geb079_mismatch: {world: $geb079_mismatch_world, path: $geb079_path, seeds: 1-$num_runs, map: $([ -f "$geb079_map" ] && echo "$geb079_map" || echo "left out (no ../shared/data)")}
calibration: {sessions: $session_path, seeds: [101, 102], output: calibration/motion.yaml, report: calibration/report/}
localization_runs: $EXP_TOTAL
failures: $(wc -l <"$exp_dir/failures.txt")
wall_time_s: $((t_end - t_start))
phase_wall_time_s:
$phase_times
files: {configs: configs/, jobs: jobs.txt, per_run: localize/<label>/<run>/report/, table: runs.csv, results: results.md, plots: plots/}
MANIFEST

docs_args=()
[ "$quick" = 1 ] || docs_args=(--docs "$root/docs/results.md" --images "$root/docs/images")
python3 scripts/experiments/aggregate.py --run-dir "$exp_dir" --root "$root" "${docs_args[@]}"
failures=$(wc -l <"$exp_dir/failures.txt")
echo "experiments: done in $((t_end - t_start)) s; results: ${exp_dir#"$root"/}/results.md$([ "$quick" = 1 ] || echo ", docs/results.md")" >&2
[ "$failures" = 0 ] || { echo "experiments: $failures runs failed:" >&2; cat "$exp_dir/failures.txt" >&2; exit 1; }
