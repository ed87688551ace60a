#!/usr/bin/env bash
# Soak and kill -9: hmcl-odometry + hmcl-localize live under hmcl-launch on a long simulated walk
# (a 4 m loop in the office, repeated) replayed at high speed, recorded by hmcl-record (and by
# lcm-logger beside it on the same channels, to compare what each kept); samples
# resident memory, open file descriptors and threads of both modules, and prints the figures
# (docs/reliability.md). Needs root: everything runs in a private network namespace whose only
# interface is loopback, so the multicast never leaves it (and no other LCM user on the machine
# sees it or disturbs it).
#   scripts/soak.sh [--robot-minutes M] [--speed S] [--kill MODULE@MIN ...] [--out DIR]
#     --robot-minutes M       robot time to walk (default 120; one loop is 58.5 s)
#     --speed S               lcm-logplayer speed factor (default 8)
#     --kill MODULE@MIN       kill -9 hmcl-MODULE (localize or odometry) at robot minute MIN; hmcl-launch
#                             restarts it; hmcl-localize warm-starts from localization.state_file
#                             (repeatable, in time order)
#     --out DIR               outputs (default runs/soak): walk log, map, recording, samples.csv
# Env: HMCL_BUILD_DIR (default build; needs the apps and test/distributed/hmcl_soak_figures),
#      HMCL_SOAK_SAMPLE_S (sampling interval, default 20).
set -euo pipefail
cd "$(dirname "$0")/.."
src=$PWD
minutes=120 speed=8 out=runs/soak kills=()
while [ $# -gt 0 ]; do
  case "$1" in
    --robot-minutes) minutes="$2"; shift 2 ;;
    --speed) speed="$2"; shift 2 ;;
    --kill) kills+=("$2"); shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n 2,16p "$0"; exit 0 ;;
    *) echo "soak.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
build=$(realpath "${HMCL_BUILD_DIR:-build}")
sample_s=${HMCL_SOAK_SAMPLE_S:-20}
for f in apps/hmcl-sim/hmcl-sim apps/hmcl-odometry/hmcl-odometry apps/hmcl-localize/hmcl-localize \
         apps/hmcl-launch/hmcl-launch apps/hmcl-record/hmcl-record test/distributed/hmcl_soak_figures; do
  [ -x "$build/$f" ] || { echo "soak.sh: $build/$f is not built (cmake --build $build --target $(basename "$f"))" >&2; exit 1; }
done
for tool in lcm-logger lcm-logplayer ip; do  # lcm-logger: the comparison recorder
  command -v "$tool" > /dev/null || { echo "soak.sh: $tool is not installed (scripts/install_deps.sh)" >&2; exit 1; }
done
[ "$(id -u)" = 0 ] || { echo "soak.sh: needs root for its private network namespace" >&2; exit 1; }
mkdir -p "$out"
out=$(realpath "$out")

# The walk: ceil(M / 0.975) loops (58.5 s each) of straight 2 m, turn 180°, back, turn 180° (ends where it began).
loops=$(awk -v m="$minutes" 'BEGIN { n = int(m * 60 / 58.5); if (n * 58.5 < m * 60) n++; print (n < 1 ? 1 : n) }')
walk="$out/walk_${loops}.lcmlog"
if [ ! -s "$walk" ]; then
  { echo "path:"; echo "  name: soak_${loops}_loops"; echo "  start: {x: 0.9, y: 2.1, yaw_deg: 0}"; echo "  segments:"
    for _ in $(seq "$loops"); do printf '    - straight: 2.0\n    - turn: 180\n    - straight: 2.0\n    - turn: 180\n'; done
  } > "$out/path.yaml"
  printf 'include: [%s/config/sim/default.yaml]\nsim:\n  depth: {enabled: false}\n' "$src" > "$out/sim.yaml"
  echo "soak.sh: simulating $loops loops ($minutes robot minutes) into $walk"
  nice -n 10 "$build/apps/hmcl-sim/hmcl-sim" --quiet --world "$src/config/worlds/office.yaml" --path "$out/path.yaml" \
    --config "$out/sim.yaml" --seed 3 --out "$walk" --map-out "$out/office.bt"
