#!/usr/bin/env bash
# The one test command: installs what is missing, builds, runs every test with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j2 --timeout 900
# The sanitizer step: the untrusted-input tests built with ASan+UBSan (scripts/sanitize.sh --ci).
bash scripts/sanitize.sh --ci
echo "scripts/test.sh: install + build + tests took $(( $(date +%s) - start )) s"
