#!/bin/bash
# End to end: the real binary, its options, outputs and exit codes.
#   test_cli.sh QUADTETHER SOURCE_DIR
set -u
Q=$1
SRC=$2
CFG=$SRC/config.yaml
QT_TEST_NAME=cli
# shellcheck source=cli_lib.sh
. "$(dirname "$0")/cli_lib.sh"

t_help() {
    status 0 "$Q" --help && has "run" "$T/out" &&
        status 0 "$Q" run --help && has "--log-every" "$T/out" &&
        status 0 "$Q" --version && has "quadtether" "$T/out" &&
        status 2 "$Q" frobnicate && has "unknown command" "$T/err" &&
        status 2 "$Q" run --frobnicate && has "unknown option" "$T/err"
}

t_run_shipped() {
    status 0 "$Q" run --config "$CFG" && has "settling" "$T/out" && has "tension" "$T/out"
}

t_csv_header_and_time() {
    status 0 "$Q" run --config "$CFG" --duration 0.5 --csv "$T/a.csv" --quiet || return 1
    local want="t,x_q,z_q,theta,xdot_q,zdot_q,thetadot,l,phi,ldot,phidot,Q,T1,T2,T3,T4,u_l,x_ref,z_ref,l_ref"
    [ "$(head -c ${#want} "$T/a.csv")" = "$want" ] || { echo "  header: $(head -1 "$T/a.csv")" >&2; return 1; }
    # 501 rows: t = 0 ... 0.5, each t = step * dt printed with 17 digits
    python3 - "$T/a.csv" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 501, len(rows)
for k, r in enumerate(rows):
    assert r['t'] == '%.17g' % (k * 0.001), (k, r['t'])
assert float(rows[0]['z_q']) == 5.0 and float(rows[0]['Q']) > 0
# the input in a row is the one applied over [t, t+dt): at t = 0 the controller already acts
assert float(rows[0]['T1']) != float(rows[0]['T3']) or float(rows[0]['T1']) > 0
EOF
}

t_log_every_and_stdout() {
    "$Q" run --config "$CFG" --duration 1 --csv - --log-every 100 >"$T/b.csv" 2>"$T/err" || return 1
    [ "$(wc -l <"$T/b.csv")" = 12 ] || { echo "  $(wc -l <"$T/b.csv") lines" >&2; return 1; }
    has "settling" "$T/err" # the summary goes to stderr when the CSV takes stdout
}

t_json_and_set() {
    status 0 "$Q" run --config "$CFG" --summary json --set reference.x=-1 --set reference.l=1 \
        --duration 12 || return 1
    python3 - "$T/out" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
assert j['status'] == 'ok' and j['controller'] == 'pid', j
assert abs(j['final']['x_q'] + 1) < 0.05, j['final']
assert abs(j['reference']['x'] + 1) < 1e-12
assert j['settling_s']['x'] is not None and j['settling_s']['x'] < 8
assert j['tension']['min'] > 0 and j['phi_absmax_deg'] < 15
assert isinstance(j['events'], list)
EOF
}

t_bad_config() {
    printf 'model:\n  m_q: 1.5\n  mq: 2\n' >"$T/bad.yaml"
    status 2 "$Q" run --config "$T/bad.yaml" && one_line "$T/err" &&
        has "bad.yaml:3:3: model.mq: unknown key" "$T/err" &&
        status 2 "$Q" run --config "$CFG" --set model.m_p=-1 && one_line "$T/err" &&
        has "model.m_p: must be > 0" "$T/err" &&
        status 2 "$Q" run --config "$T/none.yaml" && has "cannot open" "$T/err" &&
        status 2 "$Q" run --config "$CFG" --duration abc && has "expected a number" "$T/err"
}

t_iteration_fails() {
    status 1 "$Q" run --config "$CFG" --set model.tension=iterate --set model.m_p=3 &&
        has "does not converge" "$T/err" && has "t=" "$T/err"
}

t_divergence() {
    status 1 "$Q" run --config "$CFG" --set initial.phidot=1e200 --csv "$T/d.csv" &&
        has "not finite" "$T/err" && has "phidot=" "$T/err"
}

t_unwritable_csv() {
    mkdir -p "$T/ro" && chmod a-w "$T/ro"
    if [ "$(id -u)" = 0 ]; then
        # root writes anywhere: use a path under a file instead
        : >"$T/plain"
        status 1 "$Q" run --config "$CFG" --csv "$T/plain/x.csv" --quiet && has "cannot write" "$T/err"
    else
        status 1 "$Q" run --config "$CFG" --csv "$T/ro/x.csv" --quiet && has "cannot write" "$T/err" &&
            [ -z "$(ls "$T/ro")" ]
    fi
}

