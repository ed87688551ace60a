#!/usr/bin/env bash
# One localization run of scripts/experiments.sh: hmcl-localize (batch) on a prepared input log,
# then hmcl-eval appends the run's summary row to $EXP_DIR/runs.csv. The result log is deleted
# afterwards (85 MB with depth) unless the label is listed in $EXP_DIR/keep_labels.txt for this run
# id. Failures are recorded in $EXP_DIR/failures.txt; the exit status stays 0 so the other runs go on.
#   run_one.sh LABEL CONFIG INPUT_LOG INIT(global | x,y,z,roll,pitch,yaw) MAP RUN_ID [FILTER_SEED]
# FILTER_SEED replaces the config's filter.seed: runs on different walks with one seed share their
# random draws and are not independent trials.
set -uo pipefail
label=$1 config=$2 input=$3 init=$4 map=$5 run_id=$6 seed=${7:-}
work="$EXP_DIR/localize/${label//[:\/]/_}/$run_id"
mkdir -p "$work"
if [ "$init" = global ]; then start=(--global); else start=(--initial-pose "$init"); fi
[ -z "$seed" ] || start+=(--set "filter.seed=$seed")

status=ok
if ! "$EXP_BIN/hmcl-localize/hmcl-localize" --config "$config" --map "$map" --log "$input" \
    --out "$work/result.lcmlog" "${start[@]}" >"$work/localize.stdout" 2>"$work/localize.stderr"; then
  status="hmcl-localize failed (see $work/localize.stderr)"
elif ! "$EXP_BIN/hmcl-eval/hmcl-eval" --log "$work/result.lcmlog" --report "$work/report" -q --no-plots \
    --label "$label" --append-csv "$EXP_DIR/runs.csv" >"$work/eval.stdout" 2>"$work/eval.stderr"; then
  status="hmcl-eval failed (see $work/eval.stderr)"
fi
grep -qx "$label $run_id" "$EXP_DIR/keep_labels.txt" 2>/dev/null || rm -f "$work/result.lcmlog"

done_count=$({
  flock 9
  echo "$label $run_id $status" >>"$EXP_DIR/done.txt"
  [ "$status" = ok ] || echo "$label $run_id: $status" >>"$EXP_DIR/failures.txt"
  wc -l <"$EXP_DIR/done.txt"
} 9>"$EXP_DIR/.lock")
summary=$(awk '/^ *xy \[cm\]/{print "xy " $3 " ± " $5 " cm"} /converged|not converged/{sub(/^ +/, ""); print}' \
  "$work/report/summary.txt" 2>/dev/null | head -2 | paste -sd ';' -)
printf 'experiments: [%3d/%d] %-45s %s  %s\n' "$done_count" "$EXP_TOTAL" "$label" "$run_id" \
  "$([ "$status" = ok ] && echo "$summary" || echo "FAILED: $status")" >&2
