#!/usr/bin/env bash
# Builds everything and runs the whole test suite (pure tests and headless GL tests on
# whatever EGL driver is present: Mesa llvmpipe on machines without a GPU; the interop tests
# against the real peers that scripts/peers.sh builds, skipped with a reason without them).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
build=${BUILD_DIR:-build}
"$build/app/panoview" info
status=0
ctest --test-dir "$build" -j "$(nproc)" --output-on-failure --timeout 300 || status=$?
# Skipped tests say why (a missing peer and how to supply it): shown here, not only in the log.
log="$build/Testing/Temporary/LastTest.log"
if [ -f "$log" ] && grep -q "^SKIPPED:" "$log"; then
  echo "Skipped, and why:"
  grep "^SKIPPED:" "$log" | sort | uniq -c | sed 's/^/  /'
fi
exit "$status"
