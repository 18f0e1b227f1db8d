#!/usr/bin/env bash
# The JSON Schemas and the C++ validator agree on every manifest (see schema_agreement.py).
# Skips (exit 0 with a SKIP line) when /usr/bin/python3 has no jsonschema or yaml module.
set -euo pipefail
: "${RELIGHT_BIN:?}" "${RELIGHT_SOURCE_DIR:?}"
py=/usr/bin/python3
if ! "$py" -c 'import jsonschema, yaml' 2>/dev/null; then
  echo "SKIP: $py has no jsonschema/yaml module (install python3-jsonschema python3-yaml)"
  exit 0
fi
rc=0
"$py" "$RELIGHT_SOURCE_DIR/tests/e2e/schema_agreement.py" "$RELIGHT_BIN" "$RELIGHT_SOURCE_DIR" || rc=$?
if [ "$rc" -eq 77 ]; then exit 0; fi
exit "$rc"
