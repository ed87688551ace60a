#!/usr/bin/env bash
# Builds the whole project (libraries, apps, tests) with AddressSanitizer + UndefinedBehaviorSanitizer
# into ./build-asan and runs the full ctest suite there. Any sanitizer report fails the test it
# happens in (UBSan does not recover; ASan aborts).
#   scripts/sanitize.sh [--ci] [ctest args...]
#     --ci   CI's sanitizer step: only the test binaries of the code that reads untrusted bytes, and
#            what they need, into ./build-asan-ci (docs/reliability.md says what that covers):
#            test_core (bus decoding, LCM log reader, YAML config loader with includes, stream
#            clocks), test_map (map loaders .bt/.pcd/.ply), test_fuzz_replay (every fuzz harness over
#            its seed corpus and crashers: each message type decoded and handled by the modules),
#            test_resume_state and test_odometry_restart (hmcl-localize's restart inputs).
# Env: HMCL_JOBS (default 2), HMCL_ASAN_BUILD_DIR (default build-asan, or build-asan-ci with --ci).
set -euo pipefail
cd "$(dirname "$0")/.."
ci_targets=()
if [ "${1:-}" = --ci ]; then
  shift
  ci_targets=(test_core test_map test_fuzz_replay test_resume_state test_odometry_restart)
fi
bash scripts/install_deps.sh
jobs="${HMCL_JOBS:-2}"
build="${HMCL_ASAN_BUILD_DIR:-build-asan${ci_targets:+-ci}}"
start=$(date +%s)
flags="-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
if [ ! -f "$build/CMakeCache.txt" ]; then
  # Benchmarks are timing tools, not tests; they are not built here.
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
    -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
    -DHMCL_BUILD_BENCHMARKS=OFF -DHMCL_TEST_TIMEOUT=1800 "${launcher[@]}"
elif ! grep -q '^HMCL_TEST_TIMEOUT:STRING=1800$' "$build/CMakeCache.txt"; then
  cmake -S . -B "$build" -DHMCL_TEST_TIMEOUT=1800  # a build dir made before the option existed
fi
select_tests=()
if [ ${#ci_targets[@]} -gt 0 ]; then
  cmake --build "$build" -j"$jobs" --target "${ci_targets[@]}"
  select_tests=(-L "^($(IFS='|'; echo "${ci_targets[*]}"))\$")
else
  cmake --build "$build" -j"$jobs"
fi
supp="$PWD/scripts/sanitizers"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 1800 "${select_tests[@]}" "$@"
echo "scripts/sanitize.sh${ci_targets:+ --ci}: ASan+UBSan build + ctest took $(( $(date +%s) - start )) s"
