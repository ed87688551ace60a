#!/usr/bin/env bash
# Builds hmcl's libFuzzer harnesses (test/fuzz, clang-14, ASan + UBSan, libraries instrumented too)
# into ./build-fuzz and runs each for a while, niced, starting from the committed seed corpus.
#   scripts/fuzz.sh [--seconds N] [--timeout S] [HARNESS ...]   default: 60 s each, every harness;
#       S: libFuzzer's limit for one input (default 300 s; a map_bt input whose pruned octree
#       expands to many cells took 375 s under ASan beside three other fuzzers, 5 s in Release)
#   scripts/fuzz.sh --make-seeds [OUT_DIR]           rewrite the seed corpus (default test/fuzz),
#       from a short office walk: hmcl-sim -> hmcl-odometry -> hmcl-localize in the Release build/
# Per harness: working corpus build-fuzz/corpus/NAME (seeded from test/fuzz/corpus/NAME), crash
# inputs in build-fuzz/artifacts/NAME/, log build-fuzz/logs/NAME.log, and one summary line with
# executions, coverage (cov, ft) and wall time. Exit status 1 if any harness found a crash.
# A crash input belongs in test/fuzz/crashers/NAME/ once fixed (test_fuzz_replay replays it).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=60
timeout=300
names=()
make_seeds=""
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --timeout) timeout="$2"; shift 2 ;;
    --make-seeds) make_seeds=test/fuzz; [ $# -lt 2 ] || [[ "$2" == -* ]] || { make_seeds="$2"; shift; }; shift ;;
    -h|--help) sed -n 2,13p "$0"; exit 0 ;;
    *) names+=("$1"); shift ;;
  esac
done
bash scripts/install_deps.sh
if [ -n "$make_seeds" ]; then
  # The seeds are ordinary messages, maps and configs: the Release build makes them (no clang needed).
  [ -f build/CMakeCache.txt ] || cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
  cmake --build build -j"${HMCL_JOBS:-2}" --target hmcl-sim hmcl-odometry hmcl-localize hmcl_fuzz_make_seeds
  work=$(mktemp -d) bin=build/apps
  trap 'rm -rf "$work"' EXIT
  echo "fuzz: simulating a 5 m office walk (laser and depth)" >&2
  "$bin/hmcl-sim/hmcl-sim" --world config/worlds/office.yaml --path config/paths/office_random_5m.yaml --seed 1 \
    --out "$work/sim.lcmlog" --map-out "$work/office.bt" --quiet
  "$bin/hmcl-odometry/hmcl-odometry" --config config/robots/nao/odometry.yaml --log "$work/sim.lcmlog" \
    --out "$work/odo.lcmlog" 2>/dev/null
  pose=$(build/test/fuzz/hmcl_fuzz_make_seeds --initial-pose "$work/sim.lcmlog")
  "$bin/hmcl-localize/hmcl-localize" --config config/localization/nao_laser_depth.yaml --map "$work/office.bt" \
    --log "$work/odo.lcmlog" --out "$work/result.lcmlog" --initial-pose "$pose" 2>/dev/null
  build/test/fuzz/hmcl_fuzz_make_seeds "$work/result.lcmlog" "$work/office.bt" "$make_seeds"
  exit 0
fi
build="${HMCL_FUZZ_BUILD_DIR:-build-fuzz}"
flags="-O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
if [ ! -f "$build/CMakeCache.txt" ]; then
  launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
    -DHMCL_BUILD_TESTS=OFF -DHMCL_BUILD_BENCHMARKS=OFF -DHMCL_BUILD_FUZZERS=ON "${launcher[@]}"
fi
nice -n 10 cmake --build "$build" -j"${HMCL_JOBS:-2}" --target hmcl_fuzzers
[ ${#names[@]} -gt 0 ] || mapfile -t names < test/fuzz/harnesses.txt
# LeakSanitizer off: a harness rebuilds its modules per input and third-party loaders keep caches.
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"
mkdir -p "$build/logs"
status=0
printf '%-20s %10s %7s %7s %7s %s\n' harness executions cov ft wall_s result
for name in "${names[@]}"; do
  corpus="$build/corpus/$name" artifacts="$build/artifacts/$name"
  mkdir -p "$corpus" "$artifacts"
  cp -n test/fuzz/corpus/"$name"/* "$corpus"/ 2>/dev/null || true
  start=$(date +%s)
  result=ok
  nice -n 19 "$build/test/fuzz/fuzz_$name" "$corpus" -max_total_time="$seconds" -rss_limit_mb=2048 \
    -malloc_limit_mb=1024 -timeout="$timeout" -print_final_stats=1 -artifact_prefix="$artifacts/" \
    > "$build/logs/$name.log" 2>&1 || { result="CRASH (see $build/logs/$name.log, $artifacts/)"; status=1; }
  wall=$(( $(date +%s) - start ))
  execs=$(sed -n "s/^stat::number_of_executed_units: *//p" "$build/logs/$name.log" | tail -1 || true)
  last=$(grep -E '^#[0-9]+' "$build/logs/$name.log" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  printf '%-20s %10s %7s %7s %7s %s\n' "$name" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$wall" "$result"
done
exit $status
