#!/bin/sh
# Test fixture: a short simulated office walk through hmcl-sim -> hmcl-odometry -> hmcl-localize
# --global (batch), i.e. a result log with every channel hmcl-view shows.
# Usage: make_sim_log.sh SIM ODOMETRY LOCALIZE SOURCE_DIR OUT_DIR
set -e
sim="$1" odometry="$2" localize="$3" src="$4" out="$5"
mkdir -p "$out"
"$sim" --quiet --world "$src/config/worlds/office.yaml" --path "$src/config/paths/office_5m.yaml" --seed 3 \
  --out "$out/sensors.lcmlog" --map-out "$out/map.bt"
"$odometry" --config "$src/config/robots/nao/odometry.yaml" --log "$out/sensors.lcmlog" --out "$out/odo.lcmlog" 2>"$out/odometry.stderr"
"$localize" --config "$src/config/localization/nao_laser.yaml" --map "$out/map.bt" --log "$out/odo.lcmlog" \
  --out "$out/result.lcmlog" --global 2>"$out/localize.stderr"
rm -f "$out/sensors.lcmlog" "$out/odo.lcmlog"
tail -1 "$out/localize.stderr"
