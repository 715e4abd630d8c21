#!/bin/bash
# quadtether verify end to end, on the three cases of controllers/reach_*.yaml at reduced
# horizons: the enclosure holds 1,000 flights of the simulator at every step, a verified rule
# is broken by none of them, case C is falsified by a flight that run replays and that breaks
# the rule, the ARCH-COMP line and the JSON, the same result on 1 and 2 threads, and one-line
# errors with exit 2 (nothing written) for bad input.
#   test_reach_cli.sh QUADTETHER SOURCE_DIR [threads]
set -u
Q=$1
SRC=$2
QT_TEST_NAME=reach
# shellcheck source=../cli_lib.sh
. "$SRC/tests/cli_lib.sh"

CFG=(--config "$SRC/config.yaml")
A=$SRC/controllers/reach_a.yaml
B=$SRC/controllers/reach_b.yaml
C=$SRC/controllers/reach_c.yaml
BOX=(--box 'initial.phi=[-0.1,0.1]' --box 'initial.xdot_q=[-0.3,0.3]')

# case A over the whole box: both rules verified, and 1,000 sampled flights inside
t_case_a() {
    status 0 "$Q" verify "${CFG[@]}" --scenario "$A" "${BOX[@]}" --horizon 1.5 --rule swing_limit \
        --rule taut --out "$T/a" --sample 1000 || return 1
    has "swing_limit  verified" "$T/out" && has "taut         verified" "$T/out" &&
        has "sampled 1000 flights: 0 left the enclosure, 0 broke a verified rule" "$T/out" &&
        has "^reach_a,swing_limit,verified,[0-9.]*$" "$T/a/result.csv" &&
        has "^reach_a,taut,verified,[0-9.]*$" "$T/a/result.csv" &&
        has "^benchmark,instance,result,time$" "$T/a/result.csv" &&
        [ ! -e "$T/a/counterexample_swing_limit.yaml" ] || return 1
    python3 - "$T/a" <<'PY'
import json, sys
d = json.load(open(sys.argv[1] + "/summary.json"))
assert d["rules"]["swing_limit"]["result"] == "verified", d
assert d["rules"]["taut"]["result"] == "verified", d
assert 0 < d["rules"]["swing_limit"]["margin"] < 0.2618, d
assert d["sampled"] == {"flights": 1000, "outside": 0, "failed": 0}, d
assert d["complete"] and d["share_verified"] == 1.0, d
rows = open(sys.argv[1] + "/reach.csv").read().splitlines()
assert rows[0] == "# quadtether reach v1" and rows[1].startswith("t0,t1,x_q_lo"), rows[:2]
assert len(rows) == 2 + 1500, len(rows)
t0, t1, *v = map(float, rows[2].split(","))
assert t0 == 0 and abs(t1 - 0.001) < 1e-12
assert all(v[2 * i] <= v[2 * i + 1] for i in range(6)), v
PY
}

# a smaller box of case B (its network at 10 Hz): verified, and the flights inside
t_case_b() {
    status 0 "$Q" verify "${CFG[@]}" --scenario "$B" --box 'initial.phi=[0.05,0.0515]' \
        --box 'initial.xdot_q=[0.1,0.1045]' --horizon 2 --rule swing_limit --rule taut \
        --out "$T/b" --sample 1000 || return 1
    has "swing_limit  verified" "$T/out" && has "taut         verified" "$T/out" &&
        has "sampled 1000 flights: 0 left the enclosure, 0 broke a verified rule" "$T/out"
}

# case C breaks the swing: falsified, never verified, and the counterexample replays and breaks
t_case_c() {
    status 0 "$Q" verify "${CFG[@]}" --scenario "$C" "${BOX[@]}" --horizon 5 --rule swing_limit \
        --out "$T/c" || return 1
    has "swing_limit  falsified" "$T/out" && has "^reach_c,swing_limit,falsified," "$T/c/result.csv" &&
        [ -s "$T/c/counterexample_swing_limit.yaml" ] &&
        status 0 "$Q" run "${CFG[@]}" --scenario "$T/c/counterexample_swing_limit.yaml" --summary json || return 1
    python3 - "$T/out" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["safety"]["swing_limit"]["count"] > 0, d["safety"]
PY
}

# the result does not depend on the threads (TSan runs this one)
t_threads() {
    local a=("${CFG[@]}" --scenario "$A" --box 'initial.phi=[-0.1,0.1]' --box 'initial.xdot_q=[0,0.3]'
        --horizon 0.3 --rule swing_limit --rule tension_low --splits 6 --search 8)
    status 0 "$Q" verify "${a[@]}" --jobs 1 --out "$T/t1" &&
        status 0 "$Q" verify "${a[@]}" --jobs 2 --out "$T/t2" --sample 50 || return 1
    cmp "$T/t1/reach.csv" "$T/t2/reach.csv" &&
        python3 - "$T/t1/summary.json" "$T/t2/summary.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for d in (a, b):
    for k in ("wall_s", "jobs", "box_steps_per_s", "sampled"):
        d.pop(k, None)
assert a == b, (a, b)
PY
}

bad() { # the message part, then the command: exit 2, one line, nothing written
    local want=$1
    shift
    status 2 "$@" && one_line "$T/err" && has "$want" "$T/err" && [ ! -s "$T/out" ] &&
        [ ! -e "$T/bad" ]
}

t_bad_input() {
    local v=(verify "${CFG[@]}" --scenario "$A" --horizon 1 --out "$T/bad")
    bad "expected initial.phi=\[a,b\] with two finite numbers" "$Q" "${v[@]}" \
        --box 'initial.phi=[a,0.1]' &&
        bad "the lower end 0.1 is above the upper" "$Q" "${v[@]}" --box 'initial.phi=[0.1,-0.1]' &&
        bad "no rule 'swing'" "$Q" "${v[@]}" "${BOX[@]}" --rule swing &&
        bad "altitude_low: it judges ground contact" "$Q" "${v[@]}" "${BOX[@]}" --rule altitude_low &&
        bad "not 'reference.x'" "$Q" "${v[@]}" --box 'reference.x=[0,1]' &&
        bad "give the box" "$Q" "${v[@]}" &&
        bad "model.m_p" "$Q" "${v[@]}" --box 'model.m_p=[-1,0.5]' &&
        bad "wind, gusts or turbulence" "$Q" "${v[@]}" "${BOX[@]}" --set disturbances.wind.x=1 &&
        bad "the runtime shield" "$Q" "${v[@]}" "${BOX[@]}" --set controller.shield.enabled=true &&
        bad "--horizon" "$Q" "${v[@]}" "${BOX[@]}" --horizon -1 &&
        bad "--summary" "$Q" "${v[@]}" "${BOX[@]}" --summary xml
}

t_help() {
    status 0 "$Q" verify --help && has "--box KEY=\[a,b\]" "$T/out" &&
        status 0 "$Q" --help && has "verify   prove" "$T/out"
}

if [ "${3:-}" = threads ]; then
    check threads t_threads
    finish
    exit
fi
check case_a t_case_a
check case_b t_case_b
check case_c t_case_c
check threads t_threads
check bad_input t_bad_input
check help t_help
finish
