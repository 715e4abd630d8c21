#!/bin/sh
# Sessions end to end: scripted live sessions in a detached tmux (keys with pauses between
# them, at 1x and at 10x) record a session file and, with --csv, the telemetry the dashboard's
# simulation thread wrote; run --replay of the session file must give that CSV byte for byte.
# Then a session with a reset and a controller switch (n, scenarios/network.yaml), a session
# file cut mid-line (replays up to its last full command: a prefix of the live telemetry),
# live --replay with a take-over recorded as a continuation, render --replay frames identical
# across two runs, and the refusals (one line, exit 2). Polls with timeouts, no fixed sleeps
# for what is checked; the pauses between keys only spread the commands over the flight.
#   usage: session_e2e.sh QUADTETHER CONFIG_YAML
set -u
PANE=qs
TMP_PREFIX=qt-session
# shellcheck source=tmux_lib.sh
. "$(dirname "$0")/tmux_lib.sh"
LIMIT=10
exited() { [ -s "$DIR/exit" ]; }

cp "$SRC" "$DIR/config.yaml" || exit 1
t new-session -d -s qs -x 120 -y 40 -c "$DIR" sh || exit 1

# start the dashboard with the arguments given, wait for it to fly
live() {
    rm -f "$DIR/exit"
    t send-keys -t qs -l "clear; '$BIN' live $*; echo \$? >exit"
    t send-keys -t qs Enter
    poll shows 'RUNNING' || fail "the dashboard did not start: live $*"
}
# keys, each followed by a pause of $2 s (no globbing: * is a key)
keys() (
    set -f
    for k in $1; do
        case $k in
        SPACE) t send-keys -t qs ' ' ;;
        *) t send-keys -t qs "$k" ;;
        esac
        sleep "$2"
    done
)
quit() {
    t send-keys -t qs q
    poll exited || fail "q did not end the dashboard"
    [ "$(cat "$DIR/exit")" = 0 ] || fail "the dashboard's status is $(cat "$DIR/exit")"
}
# run --replay of session $1 gives the CSV $2 byte for byte
replays() {
    "$BIN" run --replay "$1" --csv "$DIR/replay.csv" --quiet || fail "run --replay $1 failed"
    cmp -s "$DIR/replay.csv" "$2" || fail "run --replay $1: the CSV differs from $2 ($(cmp "$DIR/replay.csv" "$2"))"
}

# 1x: references, gains (typed and scaled), pause and single steps, speed, save
cd "$DIR" || exit 1
live --config config.yaml --session s1.yaml --csv live1.csv
keys "l l Tab Tab Enter" 0.2
t send-keys -t qs -l "0.5"
keys "Enter > SPACE . . . SPACE < k * [ s" 0.25
quit
[ -s s1.yaml ] || fail "no session file"
grep -q '^end: {tick: [0-9]*}$' s1.yaml || fail "the session has no end line"
grep -q 'cmd: gains, loop: x, kp: 0.2, ki: 0, kd: 0.5, what: "x.kd 0.35 -> 0.5"' s1.yaml ||
    fail "the typed gain is not recorded with its old and new value"
grep -q 'cmd: save' s1.yaml || fail "the save is not marked"
grep -q 'cmd: step' s1.yaml || fail "the steps are not recorded"
replays s1.yaml live1.csv
ok "1x: run --replay gives the live CSV byte for byte ($(grep -c 'tick:' s1.yaml) commands)"

# 10x (a --set, recorded with the session), with a reset; the default file in sessions/
live --config config.yaml --set dashboard.speed=10 --csv live10.csv
keys "l j r h ] + SPACE SPACE" 0.2
quit
s10=$(ls sessions/config-*.yaml 2>/dev/null | head -n 1)
[ -n "$s10" ] || fail "no session file in sessions/ beside the config"
grep -q '"dashboard.speed=10"' "$s10" || fail "the --set is not in the session"
grep -q 'cmd: reset' "$s10" || fail "the reset is not recorded"
replays "$s10" live10.csv
ok "10x with a reset: run --replay gives the live CSV byte for byte"

# a reset and a controller switch: the network flies, n hands the loops to the cascade and back
if "$BIN" run --config config.yaml --scenario network --duration 0.01 --quiet 2>/dev/null; then
    live --config config.yaml --scenario network --session net.yaml --csv net.csv
    keys "n n r n l" 0.3
    quit
    grep -q 'cmd: network, on: false' net.yaml || fail "the switch to the cascade is not recorded"
    grep -q 'cmd: network, on: true' net.yaml || fail "the switch to the network is not recorded"
    replays net.yaml net.csv
    ok "a reset and controller switches (network.yaml): byte for byte"
else
    echo "skip: this build reads no networks (the controller-switch session)"
fi

# SIGTERM: the dashboard ends cleanly, the session gets its end line and still replays the
# live telemetry byte for byte
cat >sig.sh <<EOF
echo \$\$ >pid
exec '$BIN' live --config config.yaml --session sig.yaml --csv sig.csv
EOF
rm -f "$DIR/exit" pid
t send-keys -t qs -l "clear; sh sig.sh; echo \$? >exit"
t send-keys -t qs Enter
poll shows 'RUNNING' || fail "the dashboard did not start (SIGTERM)"
keys "l k" 0.3
kill -TERM "$(cat pid)"
poll exited || fail "SIGTERM did not end the dashboard"
[ "$(cat exit)" = 143 ] || fail "the status after SIGTERM is $(cat exit), not 143"
grep -q '^end: {tick: [0-9]*}$' sig.yaml || fail "no end line after SIGTERM"
replays sig.yaml sig.csv
ok "SIGTERM: status 143, the session ended and replays byte for byte"

