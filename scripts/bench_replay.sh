#!/usr/bin/env bash
# Batch replay speed of hmcl-localize as a multiple of real time: simulates the 48 s office_5m
# walk once, adds odometry, then replays it through hmcl-localize (batch mode, all inputs and
# outputs written) 3 times per configuration and prints the median wall time, and the median CPU
# time (user + sys: on a shared machine the wall time also counts other processes' turns).
#   bash scripts/bench_replay.sh [PARTICLES] [CONFIG ...]      (default: 1000, nao_laser nao_laser_endpoint)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${HMCL_BUILD_DIR:-build}/apps
particles=${1:-1000}; shift || true
configs=("$@"); [ ${#configs[@]} -gt 0 ] || configs=(nao_laser nao_laser_endpoint)
dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
"$bin/hmcl-sim/hmcl-sim" --quiet --world config/worlds/office.yaml --path config/paths/office_5m.yaml --seed 3 \
  --out "$dir/run.lcmlog" --map-out "$dir/office.bt" >/dev/null 2>&1
"$bin/hmcl-odometry/hmcl-odometry" --config config/robots/nao/odometry.yaml --log "$dir/run.lcmlog" \
  --out "$dir/odo.lcmlog" 2>/dev/null
log_s=$(sed -n 's/^duration_s: *//p' "$dir/run.yaml")
echo "log: office_5m, ${log_s} s; $particles particles; load average $(cut -d' ' -f1-3 /proc/loadavg)"
for cfg in "${configs[@]}"; do
  printf 'include: %s\nfilter:\n  num_particles: %s\n' "$(pwd)/config/localization/$cfg.yaml" "$particles" >"$dir/$cfg.yaml"
  times=(); cpus=()
  for i in 1 2 3; do
    TIMEFORMAT='%R %U %S'
    measured=$( { time "$bin/hmcl-localize/hmcl-localize" --config "$dir/$cfg.yaml" --map "$dir/office.bt" \
      --log "$dir/odo.lcmlog" --out "$dir/out.lcmlog" --initial-pose 0.9,2.1,0.29,0,0,0 2>/dev/null; } 2>&1 )
    times+=("$(echo "$measured" | awk '{printf "%.3f", $1}')")
    cpus+=("$(echo "$measured" | awk '{printf "%.3f", $2 + $3}')")
  done
  median=$(printf '%s\n' "${times[@]}" | sort -g | sed -n 2p)
  cpu=$(printf '%s\n' "${cpus[@]}" | sort -g | sed -n 2p)
  awk -v c="$cfg" -v m="$median" -v l="$log_s" -v all="${times[*]}" -v cpu="$cpu" \
    'BEGIN{printf "%-22s median %.3f s of 3 (%s) = %.0fx real time; CPU %.3f s (%.0fx)\n", c, m, all, l / m, cpu, l / cpu}'
done
