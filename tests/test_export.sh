#!/bin/bash
# quadtether export from the command line: a real export, its expressions evaluated by Python
# against an independent transcription of PHYSICS.md when /usr/bin/python3 is there, and bad
# input (refused wiring, unknown box key, a > b, unwritable --out): one line, exit 2, nothing
# written; the vnnlib folder of verify-net's property (the same network bytes, instances.csv).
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

# vnnlib: verify-net's property over the network's raw inputs and outputs
vn=(--format vnnlib --config controllers/relu_bench.yaml)
box=(--box 'e_x=[-0.5,0.5]' --box 'e_z=[-0.5,0.5]' --box 'theta=[-0.2,0.2]'
    --box 'xdot_q=[-0.5,0.5]' --box 'zdot_q=[-0.5,0.5]' --box 'thetadot=[-0.5,0.5]'
    --box 'e_l=[-0.2,0.2]' --box 'phi=[-0.2,0.2]' --box 'ldot=[-0.2,0.2]' --box 'phidot=[-0.5,0.5]')
refuse "vnnlib without a network" --format vnnlib --out "$tmp/bad" --box 'e_x=[0,1]' \
    --require 'T1 in [0,1]'
refuse "vnnlib signal not read" "${vn[@]}" --out "$tmp/bad" "${box[@]}" --box 'foo=[0,1]' \
    --require 'T1 in [0,8]'
refuse "vnnlib unknown output" "${vn[@]}" --out "$tmp/bad" "${box[@]}" --require 'T9 in [0,8]'
refuse "vnnlib with --horizon" "${vn[@]}" --out "$tmp/bad" "${box[@]}" --require 'T1 in [0,8]' \
    --horizon 5
refuse "arch with --require" "${relu[@]}" --out "$tmp/bad" --require 'T1 in [0,8]'
refuse "vnnlib bad --timeout" "${vn[@]}" --out "$tmp/bad" "${box[@]}" --require 'T1 in [0,8]' \
    --timeout -1
if ! "$qt" export "${vn[@]}" --out "$tmp/vnn" "${box[@]}" --require 'T1 in [0,8]' \
    --require 'T2 in [4.8,5]' --timeout 30 >"$tmp/out" 2>"$tmp/err"; then
    echo "FAIL vnnlib export"; cat "$tmp/err"; exit 1
fi
cmp -s "$tmp/vnn/relu_bench.onnx" controllers/relu_bench.onnx ||
    { echo "FAIL vnnlib: onnx bytes differ"; fail=1; }
[ "$(cat "$tmp/vnn/instances.csv")" = "relu_bench.onnx,property.vnnlib,30" ] ||
    { echo "FAIL instances.csv: $(cat "$tmp/vnn/instances.csv")"; fail=1; }
sha=$(sha256sum controllers/relu_bench.onnx | cut -d' ' -f1)
grep -q "SHA-256 $sha" "$tmp/vnn/property.vnnlib" || { echo "FAIL vnnlib: no SHA-256"; fail=1; }
[ "$(grep -c '^(declare-const X_' "$tmp/vnn/property.vnnlib")" = 10 ] &&
    [ "$(grep -c '^(declare-const Y_' "$tmp/vnn/property.vnnlib")" = 5 ] ||
    { echo "FAIL vnnlib: declarations"; fail=1; }
grep -q '(or' "$tmp/vnn/property.vnnlib" || { echo "FAIL vnnlib: no violation stated"; fail=1; }
ls -A "$tmp/vnn" | grep -q '^\.' && { echo "FAIL vnnlib: temporary files left"; fail=1; }

if [ -x /usr/bin/python3 ]; then
    /usr/bin/python3 "$src/tests/export_check.py" "$out/dynamics.txt" || fail=1
else
    echo "skip: no /usr/bin/python3 for the independent check"
fi
[ $fail -eq 0 ] && echo "all export checks passed"
exit $fail
