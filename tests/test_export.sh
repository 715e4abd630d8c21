#!/bin/bash
# quadtether export from the command line: a real export, its expressions evaluated by Python
# against an independent transcription of PHYSICS.md when /usr/bin/python3 is there, and bad
# input (refused wiring, unknown box key, a > b, unwritable --out): one line, exit 2, nothing
# written.
set -u
qt=${1:?usage: test_export.sh QUADTETHER SRC}
src=${2:?}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
cd "$src" || exit 1

# a bad command: exit 2, one line on stderr, and the folder not made
refuse() {
    local what=$1
    shift
    "$qt" export "$@" >"$tmp/out" 2>"$tmp/err"
    local rc=$?
    local lines
    lines=$(wc -l <"$tmp/err")
    if [ $rc -ne 2 ] || [ "$lines" -ne 1 ] || [ -e "$tmp/bad" ]; then
        echo "FAIL $what: exit $rc, $lines lines, folder $( [ -e "$tmp/bad" ] && echo made || echo absent)"
        cat "$tmp/err"
        fail=1
    else
        echo "ok   $what: $(cat "$tmp/err")"
    fi
}

relu=(--format arch --scenario controllers/relu_act.yaml)
refuse "network over the cascade" --format arch --scenario controllers/pd_outer_unsafe.yaml \
    --out "$tmp/bad"
refuse "the cascade alone" --format arch --out "$tmp/bad"
refuse "u_l from the l loop" --format arch --scenario controllers/bc_delivery.yaml --out "$tmp/bad"
refuse "unknown box key" "${relu[@]}" --out "$tmp/bad" --box 'model.m_p=[0.4,0.6]'
refuse "a > b" "${relu[@]}" --out "$tmp/bad" --box 'initial.phi=[0.1,-0.1]'
refuse "unknown format" --format smt --out "$tmp/bad"
refuse "no --out" "${relu[@]}"
touch "$tmp/file"
refuse "unwritable --out" "${relu[@]}" --out "$tmp/file/sub"
mkdir "$tmp/ro" && chmod 555 "$tmp/ro"
if [ "$(id -u)" != 0 ]; then
    refuse "read-only --out" "${relu[@]}" --out "$tmp/ro"
fi

# a real export
out="$tmp/arch"
if ! "$qt" export "${relu[@]}" --out "$out" --box 'initial.phi=[-0.1,0.1]' \
    --box 'initial.xdot_q=[-0.3,0.3]' --horizon 5 >"$tmp/out" 2>"$tmp/err"; then
    echo "FAIL export"; cat "$tmp/err"; exit 1
fi
for f in README.txt specification.txt dynamics.c dynamics.m tension.m observe.m dynamics.txt \
    relu_act.onnx relu_act.nnet; do
    [ -s "$out/$f" ] || { echo "FAIL $f missing"; fail=1; }
done
cmp -s "$out/relu_act.onnx" controllers/relu_act.onnx || { echo "FAIL onnx bytes differ"; fail=1; }
sha=$(sha256sum controllers/relu_act.onnx | cut -d' ' -f1)
grep -q "$sha" "$out/specification.txt" || { echo "FAIL sha256 not in the specification"; fail=1; }
grep -q '^x8 = \[-0.1, 0.1\]' "$out/specification.txt" || { echo "FAIL box"; fail=1; }
grep -q '^control period = 0.05 s' "$out/specification.txt" || { echo "FAIL period"; fail=1; }
grep -q '^t = 5 seconds' "$out/specification.txt" || { echo "FAIL horizon"; fail=1; }
ls "$out" | grep -q '^\.' && { echo "FAIL temporary files left"; fail=1; }
# a tanh network: no .nnet, and the README says why
"$qt" export --format arch --scenario controllers/mlp_bench.yaml --out "$tmp/tanh" >/dev/null ||
    { echo "FAIL tanh export"; fail=1; }
[ -e "$tmp/tanh/mlp_bench.nnet" ] && { echo "FAIL .nnet of a tanh network"; fail=1; }
grep -q "no .nnet" "$tmp/tanh/README.txt" || { echo "FAIL README of the tanh export"; fail=1; }

if [ -x /usr/bin/python3 ]; then
    /usr/bin/python3 "$src/tests/export_check.py" "$out/dynamics.txt" || fail=1
else
    echo "skip: no /usr/bin/python3 for the independent check"
fi
[ $fail -eq 0 ] && echo "all export checks passed"
exit $fail
