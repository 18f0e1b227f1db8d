#!/usr/bin/env bash
# validate and run agree on every ranged field of the capture and render schemas, just inside
# and just outside each bound (see hostile_ranges.py). Skips when python3 has no yaml module.
set -euo pipefail
: "${RELIGHT_BIN:?}" "${RELIGHT_SOURCE_DIR:?}"
py=/usr/bin/python3
if ! "$py" -c 'import yaml' 2>/dev/null; then
  echo "SKIP: $py has no yaml module (install python3-yaml)"
  exit 0
fi
exec "$py" "$RELIGHT_SOURCE_DIR/tests/e2e/hostile_ranges.py" "$RELIGHT_BIN" "$RELIGHT_SOURCE_DIR"
