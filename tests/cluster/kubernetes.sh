#!/usr/bin/env bash
# The manifests of `edwards emit kubernetes` against the Kubernetes API schema, offline: a
# validator built from two npm packages generated from the Kubernetes OpenAPI specification
# (tests/cluster/kubernetes/validate.mjs; scripts/setup installs them with npm ci). Every object
# must match its schema (types, enums, required fields, quantities) and have no field the API
# does not define. A broken manifest must fail it, naming the field. What this cannot show
# (no cluster here): that a real API server admits the Job and its controller runs the pods.
# Args: BIN_DIR SOURCE_DIR. Exit 77 (skipped) without node or without the npm packages.
set -euo pipefail
bin=$1
src=$2
validator=$src/tests/cluster/kubernetes/validate.mjs
command -v node > /dev/null || { echo "SKIP: no node (scripts/setup installs it)"; exit 77; }
[ -d "$src/tests/cluster/kubernetes/node_modules/kubernetes-models" ] ||
  { echo "SKIP: the validator's npm packages are not installed (scripts/setup runs npm ci)"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
e() { "$bin/edwards" "$@"; }

/usr/bin/python3 - "$src/scenes/small/negative-g.json" << 'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["name"] = "Kube Test"
json.dump({"base": s, "sweep": {"protocol.pulse_accel": [12, 15, 18]}}, open("sweep.json", "w"))
PY

# The default manifest, and one with every option.
e emit kubernetes sweep.json --dir k1 --image registry.example.org/edwards:0.1 > /dev/null ||
  fail "emit kubernetes"
e emit kubernetes sweep.json --dir k2 --image registry.example.org/edwards:0.1 --parallelism 2 \
  --storage-claim edwards-runs --backoff-limit-per-index 1 --backoff-limit 4 --edwards /usr/bin/edwards \
  > /dev/null || fail "emit kubernetes with options"
grep -qx '  backoffLimit: 4' k2/edwards-indexed-job.yaml || fail "no backoffLimit: $(cat k2/edwards-indexed-job.yaml)"
grep -qx '  backoffLimitPerIndex: 1' k2/edwards-indexed-job.yaml || fail "no backoffLimitPerIndex 1"
for m in k1 k2; do
  node "$validator" "$m/edwards-indexed-job.yaml" > "$m.out" 2>&1 || fail "$m: $(cat "$m.out")"
  [ "$(grep -c ': valid$' "$m.out")" -eq 2 ] || fail "$m: $(cat "$m.out")"
  cat "$m.out"
done

# The validator fails a manifest that the API server would refuse, and names the field.
expect_invalid() {  # SED_EXPRESSION PATTERN
  sed -e "$1" k1/edwards-indexed-job.yaml > bad.yaml
  ! cmp -s bad.yaml k1/edwards-indexed-job.yaml || fail "'$1' changed nothing"
  local rc=0
  node "$validator" bad.yaml > bad.out 2>&1 || rc=$?
  [ $rc -eq 1 ] || fail "'$1': exit $rc: $(cat bad.out)"
  grep -q -- "$2" bad.out || fail "'$1': no '$2' in: $(cat bad.out)"
}
expect_invalid 's/backoffLimitPerIndex:/backoffLimitPerIndx:/' 'spec.backoffLimitPerIndx: unknown field'
expect_invalid 's/completionMode: Indexed/completionMode: Indexd/' 'completionMode must be equal to one of'
expect_invalid 's/operator: In/operator: Inside/' 'operator must be equal to one of'
expect_invalid 's/cpu: "1"/cpu: "one"/' 'cpu must match format "quantity"'
expect_invalid 's/completions: 3/completions: "3"/' 'completions must be integer'
expect_invalid 's/mountPath: \/data/mountPth: \/data/' 'volumeMounts\[1\].mountPth: unknown field'
echo "kubernetes: ok"
