#!/bin/sh
# End to end: the real quadtether binary in a detached tmux session of a fixed size, its screen
# read with capture-pane. Checks the hover tension, the arrow keys, saving a gain into a copy of
# the config (diff of the file), resizing, the "terminal too small" screen, q and SIGTERM
# giving the shell back, a scenario handing the references to a person and back, and a
# network's panel with n switching to the PID cascade and back. Polls
# with timeouts, no fixed sleeps.
#   usage: tmux_e2e.sh QUADTETHER CONFIG_YAML
set -u
PANE=qt
TMP_PREFIX=qt-dash
# shellcheck source=tmux_lib.sh
. "$(dirname "$0")/tmux_lib.sh"

# the shipped config set to hover: the reference equal to the initial state (x 0, z 5, l 1)
sed -e '/^reference:/,/^$/ s/^\(  x:\) *[-0-9.]*/\1 0.0/' \
    -e '/^reference:/,/^$/ s/^\(  z:\) *[-0-9.]*/\1 5.0/' \
    -e '/^reference:/,/^$/ s/^\(  l:\) *[-0-9.]*/\1 1.0/' \
    "$SRC" >"$DIR/config.yaml" || exit 1
cp "$DIR/config.yaml" "$DIR/orig.yaml"
"$BIN" run --config "$DIR/config.yaml" --quiet || fail "the hover config does not run"

# not a terminal: exit 2 with a pointer to run and render
out=$("$BIN" --config "$DIR/config.yaml" </dev/null 2>&1)
rc=$?
[ "$rc" -eq 2 ] || fail "without a terminal the status is $rc, not 2"
case "$out" in *"quadtether run"*"quadtether render"*) ;; *) fail "no pointer to run/render: $out" ;; esac
ok "no terminal: status 2, pointing at run and render"

t new-session -d -s qt -x 100 -y 30 -c "$DIR" sh || exit 1
t send-keys -t qt -l "'$BIN' --config config.yaml; echo EXIT=\$?"
t send-keys -t qt Enter

# the dashboard is up and the hover tension is m_p g = 4.905 N
LIMIT=10
poll shows 'RUNNING' || fail "the dashboard did not start"
LIMIT=5
poll shows 'TENSION Q +4\.9[0-9] N' || fail "hover tension is not about 4.9 N"
ok "hover tension about 4.9 N"

# three presses of the right arrow: x_ref 1.5, and x_q on its way there
t send-keys -t qt Right Right Right
poll shows '^x_q +[-+][0-9.]+ m +\+1\.500 ' || fail "x_ref did not become 1.500"
x_moving() { screen | awk '$1 == "x_q" { exit !($2 > 0.2) }'; }
poll x_moving || fail "x_q does not move toward x_ref"
ok "three Right presses: x_ref 1.5, x_q moving"

# a gain change and s: exactly that value changes in the file
t send-keys -t qt +
t send-keys -t qt s
poll shows 'gains saved' || fail "no confirmation of the save"
changes=$(diff "$DIR/orig.yaml" "$DIR/config.yaml")
kp_line=$(awk '/^    x:/ { f = 1 } f && /kp:/ { print NR; exit }' "$DIR/orig.yaml")
expect="${kp_line}c${kp_line}
<       kp: 0.2
---
>       kp: 0.24"
[ "$changes" = "$expect" ] || fail "the saved file differs in more than x.kp:
$changes"
ok "+ then s changes exactly controller.pid.x.kp in the file"

# a resize re-lays the screen: header across the new width, footer on the new last line
width() { screen | head -n 1 | awk '{ print length }'; }
[ "$(width)" -le 100 ] || fail "header wider than the pane"
t resize-window -t qt -x 132 -y 40
relaid() {
    [ "$(width)" -ge 125 ] && [ "$(screen | wc -l)" -eq 40 ] &&
        screen | sed -n 40p | grep -q 'q quit'
}
poll relaid || fail "the screen was not re-laid at 132 x 40"
ok "resize re-lays the screen"

# smaller than 80 x 24: a clear message, and the dashboard again when it grows
t resize-window -t qt -x 70 -y 20
poll shows 'terminal too small' || fail "no 'terminal too small' at 70 x 20"
t resize-window -t qt -x 100 -y 30
poll shows 'RUNNING' || fail "the dashboard did not come back at 100 x 30"
lacks 'too small' || fail "'terminal too small' stayed"
ok "terminal too small, and back"

# q gives the shell back with a clean exit
t send-keys -t qt q
poll shows '^EXIT=0' || fail "q did not quit with status 0"
lacks 'TENSION' || fail "the dashboard is still on the screen after q"
ok "q restores the shell"

