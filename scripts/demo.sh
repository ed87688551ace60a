#!/usr/bin/env bash
# The end-to-end demo (the README's main command). Installs and builds what is missing, then:
#   1. hmcl-sim walks the Nao through a world and writes the sensor log and the map;
#   2. hmcl-odometry and hmcl-localize run as separate processes talking LCM while the real
#      lcm-logplayer replays the sensor log and the real lcm-logger records everything;
#   3. hmcl-eval compares the estimates with the ground truth and writes plots.
# Everything of the run goes to one directory (runs/demo-<world>-<time>/) with a manifest.
#
#   bash scripts/demo.sh            # the office world (simulated, 8 x 6 m)
#   bash scripts/demo.sh geb079     # the real Freiburg building map ../shared/data/maps/geb079.bt
#   bash scripts/demo.sh --robot g1 [office|geb079]   # the Unitree G1 with its MID-360 lidar
#
# LCM runs on UDP multicast. As root the processes run in a private network namespace (only its
# loopback, with a multicast route), so no traffic leaves the machine and nothing else is touched;
# otherwise on $LCM_DEFAULT_URL / LCM's default URL.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
# --robot nao|g1: which robot's simulator, odometry and localization configs (default nao).
robot=nao positional=()
while [ $# -gt 0 ]; do
  case "$1" in
    --robot) robot=${2:?"demo: --robot needs nao or g1"}; shift 2 ;;
    --robot=*) robot=${1#*=}; shift ;;
    *) positional+=("$1"); shift ;;
  esac
done
case "$robot" in
  nao) sim_config=config/sim/default.yaml odometry_config=config/robots/nao/odometry.yaml
    localize_config=config/localization/nao_laser.yaml torso_z=0.30 ;;
  g1) sim_config=config/sim/g1.yaml odometry_config=config/robots/g1/odometry.yaml
    localize_config=config/robots/g1/localization_lidar.yaml torso_z=0.72 ;;
  *) echo "demo: unknown robot '$robot' (nao or g1)"; exit 2 ;;
esac
world=${positional[0]:-office}
speed=${HMCL_DEMO_SPEED:-2}

# ---- setup: packages, configure, build only the demo's four apps, with progress --------------------
log=${TMPDIR:-/tmp}/hmcl-demo-build.log
: >"$log"
echo "demo: setup output goes to $log"
t0=$(date +%s)
elapsed() { local s=$(( $(date +%s) - $1 )); printf '%d min %02d s' $((s / 60)) $((s % 60)); }
fail() { echo "demo: $1 failed; the last lines of $log:"; tail -30 "$log"; exit 1; }

# Not the viewer's venv (about 1 GB from PyPI, minutes): the demo does not use it.
echo "demo: [setup 1/3] Debian packages (scripts/install_deps.sh; the 1 GB viewer venv is left for later)"
HMCL_VIEWER_VENV=skip bash scripts/install_deps.sh >>"$log" 2>&1 &
deps=$!
while kill -0 "$deps" 2>/dev/null; do
  sleep 10
  kill -0 "$deps" 2>/dev/null && echo "demo:   still installing: $(grep -c '^Setting up' "$log" || true) packages set up so far ($(elapsed "$t0"))"
done
wait "$deps" || fail "package install"
grep '^install_deps:' "$log" | tail -1 | sed 's/^/demo:   /'

echo "demo: [setup 2/3] configure (cmake, Release, Ninja) into build/"
t1=$(date +%s)
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >>"$log" 2>&1 || fail "configure"
fi
echo "demo:   done ($(elapsed "$t1"))"

# Ninja prints [n/N] per step: a line per tenth (and the first), so the build is never silent.
demo_targets=(hmcl-sim hmcl-odometry hmcl-localize hmcl-eval)
echo "demo: [setup 3/3] build ${demo_targets[*]} (2 jobs; the tests and benchmarks are not needed here)"
t2=$(date +%s)
set +e
cmake --build build -j"${HMCL_JOBS:-2}" --target "${demo_targets[@]}" 2>&1 | bash scripts/build_progress.sh "$log" "demo:  "
status=${PIPESTATUS[0]}
set -e
[ "$status" -eq 0 ] || fail "build"
echo "demo:   build done ($(elapsed "$t2")); setup took $(elapsed "$t0") in all"
bin=build/apps

case "$world" in
  office)
    world_file=config/worlds/office.yaml
    path_file=config/paths/office_5m.yaml ;;
  geb079)
    world_file=config/worlds/geb079.yaml
    path_file=config/paths/geb079_corridor_5m.yaml
    [ -f ../shared/data/maps/geb079.bt ] || { echo "demo: ../shared/data/maps/geb079.bt not found"; exit 1; } ;;
  *) echo "usage: $0 [--robot nao|g1] [office|geb079]"; exit 2 ;;
esac

run_dir=runs/demo-$world$([ "$robot" = nao ] || echo "-$robot")-$(date +%Y%m%d-%H%M%S)
mkdir -p "$run_dir"
cp "$world_file" "$path_file" "$sim_config" "$localize_config" config/localization/common.yaml \
   "$odometry_config" "$run_dir/"
