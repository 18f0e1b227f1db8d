# Shared setup of the executor e2e tests (sourced): the toy-stage driver, a scratch folder and
# the sample graphs. relight-testexec is built beside relight-pipeline (bin/).
set -euo pipefail
T=${RELIGHT_TESTEXEC:-$(dirname "${RELIGHT_BIN:?RELIGHT_BIN must name relight-pipeline}")/relight-testexec}
[ -x "$T" ] || { echo "relight-testexec not found at $T (build the relight-testexec target)"; exit 1; }
work=$(mktemp -d)
trap 'chmod -R u+w "$work" 2>/dev/null; rm -rf "$work"' EXIT
cd "$work"
die() { echo "FAIL: $*" >&2; exit 1; }

printf 'alpha\nbeta\ngamma\n' > a.txt
printf 'one\n' > b.txt
# Graph 1: 7 nodes, a folder output, two publications. $1 = text of node "c".
make_graph() {
  cat <<JSON
{"nodes": [
 {"id": "src", "kind": "concat", "inputs": {"in": ["a.txt", "b.txt"]}},
 {"id": "up", "kind": "upper", "inputs": {"in": ["@src:out.txt"]}},
 {"id": "len", "kind": "length", "inputs": {"in": ["@src:out.txt"]}},
 {"id": "lines", "kind": "split", "inputs": {"in": ["@up:out.txt"]}, "outputs": ["lines/"]},
 {"id": "c", "kind": "constant", "params": {"text": "$1"}},
 {"id": "all", "kind": "concat", "params": {"sep": "|"}, "inputs": {"a": ["@up:out.txt", "@len:out.txt", "@c:out.txt"]}},
 {"id": "slow", "kind": "sleep", "params": {"ms": ${2:-0}, "text": "z"}}
],
"publish": [{"node": "all", "output": "out.txt", "to": "all.txt"},
            {"node": "lines", "output": "lines/", "to": "frames/lines"}]}
JSON
}
# Published files of an output folder, without run.json (its timings differ between runs).
same_outputs() { diff -r -x run.json "$1" "$2" >/dev/null; }