# a terminal that cannot move the cursor is refused, like no terminal
t send-keys -t qt -l "clear; TERM=dumb '$BIN' --config config.yaml; echo EXIT=\$?"
t send-keys -t qt Enter
poll shows '^EXIT=2' || fail "TERM=dumb did not exit with status 2"
shows 'cannot move the cursor' || fail "no message for TERM=dumb"
ok "TERM=dumb refused with status 2"

# SIGTERM restores the terminal too (the shell reports 128 + 15)
t send-keys -t qt -l "clear; sh -c 'echo \$\$ >pid; exec \"\$0\" --config config.yaml' '$BIN'; echo EXIT=\$?"
t send-keys -t qt Enter
poll shows 'RUNNING' || fail "the dashboard did not start again"
kill -TERM "$(cat "$DIR/pid")"
poll shows '^EXIT=143' || fail "SIGTERM did not end the dashboard cleanly"
lacks 'TENSION' || fail "the dashboard is still on the screen after SIGTERM"
ok "SIGTERM restores the shell"

# a scenario plays by itself; a reference key takes manual control, a gives it back
t send-keys -t qt -l "clear; '$BIN' --config config.yaml --scenario delivery; echo EXIT=\$?"
t send-keys -t qt Enter
poll shows 'delivery [0-9]+/12' || fail "the delivery scenario is not shown playing"
t send-keys -t qt Right
poll shows ' MANUAL ' || fail "a reference key did not take manual control"
t send-keys -t qt a
poll shows 'delivery [0-9]+/12' || fail "a did not give the references back"
t send-keys -t qt q
poll shows '^EXIT=0' || fail "q did not quit the scenario run"
ok "a scenario plays, a key takes manual control, a gives it back"

# a network flies: its panel in place of the gains, n hands every loop to the PID cascade and
# back (an event each way); without a network n says so (only in builds that read networks)
if "$BIN" run --config "$SRC" --scenario network --duration 0.01 --quiet 2>/dev/null; then
    t send-keys -t qt -l "clear; '$BIN' --config config.yaml --scenario network; echo EXIT=\$?"
    t send-keys -t qt Enter
    poll shows '^NETWORK +pd_outer.onnx +sha256 8403737a9fe6' || fail "no network panel"
    shows '^e_x ' && shows '^phidot ' && shows 'theta_ref' || fail "the panel lacks a signal"
    shows 'PID flies z theta l|^z +[0-9]' || fail "the panel does not say what the cascade flies"
    shows ' nn \(nn 8403737a\) ' || fail "the header does not show the network flying"
    t send-keys -t qt n
    poll shows '^GAINS ' || fail "n did not hand the loops to the cascade"
    poll shows 'the PID cascade flies' || fail "no event for the hand-over"
    shows ' pid \(nn 8403737a\) ' || fail "the header does not show the cascade flying"
    t send-keys -t qt n
    poll shows '^NETWORK ' || fail "n did not give the controls back to the network"
    poll shows 'the network flies' || fail "no event for the hand-back"
    t send-keys -t qt q
    poll shows '^EXIT=0' || fail "q did not quit the network run"
    t send-keys -t qt -l "clear; '$BIN' --config config.yaml; echo EXIT=\$?"
    t send-keys -t qt Enter
    poll shows 'RUNNING' || fail "the dashboard did not start again"
    t send-keys -t qt n
    poll shows 'no network to switch to' || fail "n without a network said nothing"
    t send-keys -t qt q
    poll shows '^EXIT=0' || fail "q did not quit"
    ok "a network's panel, n to the cascade and back, n without a network"
fi

# f records PNG frames through the renderer (when it is built), REC and the count on screen
if "$BIN" render --help >/dev/null 2>&1; then
    t send-keys -t qt -l "clear; '$BIN' --config config.yaml --set render.width=320 --set render.height=180; echo EXIT=\$?"
    t send-keys -t qt Enter
    poll shows 'RUNNING' || fail "the dashboard did not start for recording"
    t send-keys -t qt f
    LIMIT=10
    poll shows 'REC [1-9][0-9]* fr' || fail "f did not start a recording"
    LIMIT=5
    t send-keys -t qt f
    poll shows 'recording stopped: [1-9][0-9]* frames, [0-9]+ dropped' || fail "f did not stop it"
    [ -s "$DIR/frames/frame_000000.png" ] || fail "no frame_000000.png in the render.out_dir"
    t send-keys -t qt q
    poll shows '^EXIT=0' || fail "q did not quit after recording"
    ok "f records PNG frames and stops"
fi
exit 0
