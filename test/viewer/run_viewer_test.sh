#!/bin/sh
# Runs a viewer test with the venv's Python; exits 77 (ctest: skipped) with the reason when the
# venv of scripts/install_deps.sh is missing or incomplete. Usage: run_viewer_test.sh VENV SCRIPT ARGS...
venv="$1"; shift
if ! [ -x "$venv/bin/python" ]; then
  echo "SKIP: no viewer venv at $venv (scripts/install_deps.sh makes it; it failed or was not run)"
  exit 77
fi
if ! missing=$("$venv/bin/python" -c 'import rerun, lcm, scipy, yaml, numpy, PIL' 2>&1); then
  echo "SKIP: the viewer venv $venv is incomplete: $missing"
  exit 77
fi
exec "$venv/bin/python" "$@"
