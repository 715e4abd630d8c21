#!/bin/bash
# verify-net end to end: verdicts, the JSON summary, the VNN-COMP line, and one-line errors
# with exit 2 for a bad property or an unsupported network.
#   test_verify_cli.sh QUADTETHER SOURCE_DIR
set -u
Q=$1
SRC=$2
CFG=$SRC/controllers/relu_bench.yaml
QT_TEST_NAME=verify
# shellcheck source=../cli_lib.sh
. "$SRC/tests/cli_lib.sh"

BOX=(--box e_x=[-0.05,0.05] --box e_z=[-0.05,0.05] --box theta=[-0.02,0.02]
     --box xdot_q=[-0.05,0.05] --box zdot_q=[-0.05,0.05] --box thetadot=[-0.05,0.05]
     --at e_l=0 --at phi=0 --at ldot=0 --at phidot=0)

t_verified() {
    status 0 "$Q" verify-net --config "$CFG" "${BOX[@]}" --require 'T1 in [0,9.81]' \
        --require 'T3 in [0, 9.81]' && has "verified" "$T/out" && has "certified" "$T/out" &&
        has "^vnncomp: holds [0-9.]*$" "$T/out"
}

t_json() {
    status 0 "$Q" verify-net --config "$CFG" "${BOX[@]}" --require 'T1 in [0,9.81]' \
        --summary json --jobs 2 || return 1
    python3 - "$T/out" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["verdict"] == "verified" and d["vnncomp"] == "holds", d
r = d["requirements"][0]
assert r["output"] == "T1" and r["require"] == [0, 9.81]
lo, hi = r["certified"]
slo, shi = r["sampled"]
assert 0 <= lo <= slo <= shi <= hi <= 9.81, r
assert d["inputs"]["e_l"] == [0, 0] and d["jobs"] == 2 and len(d["sha256"]) == 64
PY
}

# a requirement the hover thrust itself breaks: falsified, and the counterexample's inputs lie
# in the box and its command outside the requirement
t_falsified() {
    status 0 "$Q" verify-net --config "$CFG" "${BOX[@]}" --require 'T2 in [0,4.8]' \
        --summary json || return 1
    python3 - "$T/out" <<'PY' || return 1
import json, sys
d = json.load(open(sys.argv[1]))
assert d["verdict"] == "falsified" and d["vnncomp"] == "violated", d
c = d["counterexample"]
assert c["commands"]["T2"] > 4.8, c
box = d["inputs"]
for k, v in c["inputs"].items():
    assert box[k][0] <= v <= box[k][1], (k, v)
PY
    status 0 "$Q" verify-net --config "$CFG" "${BOX[@]}" --require 'T2 in [0,4.8]' &&
        has "counterexample: T2 = " "$T/out" && has "^vnncomp: violated" "$T/out"
}

t_unknown() {
    status 0 "$Q" verify-net --config "$CFG" --box e_x=[-1,1] --box e_z=[-1,1] --box theta=[-1,1] \
        --box xdot_q=[-1,1] --box zdot_q=[-1,1] --box thetadot=[-1,1] --box e_l=[-1,1] \
        --box phi=[-1,1] --box ldot=[-1,1] --box phidot=[-1,1] \
        --require 'T1 in [4.5,5.5]' --splits 3 --samples 50 &&
        { has "unknown" "$T/out" || has "verified" "$T/out"; } && has "of 3 splits" "$T/out"
}

bad() { # a message in the one line of stderr, then the command
    local want=$1
    shift
    status 2 "$@" && one_line "$T/err" && has "$want" "$T/err" && [ ! -s "$T/out" ]
}

t_bad_property() {
    bad "no input signal 'foo'" "$Q" verify-net --config "$CFG" "${BOX[@]}" --box foo=[0,1] \
        --require 'T1 in [0,1]' &&
        bad "a > b" "$Q" verify-net --config "$CFG" --box e_x=[0.5,-0.5] "${BOX[@]:2}" \
            --require 'T1 in [0,1]' &&
        bad "no output 'T9'" "$Q" verify-net --config "$CFG" "${BOX[@]}" --require 'T9 in [0,1]' &&
        bad "the network does not give 'tau'" "$Q" verify-net --config "$CFG" "${BOX[@]}" \
            --require 'tau in [0,1]' &&
        bad "input 'phidot' is neither boxed" "$Q" verify-net --config "$CFG" "${BOX[@]:0:18}" \
            --require 'T1 in [0,1]' &&
        bad "give a requirement" "$Q" verify-net --config "$CFG" "${BOX[@]}" &&
        bad "--box needs a value" "$Q" verify-net --config "$CFG" --box &&
        bad "--jobs" "$Q" verify-net --config "$CFG" "${BOX[@]}" --require 'T1 in [0,1]' --jobs 0 &&
        bad "flies no network" "$Q" verify-net --config "$SRC/config.yaml" --box e_x=[0,1] \
            --require 'T1 in [0,1]'
}

# a network with an operator the loader (and so verify-net) does not take
t_unsupported() {
    cat >"$T/soft.yaml" <<EOF2
controller:
  type: nn
  nn:
    model: $SRC/tests/nn/cases/err_softmax.onnx
    inputs: [e_x, e_z]
    outputs: [T_tot, tau]
EOF2
    bad "not supported" "$Q" verify-net --config "$T/soft.yaml" --box e_x=[0,1] --box e_z=[0,1] \
        --require 'T_tot in [0,1]'
}

t_help() {
    status 0 "$Q" verify-net --help && has "--require" "$T/out" &&
        status 0 "$Q" --help && has "verify-net" "$T/out"
}

check verified t_verified
check json t_json
check falsified t_falsified
check unknown t_unknown
check bad_property t_bad_property
check unsupported t_unsupported
check help t_help
finish
