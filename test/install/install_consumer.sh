#!/usr/bin/env bash
# ctest: `cmake --install` into a scratch prefix, move the prefix (nothing may point back into the
# build or source tree), then build and run a tiny consumer project with find_package(hmcl), and
# run installed apps that need their configs (found relative to the binary), hmcl-view included
# (with the build's viewer venv; without one only its "venv missing" message is checked).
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
         share/hmcl/config/sim/default.yaml lib/cmake/hmcl/hmclConfig.cmake \
         bin/hmcl-view bin/hmcl-map-export share/hmcl/python/hmcl_view/__main__.py share/hmcl/python/hmcl/pose_cov_t.py \
         share/hmcl/python/requirements.txt; do
  [ -e "$p/$f" ] || { echo "not installed: $f"; exit 1; }
done
if grep -rl --binary-files=text "$source/config" "$p/bin" "$p/lib/cmake"; then
  echo "installed files name the source tree's config folder"; exit 1
fi
# No installed text file (launchers, Python, CMake package, configs, headers) names the source or
# build tree (both under $source, or the build's own path).
if grep -rIlF -e "$source" -e "$build" "$p"; then
  echo "installed text files name the source or build tree"; exit 1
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

# hmcl-view: without a venv it names what is missing and how to make it (exit 3) ...
set +e
missing=$(HMCL_VENV="$work/no-venv" "$p/bin/hmcl-view" --help 2>&1); status=$?
set -e
case "$missing" in
  *"viewer venv $work/no-venv is missing"*"no $work/no-venv/bin/python"*"pip install -r $p/share/hmcl/python/requirements.txt"*) ;;
  *) echo "hmcl-view without a venv (exit $status): $missing"; exit 1 ;;
esac
[ "$status" -eq 3 ] || { echo "hmcl-view without a venv: exit $status, expected 3"; exit 1; }
echo "hmcl-view: without a venv: exit 3, names the venv and the installed requirements.txt"
# ... and with one it runs from the moved prefix: its default config, its hmcl-map-export and the
# installed LCM types (a short recording of a sim log, written to an .rrd).
venv=$(cached HMCL_VIEW_VENV)
if [ -x "$venv/bin/python" ] && "$venv/bin/python" -c 'import rerun, lcm, scipy, yaml' 2>/dev/null; then
  help=$(HMCL_VENV="$venv" "$p/bin/hmcl-view" --help)
  [[ "$(tr -d ' \n' <<<"$help")" == *"(default:$p/share/hmcl/config/localization/nao_laser.yaml)"* ]] ||
    { echo "hmcl-view --help: default config not in the moved prefix: $help"; exit 1; }
  "$p/bin/hmcl-sim" --world "$p/share/hmcl/config/worlds/office.yaml" --path "$p/share/hmcl/config/paths/office_5m.yaml" \
    --out walk.lcmlog --map-out office.bt --quiet >/dev/null
  HMCL_VENV="$venv" "$p/bin/hmcl-view" --log walk.lcmlog --map office.bt --until 2 --save walk.rrd 2>view.log ||
    { cat view.log; echo "installed hmcl-view failed"; exit 1; }
  grep -q "^hmcl-view: map [1-9][0-9]* occupied cells" view.log && grep -q "SCAN [1-9]" view.log && [ -s walk.rrd ] ||
    { cat view.log; echo "installed hmcl-view showed no map or scans"; exit 1; }
  echo "hmcl-view: runs from the moved prefix ($(grep -o 'map [0-9]* occupied cells' view.log), $(wc -c <walk.rrd) bytes of .rrd)"
else
  echo "hmcl-view: SKIP the run with a venv: no usable viewer venv at '$venv' (HMCL_VIEW_VENV; scripts/install_deps.sh makes it)"
fi
echo "installed tree OK"
