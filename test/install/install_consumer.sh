#!/usr/bin/env bash
# ctest: `cmake --install` into a scratch prefix, move the prefix (nothing may point back into the
# build or source tree), then build and run a tiny consumer project with find_package(hmcl), and
# run installed apps that need their configs (found relative to the binary).
#   install_consumer.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd) source=$(cd "$2" && pwd)
work=$(mktemp -d /tmp/hmcl_install_test.XXXXXX)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
mv "$work/prefix" "$work/moved"
p="$work/moved"
for f in bin/hmcl-sim bin/hmcl-localize bin/hmcl-odometry bin/hmcl-calibrate bin/hmcl-eval bin/hmcl-launch \
         lib/libhmcl_localization.a include/hmcl/localization/localizer.hpp include/hmcl/pose_cov_t.hpp \
         share/hmcl/config/sim/default.yaml lib/cmake/hmcl/hmclConfig.cmake; do
  [ -e "$p/$f" ] || { echo "not installed: $f"; exit 1; }
done
if grep -rl --binary-files=text "$source/config" "$p/bin" "$p/lib/cmake"; then
  echo "installed files name the source tree's config folder"; exit 1
fi

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# The consumer is compiled and linked as the installed libraries were: the static libraries of a
# sanitizer build (scripts/sanitize.sh) need the sanitizer runtimes at link time.
cached() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt"; }
build_type=$(cached CMAKE_BUILD_TYPE)
build_type=${build_type:-Release}
cmake -S "$source/test/install/consumer" -B "$work/consumer" -G Ninja -DCMAKE_BUILD_TYPE="$build_type" \
  "-DCMAKE_CXX_FLAGS=$(cached CMAKE_CXX_FLAGS)" "-DCMAKE_CXX_FLAGS_${build_type^^}=$(cached "CMAKE_CXX_FLAGS_${build_type^^}")" \
  "-DCMAKE_EXE_LINKER_FLAGS=$(cached CMAKE_EXE_LINKER_FLAGS)" \
  -DCMAKE_PREFIX_PATH="$p" "${launcher[@]}" >"$work/configure.log" 2>&1 || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/consumer" >"$work/build.log" 2>&1 || { tail -40 "$work/build.log"; exit 1; }
"$work/consumer/consumer"

# The default sim config comes from the moved prefix's share/hmcl; a world from there too.
cd "$work"
"$p/bin/hmcl-sim" --world "$p/share/hmcl/config/worlds/office.yaml" --render office_top
[ -s office_top.gp ] || { echo "hmcl-sim wrote no render"; exit 1; }
if [ -x "$p/bin/hmcl-lcm-spy" ]; then
  jar=$(sed -n 's/^jars="\$here\/\([^:]*\):.*/\1/p' "$p/bin/hmcl-lcm-spy")
  [ -f "$p/bin/$jar" ] || { echo "hmcl-lcm-spy: no jar at bin/$jar"; exit 1; }
  echo "hmcl-lcm-spy: jar bin/$jar"
fi
echo "installed tree OK"
