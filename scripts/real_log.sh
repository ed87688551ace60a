#!/usr/bin/env bash
# Tracking on the real recording ../shared/data/real/fr079_first500.lcmlog (a SICK LMS on a wheeled
# base in Freiburg building 079, map ../shared/data/maps/geb079.bt) with the shipped filter
# settings: config/localization/sick_base_laser{,_endpoint}.yaml, started at the first
# ground-truth pose. Runs seeds 1..N x both range models x recovery (shipped default, and off),
# evaluates each run with hmcl-eval and prints the issue-13 target figures per configuration:
# share of estimates within 0.3 m, median xy, estimates reported LOST while within 0.3 m, and
# consistency (truth inside the reported 95 % xy ellipse / yaw interval, NEES on x, y, yaw).
#
#   bash scripts/real_log.sh                       # 5 seeds, both models, recovery default and off
#   bash scripts/real_log.sh --seeds 2 --recovery off --models endpoint
#   bash scripts/real_log.sh --override 'my_{model}.yaml'   # layer a YAML over the configs; {model}
#                                                  # becomes raycasting or endpoint (their keys differ)
#
# Options: --seeds N (5), --models "raycasting endpoint", --recovery default|off|both (both),
# --override FILE, --out DIR (runs/real_log-<time>), --data DIR (../shared/data).
# HMCL_KEEP_LOGS=1 keeps each run's result .lcmlog (with LOCALIZATION_STATUS) beside its report.
# HMCL_BUILD_DIR=DIR uses the apps in DIR (default build/; built if missing). Runs $HMCL_JOBS (2) at a time.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
seeds=5 models="raycasting endpoint" recovery=both override="" out="" data="$root/../shared/data"
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) seeds=$2; shift 2 ;;
    --models) models=$2; shift 2 ;;
    --recovery) recovery=$2; shift 2 ;;
    --override) override=$(realpath -m "$2"); shift 2 ;;
    --out) out=$2; shift 2 ;;
    --data) data=$(realpath "$2"); shift 2 ;;
    -h | --help) sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "real_log: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case "$recovery" in default) recoveries="default" ;; off) recoveries="off" ;; both) recoveries="default off" ;;
  *) echo "real_log: --recovery must be default, off or both" >&2; exit 2 ;; esac
log="$data/real/fr079_first500.lcmlog" map="$data/maps/geb079.bt"
for f in "$log" "$map"; do [ -f "$f" ] || { echo "real_log: $f not found (see --data)" >&2; exit 1; }; done
build=${HMCL_BUILD_DIR:-$root/build}
if [ ! -x "$build/apps/hmcl-localize/hmcl-localize" ] || [ ! -x "$build/apps/hmcl-eval/hmcl-eval" ]; then
  cmake --build "$build" -j"${HMCL_JOBS:-2}" --target hmcl-localize hmcl-eval >/dev/null
fi
out=${out:-$root/runs/real_log-$(date -u +%Y%m%d-%H%M%S)}
mkdir -p "$out"
initial_pose=17.8615,0.2704,0,0,0,0.0830  # the log's first GROUND_TRUTH pose (x, y, z, roll, pitch, yaw)
# The log's GROUND_TRUTH is a SLAM trajectory "good to about 0.1 m / 0.5°" (../shared/data/README.md),
# taken as 2 σ: its own error is added to the reported covariances for the consistency figures.
truth_sigma_xy=0.05 truth_sigma_yaw=0.0044

run_one() {  # model recovery seed
  local model=$1 rec=$2 seed=$3 name="$1-recovery_$2-seed$3" base over=${override//\{model\}/$1}
  base="$root/config/localization/sick_base_laser.yaml"
  [ "$model" = endpoint ] && base="$root/config/localization/sick_base_laser_endpoint.yaml"
  {
    echo "include: [${over:+$over, }$base]"  # the first listed wins: the override
    echo "filter:"
    echo "  seed: $seed"
    [ "$rec" = off ] && echo "  recovery: false"
    true
  } >"$out/$name.yaml"
  "$build/apps/hmcl-localize/hmcl-localize" --config "$out/$name.yaml" --map "$map" --log "$log" \
    --out "$out/$name.lcmlog" --initial-pose "$initial_pose" >"$out/$name.localize.txt" 2>&1
  "$build/apps/hmcl-eval/hmcl-eval" --log "$out/$name.lcmlog" --report "$out/$name" --no-plots -q \
    --truth-sigma-xy "$truth_sigma_xy" --truth-sigma-yaw "$truth_sigma_yaw" \
    --label "$model recovery_$rec" --append-csv "$out/runs.csv"
  [ -n "${HMCL_KEEP_LOGS:-}" ] || rm -f "$out/$name.lcmlog"
}

jobs=${HMCL_JOBS:-2} running=0
for model in $models; do
  for rec in $recoveries; do
    for seed in $(seq 1 "$seeds"); do
      run_one "$model" "$rec" "$seed" &
      running=$((running + 1))
      if [ "$running" -ge "$jobs" ]; then wait -n; running=$((running - 1)); fi
    done
  done
done
wait

python3 - "$out/runs.csv" <<'EOF'
import csv, sys, statistics
rows = list(csv.DictReader(open(sys.argv[1])))
print(f"{'configuration':28} {'runs':>4} {'within 0.3 m':>13} {'median xy':>10} {'LOST within':>11}"
      f" {'xy95':>6} {'yaw95':>6} {'NEES med':>9} {'ms/upd':>7}")
for label in sorted({r['label'] for r in rows}):
    rs = [r for r in rows if r['label'] == label]
    f = lambda k: [float(r[k]) for r in rs if r[k] != '']
    within, med = f('within_xy_fraction'), f('median_xy')
    print(f"{label:28} {len(rs):4d} {100*min(within):5.1f}-{100*max(within):5.1f} % "
          f"{100*statistics.median(med):7.1f} cm {int(sum(f('lost_while_within'))):11d}"
          f" {100*statistics.mean(f('in_xy95')):5.1f}% {100*statistics.mean(f('in_yaw95')):5.1f}%"
          f" {statistics.median(f('median_nees')):9.3g} {statistics.mean(f('update_ms_mean')):7.2f}")
print("within 0.3 m: min-max over seeds; median xy: median over seeds of each run's median;"
      " LOST within: summed over seeds; xy95/yaw95: truth inside the reported 95 % region, mean over seeds")
EOF
echo "real_log: per-run reports and runs.csv in $out"
