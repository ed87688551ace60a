#!/usr/bin/env bash
# Filters a Ninja build's output (stdin): every line goes to the log file $1, and a progress line
# "PREFIX built n of N steps (m min ss s)" is printed for the first step and each further tenth,
# from Ninja's [n/N] prefixes, so a long build is never silent. Used by scripts/demo.sh.
#   cmake --build build | bash scripts/build_progress.sh LOG [PREFIX]
set -uo pipefail
log=$1 prefix=${2:-build:}
start=$(date +%s)
last=-1
while IFS= read -r line; do
  printf '%s\n' "$line" >>"$log"
  [[ $line =~ ^\[([0-9]+)/([0-9]+)\] ]] || continue
  n=${BASH_REMATCH[1]} total=${BASH_REMATCH[2]}
  tenth=$(( 10 * n / total ))
  if [ "$n" -eq 1 ] || [ "$tenth" -gt "$last" ]; then
    last=$tenth
    s=$(( $(date +%s) - start ))
    printf '%s built %d of %d steps (%d min %02d s)\n' "$prefix" "$n" "$total" $((s / 60)) $((s % 60))
  fi
done
