#!/usr/bin/env bash
# The one test command: installs what is missing, builds, runs every test with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j2 --timeout 900
echo "scripts/test.sh: install + build + tests took $(( $(date +%s) - start )) s"