t_inputs_replay() {
    printf 't,T1,T2,T3,T4,u_l\n0,4.905,4.905,4.905,4.905,0\n' >"$T/hover.csv"
    status 0 "$Q" run --config "$CFG" --inputs "$T/hover.csv" --duration 2 --summary json || return 1
    python3 - "$T/out" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
assert j['controller'] == 'open_loop', j['controller']
f = j['final']
assert abs(f['z_q'] - 5) < 1e-9 and abs(f['x_q']) < 1e-12 and abs(f['l'] - 1) < 1e-12, f
EOF
    printf 't,T1,T2,T3,T4,u_l\n0,4.9,4.9,4.9,4.9,0\n1,4.9,4.9,' >"$T/trunc.csv"
    status 2 "$Q" run --config "$CFG" --inputs "$T/trunc.csv" && one_line "$T/err" &&
        has "trunc.csv:3: expected 6 values" "$T/err"
}

t_no_partial_csv_on_error() {
    # a config error leaves no telemetry file at all
    status 2 "$Q" run --config "$CFG" --set sim.dt=0 --csv "$T/none.csv" && [ ! -e "$T/none.csv" ] &&
        [ -z "$(ls "$T" | grep 'none.csv')" ]
}

t_bench() {
    status 0 "$Q" bench --config "$CFG" --steps 20000 --repeat 1 && has "Msteps/s" "$T/out" &&
        has "ns/step" "$T/out"
}

t_scenarios() {
    for name in delivery swing heavy gust slack; do
        status 0 "$Q" run --config "$CFG" --scenario "$name" --summary json || return 1
        python3 - "$T/out" "$name" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
assert j['scenario'] == sys.argv[2] and j['status'] == 'ok', (j['scenario'], j['status'])
assert j['scenario_step'] == j['scenario_steps'], j
EOF
    done
    status 2 "$Q" run --config "$CFG" --scenario nosuch && has "no nosuch.yaml in" "$T/err"
}

t_events_file() {
    status 0 "$Q" run --config "$CFG" --scenario delivery --csv "$T/del.csv" --quiet || return 1
    [ -f "$T/del.events.csv" ] || { echo "  no events file" >&2; return 1; }
    head -1 "$T/del.events.csv" | grep -q '^kind,severity,start,end,peak,unit$' &&
        grep -q '^touchdown,info,' "$T/del.events.csv" && grep -q '^release,info,' "$T/del.events.csv" &&
        status 0 "$Q" run --config "$CFG" --scenario swing --events "$T/sw.events" --quiet &&
        grep -q '^swing_limit,violation,' "$T/sw.events"
}

t_same_seed_same_bytes() {
    local args=(run --config "$CFG" --scenario gust --set disturbances.noise.x_q=0.01 --quiet)
    "$Q" "${args[@]}" --csv "$T/g1.csv" && "$Q" "${args[@]}" --csv "$T/g2.csv" &&
        cmp -s "$T/g1.csv" "$T/g2.csv" && cmp -s "$T/g1.events.csv" "$T/g2.events.csv" &&
        "$Q" "${args[@]}" --set sim.seed=2 --csv "$T/g3.csv" && ! cmp -s "$T/g1.csv" "$T/g3.csv"
}

t_scenario_file_errors() {
    mkdir -p "$T/sc/scenarios"
    cp "$CFG" "$T/sc/config.yaml"
    printf 'scenario:\n  steps:\n    - {wait: 1}\n    - {move: 2, y: 3}\n' >"$T/sc/scenarios/bad.yaml"
    status 2 "$Q" run --config "$T/sc/config.yaml" --scenario bad && one_line "$T/err" &&
        has "bad.yaml:4:17: scenario.steps\[1\].y: unknown key 'y'" "$T/err"
}

t_config_strict() {
    # a folder, an empty output folder, a syntax error, a tag, a second document: one line, exit 2
    status 2 "$Q" run --config "$T" && one_line "$T/err" && has ": is a directory" "$T/err" &&
        status 2 "$Q" run --config "$CFG" --set render.out_dir= && one_line "$T/err" &&
        has "render.out_dir: missing value" "$T/err" || return 1
    printf 'model:\n  m_q: [1,\n    2\n\n  x: 3\n' >"$T/flow.yaml"
    status 2 "$Q" run --config "$T/flow.yaml" && one_line "$T/err" &&
        has "flow.yaml:2:8: flow sequence started here; .*flow.yaml:5:4: expected ',' or ']'" \
            "$T/err" || return 1
    printf 'model:\n  m_q: !!str 7\n' >"$T/tag.yaml"
    status 2 "$Q" run --config "$T/tag.yaml" && one_line "$T/err" && has "tag.yaml:2:8: a YAML tag" "$T/err" ||
        return 1
    { cat "$CFG"; printf -- '---\nmodel: {m_q: 2}\n'; } >"$T/two.yaml"
    status 2 "$Q" run --config "$T/two.yaml" && one_line "$T/err" &&
        has "two.yaml:[0-9]*:1: a second YAML document" "$T/err"
}