fi

ns=hmcl-soak-$$
cleanup() {
  [ -n "${launch_pid:-}" ] && kill -TERM "$launch_pid" 2> /dev/null && wait "$launch_pid" 2> /dev/null
  ip netns del "$ns" 2> /dev/null || true
}
trap cleanup EXIT
ip netns add "$ns"
ip -n "$ns" link set lo up
ip -n "$ns" link set lo multicast on
ip -n "$ns" route add 224.0.0.0/4 dev lo

record="$out/record.lcmlog" state="$out/localize.state" record_lcm_logger="$out/record_lcm_logger.lcmlog"
rm -f "$record" "$record_lcm_logger" "$state" "$out/samples.csv"
cat > "$out/soak_launch.yaml" <<EOF
# Written by scripts/soak.sh.
# A 4 MB receive buffer (as far as net.core.rmem_max allows): at high replay speeds a module busy
# in a filter update must not lose packets to a full default buffer.
lcm_url: "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
stop_timeout_s: 10
stop_all_delay_s: 3
restart: {initial_backoff_s: 0.5, max_backoff_s: 5, reset_after_s: 30, max_restarts: 10}
modules:
  - name: recorder
    program: $build/apps/hmcl-record/hmcl-record
    args: ["--channel=POSE_ESTIMATE|LOCALIZATION_STATUS|ODOMETRY|GROUND_TRUTH", --force, "$record"]
  - name: lcm_logger      # the same channels, to compare: LCM's default queue of 30 messages
    program: lcm-logger
    args: ["--channel=POSE_ESTIMATE|LOCALIZATION_STATUS|ODOMETRY|GROUND_TRUTH", --force, --quiet, "$record_lcm_logger"]
  - name: odometry
    program: $build/apps/hmcl-odometry/hmcl-odometry
    config: $src/config/robots/nao/odometry.yaml
  - name: localize
    program: $build/apps/hmcl-localize/hmcl-localize
    config: $src/config/localization/nao_laser.yaml
    args: [--map, "$out/office.bt", "--initial-pose=0.9,2.1,0.33,0,0,0", --set, "localization.state_file=$state",
           # robot time: a restart takes ~1 s of wall time, i.e. $speed s at this speed
           --set, "localization.resume_max_age=$(awk -v s="$speed" 'BEGIN { print 10 * (s > 1 ? s : 1) }')"]
  - name: player
    program: lcm-logplayer
    args: ["--speed=$speed", "--regexp=(?!(ODOMETRY|POSE_ESTIMATE|PARTICLES|LOCALIZATION_STATUS)$).*", "$walk"]
    start_delay_s: 4
    restart: never
    stops_all: true
EOF

