#!/usr/bin/env bash
# G1 global localization in the simulated geb079 building (535 m² of standable floor): the MID-360
# with config/robots/g1/localization_lidar.yaml starts from particles over the whole map, as many
# as its global_particles_per_m2 asks, and on each of three 1.5 m walks along the corridor (sim
# seeds 1-3, filter seeds 1-3: three independent trials) must be within 10 cm from some estimate in
# the first metre to the end, never reporting TRACKING while more than 1 m off. With the fixed
# 20000 particles the search locked onto the corridor turned by 180°, 14-17 m off; with 600 per m²
# it converges in about 9 of 10 seeded trials (docs/localization.md, "Particles per m²").
#   g1_global_geb079.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 source=$2
urdf=$source/../shared/data/robots/g1/g1_29dof_rev_1_0.urdf  # as config/robots/g1/robot.yaml names it
octomap=$source/../shared/data/maps/geb079.bt                  # as config/worlds/geb079.yaml names it
for f in "$urdf" "$octomap"; do
  [ -f "$f" ] || { echo "g1 global skipped: $f is not present (../shared/data)"; exit 0; }
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
apps=$build/apps
# The start of config/paths/geb079_corridor_5m.yaml, 1.5 m of it.
cat >"$work/path.yaml" <<YAML
path:
  name: geb079_corridor_1500
  start: {x: -5.0, y: -0.6, yaw_deg: 0}
  segments:
    - straight: 1.5
YAML
"$apps/hmcl-sim/hmcl-sim" --world "$source/config/worlds/geb079.yaml" --map-out "$work/geb079.bt" --quiet
failed=0
for seed in 1 2 3; do
  "$apps/hmcl-sim/hmcl-sim" --quiet --world "$source/config/worlds/geb079.yaml" --path "$work/path.yaml" \
    --seed "$seed" --config "$source/config/sim/g1.yaml" --out "$work/sim.lcmlog" 2>/dev/null
  "$apps/hmcl-odometry/hmcl-odometry" --config "$source/config/robots/g1/odometry.yaml" --log "$work/sim.lcmlog" \
    --out "$work/odo.lcmlog" 2>/dev/null
  "$apps/hmcl-localize/hmcl-localize" --config "$source/config/robots/g1/localization_lidar.yaml" \
    --map "$work/geb079.bt" --log "$work/odo.lcmlog" --out "$work/global.lcmlog" --global --set filter.threads=1 \
    --set filter.seed="$seed" \
    2>"$work/localize.stderr"
  start=$(grep -o 'global localization: [0-9]* particles over [0-9.]* m²' "$work/localize.stderr")
  "$apps/hmcl-eval/hmcl-eval" --log "$work/global.lcmlog" --report "$work/report" -q --no-plots >/dev/null
  python3 - "$work/report/errors.csv" "walk $seed: $start" <<'PY' || failed=1
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
within_from = None  # the first estimate from which the xy error stays below 10 cm to the end
for i in range(len(rows) - 1, -1, -1):
    if float(rows[i]["err_xy"]) >= 0.10: break
    within_from = i
false_tracking = [r for r in rows if r["mode"] == "TRACKING" and float(r["err_xy"]) > 1.0]
first_tracking = next((r for r in rows if r["mode"] == "TRACKING"), None)
print(f"{sys.argv[2]}; final xy {float(rows[-1]['err_xy']) * 100:.1f} cm; within 10 cm from "
      + (f"{float(rows[within_from]['distance_m']):.2f} m walked" if within_from is not None else "never")
      + "; first TRACKING " + (f"{float(first_tracking['err_xy']) * 100:.1f} cm off" if first_tracking else "never")
      + f"; TRACKING more than 1 m off: {len(false_tracking)} estimates")
sys.exit(0 if within_from is not None and float(rows[within_from]["distance_m"]) < 1.0 and not false_tracking else 1)
PY
  count=$(awk '{print $3}' <<<"$start")
  [ "$count" -ge 300000 ] || { echo "FAIL: walk $seed started with $count particles, expected 600 per m²"; failed=1; }
done
[ "$failed" = 0 ] || { echo "FAIL: G1 global localization in geb079"; exit 1; }
echo "g1 global OK"
