"""Schema agreement: the C++ validator and a real JSON Schema validator (python3-jsonschema,
Draft 2020-12) must agree on valid versus invalid for every manifest in captures/, pipelines/
and the corpus tests/manifests/. Manifests whose second line is '# semantic-only' are broken
only in meaning (a missing file, a duplicate id, ...): the schema must accept them and the C++
validator must reject them. Also checks that every property in both schemas has a title and a
description (outside constraint subschemas such as if/contains), and that every manifest
(files under a data/ folder are inputs, not manifests) starts with a yaml-language-server $schema line that
points at the right schema.

Usage: schema_agreement.py RELIGHT_BIN SOURCE_DIR. Exit 0 pass, 1 fail, 77 skip."""
import json
import os
import re
import subprocess
import sys

try:
    import jsonschema
    import yaml
except ImportError as e:  # pragma: no cover
    print(f"SKIP: /usr/bin/python3 lacks {e.name} (apt install python3-jsonschema python3-yaml)")
    sys.exit(77)

binary, source = sys.argv[1], sys.argv[2]
schemas = {}
for kind in ("capture", "pipeline"):
    with open(os.path.join(source, "schemas", f"{kind}.schema.json")) as f:
        schemas[kind] = json.load(f)
    jsonschema.Draft202012Validator.check_schema(schemas[kind])

failures = []


def check_annotations(node, where):
    """Every entry of every 'properties' has a title and a description."""
    if isinstance(node, dict):
        for key, sub in node.get("properties", {}).items():
            for word in ("title", "description"):
                if not isinstance(sub, dict) or not sub.get(word):
                    failures.append(f"{where}: property '{key}' has no {word}")
        for key, sub in node.items():
            # Constraint subschemas (if/contains/not/...) restate documented properties.
            if key in ("if", "then", "else", "contains", "not", "allOf", "anyOf", "oneOf"):
                continue
            check_annotations(sub, f"{where}/{key}")
    elif isinstance(node, list):
        for i, sub in enumerate(node):
            check_annotations(sub, f"{where}/{i}")


for kind, schema in schemas.items():
    check_annotations(schema, f"{kind}.schema.json")


class Loader(yaml.SafeLoader):
    """PyYAML's loader with numbers as YAML 1.2's core schema reads them (what the editors'
    YAML language server and the C++ validator read: 1e-3 and 0x1F are numbers, 1_000 and 0b1
    are strings), and .nan/.inf as strings: JSON (the data model of JSON Schema) has no
    non-finite numbers, and the C++ side converts them the same way
    (manifest::detail::json_from_yaml). Booleans and null stay YAML 1.1's, as in the C++."""


Loader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if tag not in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float")]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_INT12 = re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$")
_FLOAT12 = re.compile(r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
                      r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$")
Loader.add_implicit_resolver("tag:yaml.org,2002:int", _INT12, list("-+0123456789"))
Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT12, list("-+0123456789."))


def _int12(loader, node):
    t = node.value
    if t.startswith("0o"):
        return int(t[2:], 8)
    if t.startswith("0x"):
        return int(t[2:], 16)
    return int(t, 10)


def _float_or_text(loader, node):
    try:
        value = float(node.value)
    except ValueError:
        return node.value
    return value if value == value and abs(value) != float("inf") else node.value


Loader.add_constructor("tag:yaml.org,2002:int", _int12)
Loader.add_constructor("tag:yaml.org,2002:float", _float_or_text)


def schema_verdict(path):
    """(kind, errors) by the JSON Schema validator; kind None when neither top-level key."""
    try:
        with open(path) as f:
            data = yaml.load(f, Loader=Loader)
    except yaml.YAMLError as e:
        return None, [f"YAML: {e}"]
    if not isinstance(data, dict) or ("capture" in data) == ("pipeline" in data):
        return None, ["neither (or both) of capture: / pipeline:"]
    kind = "capture" if "capture" in data else "pipeline"
    v = jsonschema.Draft202012Validator(schemas[kind])
    return kind, [f"{'/'.join(map(str, e.absolute_path))}: {e.message}" for e in v.iter_errors(data)]


manifests = []
for top in ("captures", "pipelines", os.path.join("tests", "manifests")):
    for root, dirs, files in os.walk(os.path.join(source, top)):
        dirs[:] = [d for d in dirs if d != "data"]  # files manifests refer to, not manifests
        manifests += [os.path.join(root, n) for n in files if n.endswith((".yaml", ".yml"))]
manifests.sort()
if len(manifests) < 30:
    failures.append(f"only {len(manifests)} manifests found under {source}")

counts = {"agree_valid": 0, "agree_invalid": 0, "semantic_only": 0, "no_data": 0}
for path in manifests:
    rel = os.path.relpath(path, source)
    with open(path, errors="replace") as f:
        lines = f.read().split("\n")
    semantic = len(lines) > 1 and lines[1].startswith("# semantic-only")
    kind, errors = schema_verdict(path)
    # The $schema line (first line) names the schema of the manifest's kind, relative to it.
    first = lines[0]
    prefix = "# yaml-language-server: $schema="
    if not first.startswith(prefix):
        failures.append(f"{rel}: first line is not '{prefix}...'")
    elif kind is not None:
        target = os.path.normpath(os.path.join(os.path.dirname(path), first[len(prefix):]))
        want = os.path.join(source, "schemas", f"{kind}.schema.json")
        if target != os.path.normpath(want):
            failures.append(f"{rel}: $schema points at {first[len(prefix):]}, not the {kind} schema")
    run = subprocess.run([binary, "validate", path], capture_output=True, text=True)
    cxx_valid = run.returncode == 0
    if run.returncode not in (0, 1):
        failures.append(f"{rel}: validate exited {run.returncode}: {run.stderr.strip()}")
        continue
    schema_valid = not errors
    # A bundled manifest of real data kept outside the repo (../shared on the project's machines,
    # absent on a user's fresh clone): the C++ validator refuses it only for its missing files.
    err_lines = run.stderr.strip().splitlines()
    missing = [m.group(1) for m in (re.search(r"file not found(?: or unreadable)?: (.*)$", l)
                                    for l in err_lines) if m]
    if (schema_valid and not cxx_valid and missing and len(missing) == len(err_lines) and
            all(not os.path.realpath(f).startswith(os.path.realpath(source) + os.sep)
                for f in missing)):
        counts["no_data"] += 1
        print(f"SKIP: {rel}: its data is not on this machine ({missing[0]} not found)")
        continue
    if semantic:
        counts["semantic_only"] += 1
        if not schema_valid:
            failures.append(f"{rel}: marked semantic-only but the schema rejects it: {errors[0]}")
        if cxx_valid:
            failures.append(f"{rel}: marked semantic-only but the C++ validator accepts it")
    elif schema_valid != cxx_valid:
        failures.append(
            f"{rel}: schema says {'valid' if schema_valid else 'invalid'}"
            f"{'' if schema_valid else ' (' + errors[0] + ')'}, C++ says "
            f"{'valid' if cxx_valid else 'invalid'}{'' if cxx_valid else ' (' + run.stderr.strip().splitlines()[0] + ')'}")
    else:
        counts["agree_valid" if cxx_valid else "agree_invalid"] += 1

print(f"{len(manifests)} manifests: {counts['agree_valid']} valid and {counts['agree_invalid']} "
      f"invalid by both validators, {counts['semantic_only']} semantic-only, "
      f"{counts['no_data']} skipped (data not here)")
for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