echo "demo: run directory $run_dir"

echo "demo: [1/3] simulating $(basename "$path_file" .yaml) in $world"
"$bin/hmcl-sim/hmcl-sim" --world "$world_file" --path "$path_file" --seed 3 --config "$sim_config" \
  --out "$run_dir/sensors.lcmlog" --map-out "$run_dir/map.bt"
# The robot starts where the path starts; the torso height comes from the first odometry.
start=$(sed -n 's/.*start: *{x: *\([-0-9.]*\), *y: *\([-0-9.]*\), *yaw_deg: *\([-0-9.]*\)}.*/\1 \2 \3/p' "$path_file")
read -r sx sy syaw <<<"$start"
initial_pose="$sx,$sy,$torso_z,0,0,$(awk -v d="$syaw" 'BEGIN{printf "%.6f", d*3.14159265358979/180}')"

url="udpm://239.255.76.67:7667?ttl=0"
rmem_max=$(cat /proc/sys/net/core/rmem_max 2>/dev/null || echo 8388608)
recv_buf=$(( rmem_max < 8388608 ? rmem_max : 8388608 ))
live() {
  # Inside this function all processes share one LCM network.
  local log="$1" out="$2" map="$3"
  # The logger receives everything: give its socket a receive buffer (docs/distributed.md).
  local sep="?"; case "$url" in *\?*) sep="&" ;; esac
  lcm-logger -q -f --lcm-url="$url${sep}recv_buf_size=$recv_buf" "$out" & local logger=$!
  "$root/$bin/hmcl-odometry/hmcl-odometry" --config "$odometry_config" --lcm-url "$url" \
    2>"$run_dir/odometry.stderr" & local odometry=$!
  "$root/$bin/hmcl-localize/hmcl-localize" --config "$localize_config" --map "$map" \
    --initial-pose "$initial_pose" --lcm-url "$url" 2>"$run_dir/localize.stderr" & local localize=$!
  # Start the replay once both modules say they are ready (subscribed, map loaded): their
  # "live on ... (ready" line. A fixed sleep was too short for a large map (issue 14).
  local waited=0
  until grep -q "live on" "$run_dir/odometry.stderr" 2>/dev/null && grep -q "live on" "$run_dir/localize.stderr" 2>/dev/null; do
    sleep 0.2; waited=$((waited + 1))
    [ "$waited" -lt 600 ] || { echo "demo: the modules did not get ready in 120 s"; cat "$run_dir"/*.stderr; exit 1; }
    kill -0 "$localize" 2>/dev/null || { echo "demo: hmcl-localize ended early:"; cat "$run_dir/localize.stderr"; exit 1; }
  done
  echo "demo:   modules ready after $(awk -v n="$waited" 'BEGIN{printf "%.1f", n * 0.2}') s; starting the replay"
  lcm-logplayer --speed="$speed" --lcm-url="$url" "$log"
  sleep 2  # let the last messages through
  kill -INT "$localize" "$odometry"; wait "$localize" "$odometry" || true
  kill -INT "$logger"; wait "$logger" || true
}

echo "demo: [2/3] live: lcm-logplayer (x$speed) -> hmcl-odometry -> hmcl-localize, lcm-logger recording"
if [ "$(id -u)" -eq 0 ] && unshare --net true 2>/dev/null; then
  export -f live; export root bin url speed initial_pose run_dir odometry_config localize_config recv_buf
  unshare --net bash -c 'ip link set lo up && ip route add 224.0.0.0/4 dev lo && live "$@"' _ \
    "$run_dir/sensors.lcmlog" "$run_dir/result.lcmlog" "$run_dir/map.bt"
else
  url="${LCM_DEFAULT_URL:-$url}"
  live "$run_dir/sensors.lcmlog" "$run_dir/result.lcmlog" "$run_dir/map.bt"
fi
tail -1 "$run_dir/odometry.stderr"
tail -1 "$run_dir/localize.stderr"

echo "demo: [3/3] evaluating"
"$bin/hmcl-eval/hmcl-eval" --log "$run_dir/result.lcmlog" --map "$run_dir/map.bt" --report "$run_dir/report"
cat >"$run_dir/manifest.yaml" <<MANIFEST
# hmcl demo run
commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)
date: $(date -u +%Y-%m-%dT%H:%M:%SZ)
robot: $robot
world: $world_file
path: $path_file
seed: 3
replay_speed: $speed
initial_pose: [$initial_pose]
lcm_url: "$url"
files: {sensors: sensors.lcmlog, map: map.bt, result: result.lcmlog, report: report/}
MANIFEST
echo "demo: done. Plots and tables: $run_dir/report/"
[ -x "${HMCL_VENV:-$root/.venv}/bin/python" ] ||
  echo "demo: for the 3D viewer, once: bash scripts/install_deps.sh (its venv, about 1 GB) && cmake --build build -j2"
echo "demo: watch it in 3D: build/hmcl-view --log $run_dir/result.lcmlog --map $run_dir/map.bt --config $localize_config"
echo "      (live: build/hmcl-view --map MAP --lcm-url URL beside hmcl-localize; headless: open the printed URL; docs/viewer.md)"