# a session file cut mid-line (a crash while writing): replays up to its last full command,
# and its telemetry is the live telemetry up to that tick
lines=$(grep -c '^  - {tick:' s1.yaml)
last=$(grep '^  - {tick:' s1.yaml | tail -n 1)
# keep everything up to 20 bytes into the last command line
head -c "$(($(grep -b -F -- "$last" s1.yaml | cut -d: -f1) + 20))" s1.yaml >cut.yaml
out=$("$BIN" run --replay cut.yaml --csv cut.csv 2>&1) || fail "the cut file does not replay: $out"
case "$out" in *"$((lines - 1)) commands"*"partial last line dropped"*) ;;
*) fail "the cut file's summary does not say what was kept: $out" ;; esac
tick=$(grep '^  - {tick:' s1.yaml | sed -n "$((lines - 1))p" | sed 's/.*tick: \([0-9]*\),.*/\1/')
rows=$(wc -l <cut.csv)
head -n "$rows" live1.csv | cmp -s - cut.csv || fail "the cut file's telemetry is not the live run's first $rows lines"
[ "$rows" -ge "$((tick + 2))" ] || fail "the cut file's telemetry stops before tick $tick"
ok "cut mid-line: replays its $((lines - 1)) full commands, a prefix of the live telemetry"

# live --replay at 10x: the commands appear in the event list, the replay pauses where the
# session ended; t takes over and the new session continues the old (it replays alone)
out=$("$BIN" live --replay s1.yaml --set dashboard.speed=10 </dev/null 2>&1)
[ $? -eq 2 ] || fail "live --replay took a --set: $out"
live --replay s1.yaml --session cont.yaml --csv cont.csv
keys "> > >" 0.1
LIMIT=30
poll shows 'REPLAY END' || fail "the replay did not stop at the session's end"
LIMIT=10
shows 'replay @[0-9]+: x.kd 0.5 -> 0.525' || fail "the gain change is not in the event list"
keys "l" 0.1
shows 'replaying s1.yaml: t takes over' || fail "a key that flies was not refused while replaying"
keys "t SPACE h" 0.3
quit
grep -q '^continues: {file: ".*s1.yaml", tick: [0-9]*}$' cont.yaml || fail "the continuation does not name the session it continues"
grep -q 'cmd: takeover' cont.yaml || fail "the take-over is not marked"
replays cont.yaml cont.csv
ok "live --replay: commands listed, stops at the end, t takes over into a continuation that replays byte for byte"

# --replay-config: the same commands over another config, and the summary says so
sed 's/^\(  *m_p:\) *[0-9.]*/\1 0.6/' config.yaml >other.yaml
out=$("$BIN" run --replay s1.yaml --replay-config other.yaml --csv other.csv 2>&1) ||
    fail "--replay-config failed: $out"
case "$out" in *"over other.yaml, not the session's original config"*) ;;
*) fail "the summary does not say the config is not the original: $out" ;; esac
cmp -s other.csv live1.csv && fail "--replay-config other.yaml flew the original config"
[ "$(wc -l <other.csv)" -eq "$(wc -l <live1.csv)" ] || fail "--replay-config: not the session's ticks"
ok "--replay-config: the session's ticks over another config, said in the summary"

# render --replay: the same frames twice
if "$BIN" render --help >/dev/null 2>&1; then
    "$BIN" render --replay s1.yaml --size 64x36 --fps 4 --out fa --quiet || fail "render --replay failed"
    "$BIN" render --replay s1.yaml --size 64x36 --fps 4 --out fb --quiet || fail "render --replay failed (2)"
    n=$(ls fa | wc -l)
    [ "$n" -gt 2 ] || fail "render --replay drew $n frames"
    for f in fa/*.png; do
        cmp -s "$f" "fb/${f#fa/}" || fail "render --replay: $f differs between two runs"
    done
    ok "render --replay: $n frames byte-identical across two runs"
fi

# refusals: one line, exit 2
refuses() { # file pattern
    out=$("$BIN" run --replay "$1" --quiet 2>&1)
    rc=$?
    [ "$rc" -eq 2 ] || fail "run --replay $1: status $rc, not 2 ($out)"
    [ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] || fail "run --replay $1: more than one line: $out"
    printf '%s\n' "$out" | grep -Eq -- "$2" || fail "run --replay $1: '$out' does not match '$2'"
}
sed 's/text: "#/text: "# edited/' s1.yaml >bad-hash.yaml
refuses bad-hash.yaml '^quadtether: bad-hash.yaml:[0-9]+: files\[0\] .*does not match its sha256'
sed 's/^end: {tick: [0-9]*}/end: {tick: 1}/' s1.yaml >bad-end.yaml
refuses bad-end.yaml '^quadtether: bad-end.yaml:[0-9]+: end: .*a tick past the end'
sed '0,/cmd: ref,/s//cmd: warp,/' s1.yaml >bad-cmd.yaml
refuses bad-cmd.yaml "^quadtether: bad-cmd.yaml:[0-9]+: cmd: unknown command 'warp'"
awk '/^commands:/ { print; print "  - {tick: 5, cmd: reset"; next } { print }' s1.yaml >bad-line.yaml
refuses bad-line.yaml '^quadtether: bad-line.yaml:[0-9]+: malformed line'
ok "refusals: a hash mismatch, a tick past the end, an unknown command, a malformed line"
