#!/usr/bin/env bash
# The G1's MID-360 and D435 fused in one filter (config/robots/g1/localization_lidar_depth.yaml):
# a simulated office walk is tracked with both clouds scoring (the filter reads both channels and
# counts every cloud of either as a scan), within 5 cm mean xy, as each sensor alone is.
#   g1_fusion.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 source=$2
urdf=$source/../shared/data/robots/g1/g1_29dof_rev_1_0.urdf  # as config/robots/g1/robot.yaml names it
if [ ! -f "$urdf" ]; then echo "g1 fusion skipped: the G1 URDF $urdf is not present (../shared/data)"; exit 0; fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
apps=$build/apps
"$apps/hmcl-sim/hmcl-sim" --quiet --world "$source/config/worlds/office.yaml" --path "$source/config/paths/office_5m.yaml" \
  --seed 2 --config "$source/config/sim/g1.yaml" --out "$work/sim.lcmlog" --map-out "$work/office.bt"
"$apps/hmcl-odometry/hmcl-odometry" --config "$source/config/robots/g1/odometry.yaml" --log "$work/sim.lcmlog" \
  --out "$work/odo.lcmlog" 2>/dev/null
pose=$(python3 "$source/scripts/experiments/lcmlog_tool.py" first-pose "$work/odo.lcmlog")
for config in localization_lidar localization_depth localization_lidar_depth; do
  summary=$("$apps/hmcl-localize/hmcl-localize" --config "$source/config/robots/g1/$config.yaml" --map "$work/office.bt" \
    --log "$work/odo.lcmlog" --out "$work/$config.lcmlog" --initial-pose "$pose" --set filter.threads=1 2>&1 | tail -1)
  lidar=$(grep -o 'LIDAR_POINTS [0-9]*' <<<"$summary" | head -1 | cut -d' ' -f2 || true)
  depth=$(grep -o 'DEPTH_POINTS [0-9]*' <<<"$summary" | head -1 | cut -d' ' -f2 || true)
  scans=$(grep -o '[0-9]* scans (' <<<"$summary" | cut -d' ' -f1)
  "$apps/hmcl-eval/hmcl-eval" --log "$work/$config.lcmlog" --report "$work/$config" -q --no-plots \
    --append-csv "$work/$config.csv"
  xy_cm=$(python3 -c "import csv,sys; print(round(float(next(csv.DictReader(open(sys.argv[1])))['est_xy_mean']) * 100, 2))" \
    "$work/$config.csv")
  echo "$config: LIDAR_POINTS ${lidar:-0}, DEPTH_POINTS ${depth:-0}, scans $scans, xy mean $xy_cm cm"
  case $config in
    localization_lidar) expected=${lidar:-0} ;;
    localization_depth) expected=${depth:-0} ;;
    *) expected=$(( ${lidar:-0} + ${depth:-0} )); [ "${lidar:-0}" -gt 0 ] && [ "${depth:-0}" -gt 0 ] ||
         { echo "FAIL: the fused filter must read both clouds"; exit 1; } ;;
  esac
  [ "$scans" = "$expected" ] || { echo "FAIL: $config scored $scans clouds, expected $expected"; exit 1; }
  python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) < 5.0 else 1)" "$xy_cm" ||
    { echo "FAIL: $config xy mean $xy_cm cm (>= 5 cm)"; exit 1; }
done
echo "g1 fusion OK"