t_step_count() {
    # more steps than a run can count: a config error, not a run of 0 steps
    status 2 "$Q" run --config "$CFG" --set sim.dt=1e-300 && one_line "$T/err" &&
        has "sim.dt: .* steps; a run takes at most 1e+12" "$T/err" &&
        status 2 "$Q" run --config "$CFG" --set sim.dt=1e-12 --set sim.duration=1e7 &&
        one_line "$T/err" && has "steps; a run takes at most" "$T/err"
}

t_overlays() {
    # --scenario twice: laid over in order, the later wins
    status 0 "$Q" run --config "$CFG" --scenario heavy --scenario gust --summary json || return 1
    python3 - "$T/out" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
assert j['scenario'] == 'gust' and j['status'] == 'ok' and j['t'] == 22, (j['scenario'], j['t'])
EOF
    # a list item by its message name, or the whole list as YAML: the same run
    local g=(run --config "$CFG" --scenario gust --quiet)
    "$Q" "${g[@]}" --set 'disturbances.gusts[0].x=8' --csv "$T/e1.csv" &&
        "$Q" "${g[@]}" --set 'disturbances.gusts=[{t: 10, duration: 3, x: 8}]' --csv "$T/e2.csv" &&
        "$Q" "${g[@]}" --csv "$T/e0.csv" && cmp -s "$T/e1.csv" "$T/e2.csv" &&
        ! cmp -s "$T/e0.csv" "$T/e1.csv" || return 1
    status 2 "$Q" "${g[@]}" --set 'disturbances.gusts[2].x=1' && one_line "$T/err" &&
        has "no such item: the list has 1" "$T/err"
}

t_save_config() {
    # what a run used, as one file: replayed alone it gives the same bytes
    printf 't,T1,T2,T3,T4,u_l\n0,4.905,4.905,4.905,4.905,0\n' >"$T/eff.csv"
    local a=(run --config "$CFG" --scenario heavy --scenario gust --set 'disturbances.gusts[0].x=8'
        --set 'scenario.steps[1].move=5' --set sim.seed=7 --set disturbances.noise.phi=0.01 --quiet)
    "$Q" "${a[@]}" --csv "$T/s1.csv" --save-config "$T/eff.yaml" || return 1
    (cd / && "$Q" run --config "$T/eff.yaml" --csv "$T/s2.csv" --quiet) &&
        cmp -s "$T/s1.csv" "$T/s2.csv" && cmp -s "$T/s1.events.csv" "$T/s2.events.csv" || return 1
    # an open-loop run and its CSV path, from another folder
    (cd "$T" && "$Q" run --config "$CFG" --set controller.type=open_loop \
        --set controller.inputs=eff.csv --duration 1 --csv o1.csv --save-config o.yaml --quiet) &&
        (cd / && "$Q" run --config "$T/o.yaml" --csv "$T/o2.csv" --quiet) &&
        cmp -s "$T/o1.csv" "$T/o2.csv" || return 1
    status 0 "$Q" run --config "$CFG" --duration 0.1 --quiet --save-config - && has "^  seed: 1$" "$T/out" &&
        status 1 "$Q" run --config "$CFG" --save-config "$T/none/x.yaml" && one_line "$T/err" &&
        has "save-config .*: cannot write" "$T/err"
}

# a network flies through run: its raw outputs end the CSV (nan once the cascade has the
# controls), the summaries name its file and SHA-256, and a broken file is one line, exit 2
t_network() {
    "$Q" run --config "$CFG" --scenario network --duration 0.01 --quiet 2>"$T/err" ||
        { has "reads no network files" "$T/err" && return 77; }
    status 0 "$Q" run --config "$CFG" --scenario network --csv "$T/n.csv" --summary json || return 1
    local sha
    sha=$(sha256sum "$SRC/controllers/pd_outer.onnx" | cut -d' ' -f1)
    python3 - "$T/out" "$T/n.csv" "$sha" <<'EOF2' || return 1
import csv, json, math, sys
j = json.load(open(sys.argv[1]))
n = j['network']
assert j['controller'] == 'nn' and n['model_sha256'] == sys.argv[3], n
assert n['format'] == 'onnx' and n['inputs'] == ['e_x', 'xdot_q', 'phi', 'phidot'], n
assert n['outputs'] == ['theta_ref'] and n['flying_at_end'] is False, n
assert [e['kind'] for e in j['events']].count('controller_pid') == 1, j['events']
rows = list(csv.DictReader(open(sys.argv[2])))
assert list(rows[0])[-2:] == ['saturated', 'nn_0'], list(rows[0])[-3:]
for r in rows:
    y = float(r['nn_0'])
    # the network flies until the step at 8 s hands every loop to the cascade
    assert math.isnan(y) == (float(r['t']) >= 8.0 - 1e-9), (r['t'], r['nn_0'])
assert abs(float(rows[2000]['nn_0'])) > 1e-3
EOF2
    status 0 "$Q" run --config "$CFG" --scenario network --duration 1 && has "^network .*pd_outer.onnx (onnx, sha256 $sha)" "$T/out" || return 1
    head -c 100 "$SRC/controllers/pd_outer.onnx" >"$T/cut.onnx"
    status 2 "$Q" run --config "$CFG" --set controller.type=nn --set "controller.nn.model=$T/cut.onnx" \
        --set 'controller.nn.inputs=[e_x, xdot_q, phi, phidot]' --set 'controller.nn.outputs=[theta_ref]' &&
        one_line "$T/err" && has "cut.onnx: " "$T/err" || return 1
    status 2 "$Q" run --config "$CFG" --set controller.type=nn && one_line "$T/err" &&
        has "controller.nn.model: controller.type is nn but no network file is given" "$T/err"
}

