#!/usr/bin/env bash
# Builds the whole project (libraries, apps, tests) with AddressSanitizer + UndefinedBehaviorSanitizer
# into ./build-asan and runs the full ctest suite there. Any sanitizer report fails the test it
# happens in (UBSan does not recover; ASan aborts). Usage: scripts/sanitize.sh [ctest args...]
# Env: HMCL_JOBS (default 2), HMCL_ASAN_BUILD_DIR (default build-asan).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
jobs="${HMCL_JOBS:-2}"
build="${HMCL_ASAN_BUILD_DIR:-build-asan}"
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
    -DHMCL_BUILD_BENCHMARKS=OFF "${launcher[@]}"
fi
cmake --build "$build" -j"$jobs"
supp="$PWD/scripts/sanitizers"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 1800 "$@"
echo "scripts/sanitize.sh: ASan+UBSan build + full ctest took $(( $(date +%s) - start )) s"
