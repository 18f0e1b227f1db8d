# Shared setup of the tests/e2e/cycles_*.sh tests (sourced): the environment, a scratch folder,
# a failure helper, and bench_accuracy, which scores a tiny Blender Cycles scene.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v blender > /dev/null || fail "blender is not installed (scripts/setup installs it)"

# bench_accuracy MODE SCENE METHOD...: `bench accuracy` of MODE on scene description SCENE
# (rendered into $tmp/cache) for the METHODs; every number lands in $tmp/a.json.
bench_accuracy() {
  local mode="$1" scene="$2"
  shift 2
  "$bin" bench accuracy --modes "$mode" "--${mode//_/-}-scene" "$scene" --methods "$@" \
    --cache "$tmp/cache" --work "$tmp/work" --csv "$tmp/a.csv" --json "$tmp/a.json" \
    > "$tmp/log.txt" 2>&1 || { cat "$tmp/log.txt"; fail "bench accuracy $mode"; }
}