check help t_help
check run_shipped t_run_shipped
# the runtime shield: the unsafe network flies under it; its events name their cause, the
# summary its share and interventions, the events file its cause column; bad keys refused
t_shield() {
    local U=$SRC/controllers/pd_outer_unsafe.yaml
    "$Q" run --config "$CFG" --scenario "$U" --duration 0.01 --quiet 2>"$T/err" ||
        { has "reads no network files" "$T/err" && return 77; }
    status 0 "$Q" run --config "$CFG" --scenario "$U" --set controller.shield.enabled=true \
        --events "$T/ev.csv" --summary json || return 1
    python3 - "$T/out" "$T/ev.csv" <<'EOF2'
import csv, json, sys
j = json.load(open(sys.argv[1]))
s = j['shield']
assert s['on'] is True and s['fallback'] == 'pid' and s['horizon'] == 1, s
assert 0.5 < s['primary_share'] < 1 and s['interventions'] >= 1 and s['checks'] > 0, s
assert abs(s['primary_s'] + s['fallback_s'] - j['t']) < 2e-3, s
assert j['violations'] == 0, j['safety']
ev = [e for e in j['events'] if e['kind'] == 'shield']
assert len(ev) == s['interventions'] and all(e['cause'] == 'swing_limit' for e in ev), ev
assert all(e['peak'] < 0.2 and e['end'] > e['start'] for e in ev), ev
assert all('cause' not in e for e in j['events'] if e['kind'] != 'shield')
rows = list(csv.DictReader(open(sys.argv[2])))
assert list(rows[0].keys()) == ['kind', 'severity', 'start', 'end', 'peak', 'unit', 'cause']
assert [r['cause'] for r in rows if r['kind'] == 'shield'] == ['swing_limit'] * len(ev)
EOF2
    [ $? -eq 0 ] || return 1
    status 0 "$Q" run --config "$CFG" --scenario "$U" --set controller.shield.enabled=true &&
        has "^shield .*the primary flew .* of the time, [0-9]* interventions" "$T/out" &&
        has "^safety      0 violations" "$T/out" || return 1
    # without it: no shield line, no cause column, and the swing limit breaks
    status 0 "$Q" run --config "$CFG" --scenario "$U" --events "$T/ev0.csv" &&
        ! grep -q "^shield" "$T/out" && has "swing_limit x" "$T/out" &&
        [ "$(head -1 "$T/ev0.csv")" = "kind,severity,start,end,peak,unit" ] || return 1
    status 2 "$Q" run --config "$CFG" --set controller.shield.fallback=net &&
        has "controller.shield.fallback: expected pid | hold" "$T/err" &&
        status 2 "$Q" run --config "$CFG" --set controller.shield.enabled=true \
            --set controller.shield.dt=0.0007 &&
        has "controller.shield.dt: 0.0007 s does not fit sim.control_dt" "$T/err" &&
        status 2 "$Q" run --config "$CFG" --set controller.shield.fallback_gains.x.kq=1 &&
        has "controller.shield.fallback_gains.x.kq: unknown key" "$T/err"
}

check csv_header_and_time t_csv_header_and_time
check log_every_and_stdout t_log_every_and_stdout
check json_and_set t_json_and_set
check bad_config t_bad_config
check iteration_fails t_iteration_fails
check divergence t_divergence
check unwritable_csv t_unwritable_csv
check inputs_replay t_inputs_replay
check no_partial_csv_on_error t_no_partial_csv_on_error
check bench t_bench
check scenarios t_scenarios
check events_file t_events_file
check same_seed_same_bytes t_same_seed_same_bytes
check scenario_file_errors t_scenario_file_errors
check config_strict t_config_strict
check step_count t_step_count
check overlays t_overlays
check save_config t_save_config
check network t_network
check shield t_shield
finish