echo "soak.sh: $minutes robot minutes at speed $speed (~$(awk -v m="$minutes" -v s="$speed" 'BEGIN { printf "%.0f", m / s }') min); log $out/launch.txt"
start=$(date +%s)
ip netns exec "$ns" "$build/apps/hmcl-launch/hmcl-launch" "$out/soak_launch.yaml" > "$out/launch.txt" 2>&1 &
launch_pid=$!
echo "elapsed_s,module,pid,rss_kb,fds,threads" > "$out/samples.csv"
# The launcher's child processes running program $1 (hmcl-launch forks and execs each module).
child() {
  local p
  for p in $(cat /proc/"$launch_pid"/task/*/children 2> /dev/null || true); do
    if [ "$(cat /proc/"$p"/comm 2> /dev/null || true)" = "$1" ]; then echo "$p"; fi
  done
}
next_sample=0
pending_kills=("${kills[@]}")
while kill -0 "$launch_pid" 2> /dev/null; do
  now=$(( $(date +%s) - start ))
  if [ "$now" -ge "$next_sample" ]; then
    for m in hmcl-odometry hmcl-localize; do
      for p in $(child "$m"); do
        rss=$(awk '/^VmRSS/ { print $2 }' /proc/"$p"/status 2> /dev/null || true)
        thr=$(awk '/^Threads/ { print $2 }' /proc/"$p"/status 2> /dev/null || true)
        fds=$( (ls /proc/"$p"/fd 2> /dev/null || true) | wc -l)
        [ -n "$rss" ] && echo "$now,$m,$p,$rss,$fds,$thr" >> "$out/samples.csv"
      done
    done
    next_sample=$((now + sample_s))
  fi
  if [ ${#pending_kills[@]} -gt 0 ]; then
    victim=hmcl-${pending_kills[0]%@*} minute=${pending_kills[0]#*@}
    at=$(awk -v k="$minute" -v s="$speed" 'BEGIN { printf "%d", 4 + k * 60 / s }')
    if [ "$now" -ge "$at" ]; then
      p=$(child "$victim" | head -1 || true)
      if [ -n "$p" ]; then
        kill -9 "$p" && echo "soak.sh: kill -9 $victim (pid $p) at ${now} s (robot minute $minute at speed $speed)"
      fi
      pending_kills=("${pending_kills[@]:1}")
    fi
  fi
  sleep 1
done
wait "$launch_pid" && rc=0 || rc=$?
launch_pid=""
wall=$(( $(date +%s) - start ))
echo "soak.sh: hmcl-launch exit $rc after $wall s"
grep -E '^\[(odometry|localize)\] in:|^hmcl-launch: localize (ended|restart)|restart|resumed from|not resuming' "$out/launch.txt" || true

echo "--- resources (samples every ${sample_s} s; warm-up = first 10 % of the run) ---"
awk -F, -v wall="$wall" 'NR > 1 {
    key = $2 " pid " $3
    if (!(key in first)) { first[key] = $1; order[++n] = key }
    last[key] = $1
    if ($1 >= wall * 0.1 && !(key in warm)) warm[key] = $4
    if ($1 >= wall * 0.1) { if ($4 > maxr[key]) maxr[key] = $4; endr[key] = $4 }
    if (!(key in minf) || $5 < minf[key]) minf[key] = $5
    if ($5 > maxf[key]) maxf[key] = $5
    if (!(key in mint) || $6 < mint[key]) mint[key] = $6
    if ($6 > maxt[key]) maxt[key] = $6
  }
  END {
    for (i = 1; i <= n; i++) {
      k = order[i]
      if (k in warm)
        printf "%s: %d..%d s: RSS after warm-up %d kB, max %d kB, at the end %d kB (growth %+.1f %%); fds %d..%d; threads %d..%d\n",
          k, first[k], last[k], warm[k], maxr[k], endr[k], 100 * (maxr[k] - warm[k]) / warm[k], minf[k], maxf[k], mint[k], maxt[k]
      else
        printf "%s: %d..%d s: too short for a warm-up figure; fds %d..%d; threads %d..%d\n", k, first[k], last[k], minf[k], maxf[k], mint[k], maxt[k]
    }
  }' "$out/samples.csv"
echo "--- recording ---"
"$build/test/distributed/hmcl_soak_figures" "$record"
# The recorders against what the modules say they published (meaningful for runs nobody killed).
count() { python3 "$src/scripts/experiments/lcmlog_tool.py" count "$1" "$2"; }
for ch in ODOMETRY POSE_ESTIMATE LOCALIZATION_STATUS; do
  published=$(grep -oE "out: [^;]*" "$out/launch.txt" | grep -oE "\b$ch [0-9]+" | awk '{ s += $2 } END { print s + 0 }')
  echo "$ch: published (module summaries) $published, hmcl-record $(count "$record" "$ch"), lcm-logger $(count "$record_lcm_logger" "$ch")"
done
exit "$rc"
