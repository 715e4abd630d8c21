#!/bin/bash
# End to end: how run's outputs reach their paths. A device, FIFO or symlink stays what it is,
# every write error is exit 1 with a message, no temporary file outlives an error or a signal,
# new files get the umask's mode and replaced ones keep theirs.
#   test_outputs.sh QUADTETHER SOURCE_DIR [render]   (render: the renderer is built)
set -u
Q=$1
SRC=$2
RENDER=${3:-}
CFG=$SRC/config.yaml
QT_TEST_NAME=outputs
# shellcheck source=cli_lib.sh
. "$(dirname "$0")/cli_lib.sh"

# no temporary file of an output in folder $1 (.NAME.XXXXXX.tmp, or an older NAME.XXXXXX)
no_temps() {
    local left
    left=$(find "$1" -regextype posix-extended -regex '.*(\.tmp|\.[A-Za-z0-9]{6})')
    [ -z "$left" ] || { echo "  left behind:" >&2; echo "$left" | sed 's/^/  | /' >&2; return 1; }
}

t_fifo() {
    local d=$T/fifo
    mkdir -p "$d" && mkfifo "$d/tel" || return 1
    # (a FIFO replaced by a file would leave the reader waiting: both have a time limit)
    timeout 20 cat "$d/tel" >"$d/got" &
    local reader=$!
    status 0 timeout 20 "$Q" run --config "$CFG" --duration 0.5 --csv "$d/tel" --quiet
    local rc=$?
    [ -p "$d/tel" ] || timeout 5 sh -c ': >"$1"' sh "$d/tel" 2>/dev/null
    wait "$reader"
    [ "$rc" = 0 ] || return 1
    [ -p "$d/tel" ] || { echo "  no longer a FIFO" >&2; return 1; }
    [ "$(wc -l <"$d/got")" = 502 ] || { echo "  $(wc -l <"$d/got") lines through the FIFO" >&2; return 1; }
    # no events file beside a FIFO
    [ ! -e "$d/tel.events.csv" ] && no_temps "$d"
}

t_dev_null() {
    # only root could replace a device, and only root may make one: a private null device, so
    # that a program that does replace it cannot break the system's /dev/null
    [ "$(id -u)" = 0 ] || return 77
    local d=$T/dev
    mkdir -p "$d" && mknod -m 666 "$d/null" c 1 3 || return 77
    status 0 "$Q" run --config "$CFG" --duration 0.5 --csv "$d/null" --events "$d/null" --quiet &&
        [ -c "$d/null" ] && [ "$(stat -c %t:%T "$d/null")" = 1:3 ] &&
        [ ! -e "$d/null.events.csv" ] && [ "$(ls -A "$d")" = null ] || {
        echo "  $(ls -lA "$d")" >&2
        return 1
    }
}

t_symlink() {
    local d=$T/link
    mkdir -p "$d/real" || return 1
    ln -s real/t.csv "$d/t.csv" # dangling: the target is made
    status 0 "$Q" run --config "$CFG" --duration 0.5 --csv "$d/t.csv" --events "$d/t.csv.ev" --quiet &&
        [ -L "$d/t.csv" ] && [ "$(readlink "$d/t.csv")" = real/t.csv ] &&
        [ "$(wc -l <"$d/real/t.csv")" = 502 ] || return 1
    # and again over the existing target
    status 0 "$Q" run --config "$CFG" --duration 0.2 --csv "$d/t.csv" --quiet && [ -L "$d/t.csv" ] &&
        [ "$(wc -l <"$d/real/t.csv")" = 202 ] && no_temps "$d"
}

t_summary_full() {
    # status redirects stdout itself: by hand
    local rc
    "$Q" run --config "$CFG" --duration 0.5 --summary json >/dev/full 2>"$T/err"
    rc=$?
    [ "$rc" = 1 ] || { echo "  exit $rc" >&2; return 1; }
    has "writing to stdout failed: No space left on device" "$T/err" &&
        [ "$(wc -l <"$T/err")" = 1 ] || return 1
    "$Q" run --config "$CFG" --duration 0.5 --csv - >/dev/full 2>"$T/err"
    rc=$?
    [ "$rc" = 1 ] && has "stdout failed: No space left on device" "$T/err" || return 1
    "$Q" --help >/dev/full 2>"$T/err"
    rc=$?
    [ "$rc" = 1 ] && has "stdout failed" "$T/err"
}

t_events_full() {
    local d=$T/evfull
    mkdir -p "$d"
    # as root a private full device (see t_dev_null); others cannot replace /dev/full
    local full=/dev/full
    if [ "$(id -u)" = 0 ] && mknod -m 666 "$T/full" c 1 7; then
        full=$T/full
    fi
    status 1 "$Q" run --config "$CFG" --duration 0.5 --csv "$d/a.csv" --events "$full" --quiet &&
        has "$full: cannot write: No space left on device" "$T/err" && [ -c "$full" ] && no_temps "$d"
}

t_file_size_limit() {
    local d=$T/fsize
    mkdir -p "$d"
    (
        ulimit -f 1
        "$Q" run --config "$CFG" --duration 2 --csv "$d/big.csv" >"$T/out" 2>"$T/err"
    )
    local rc=$?
    [ "$rc" = 1 ] || { echo "  exit $rc" >&2; sed 's/^/  | /' "$T/err" >&2; return 1; }
    has "big.csv: cannot write: File too large" "$T/err" &&
        [ -z "$(ls -A "$d")" ] || { echo "  left: $(ls -A "$d")" >&2; return 1; }
    # the run stops there: no summary
    [ ! -s "$T/out" ]
}

t_sigterm() {
    local d=$T/term sig
    for sig in TERM INT; do
        rm -rf "$d" && mkdir -p "$d"
        # a background job ignores SIGINT unless told otherwise: a subshell resets it
        (trap - INT; exec "$Q" run --config "$CFG" --duration 1e5 --csv "$d/long.csv" --quiet) &
        local pid=$!
        local i
        for i in $(seq 100); do
            [ -n "$(ls -A "$d")" ] && break
            sleep 0.05
        done
        [ -n "$(ls -A "$d" | grep '\.tmp$')" ] || { echo "  no temporary file while running" >&2; kill -KILL $pid; return 1; }
        sleep 0.2
        kill -$sig $pid
        wait $pid
        local rc=$?
        local want=$((128 + $(kill -l $sig)))
        [ "$rc" = "$want" ] || { echo "  SIG$sig: exit $rc, wanted $want" >&2; return 1; }
        [ -z "$(ls -A "$d")" ] || { echo "  SIG$sig left: $(ls -A "$d")" >&2; return 1; }
    done
}

t_modes() {
    local d=$T/modes
    mkdir -p "$d"
    (umask 022 && "$Q" run --config "$CFG" --duration 0.1 --csv "$d/a.csv" --quiet) &&
        [ "$(stat -c %a "$d/a.csv")" = 644 ] && [ "$(stat -c %a "$d/a.events.csv")" = 644 ] || {
        echo "  modes $(stat -c '%a %n' "$d"/*)" >&2
        return 1
    }
    (umask 077 && "$Q" run --config "$CFG" --duration 0.1 --csv "$d/b.csv" --quiet) &&
        [ "$(stat -c %a "$d/b.csv")" = 600 ] || return 1
    # a replaced file keeps its mode, whatever the umask
    chmod 664 "$d/a.csv"
    (umask 077 && "$Q" run --config "$CFG" --duration 0.2 --csv "$d/a.csv" --quiet) &&
        [ "$(stat -c %a "$d/a.csv")" = 664 ] && [ "$(wc -l <"$d/a.csv")" = 202 ] || {
        echo "  replaced: $(stat -c '%a %n' "$d/a.csv")" >&2
        return 1
    }
    if [ "$(id -u)" = 0 ]; then
        # and its owner
        chown 1234:2345 "$d/a.csv"
        "$Q" run --config "$CFG" --duration 0.1 --csv "$d/a.csv" --quiet &&
            [ "$(stat -c %u:%g "$d/a.csv")" = 1234:2345 ] || {
            echo "  owner $(stat -c %u:%g "$d/a.csv")" >&2
            return 1
        }
    fi
}

t_read_only() {
    local d=$T/ro
    mkdir -p "$d"
    printf 'keep\n' >"$d/a.csv" && chmod 444 "$d/a.csv"
    status 1 "$Q" run --config "$CFG" --duration 0.1 --csv "$d/a.csv" --quiet &&
        has "a.csv: read-only, not replaced" "$T/err" && [ "$(cat "$d/a.csv")" = keep ] &&
        no_temps "$d"
}

# wait until folder $1 holds a name matching $2 (up to 5 s)
wait_for() {
    local i
    for i in $(seq 100); do
        ls -A "$1" 2>/dev/null | grep -q -- "$2" && return 0
        sleep 0.05
    done
    echo "  nothing like $2 in $1: $(ls -A "$1" 2>/dev/null)" >&2
    return 1
}

# a render of a frame works here (an OSMesa context can be made)
render_ok() {
    [ "$RENDER" = render ] || return 1
    "$Q" render --config "$CFG" --duration 0.01 --size 64x64 --out "$T/probe" --quiet 2>/dev/null
}

t_render_unwritable() {
    [ "$RENDER" = render ] || return 77
    : >"$T/plain"
    status 1 "$Q" render --config "$CFG" --duration 0.2 --out "$T/plain/frames" &&
        [ "$(wc -l <"$T/err")" = 1 ] && has "cannot create folder" "$T/err"
}

t_render_sigterm() {
    render_ok || return 77
    local d=$T/rterm sig
    for sig in TERM INT; do
        rm -rf "$d" && mkdir -p "$d"
        (trap - INT; exec "$Q" render --config "$CFG" --duration 100 --size 320x180 --out "$d" --quiet) &
        local pid=$!
        wait_for "$d" '^frame_000002.png$' || { kill -KILL $pid; return 1; }
        kill -$sig $pid
        wait $pid
        local rc=$?
        [ "$rc" = $((128 + $(kill -l $sig))) ] || { echo "  SIG$sig: exit $rc" >&2; return 1; }
        [ -z "$(ls -A "$d" | grep -v '^frame_[0-9]*\.png$')" ] || {
            echo "  SIG$sig left: $(ls -A "$d" | grep -v '^frame_[0-9]*\.png$')" >&2
            return 1
        }
    done
}

t_video_sigterm() {
    render_ok && command -v ffmpeg >/dev/null || return 77
    local d=$T/vterm
    mkdir -p "$d"
    (exec "$Q" render --config "$CFG" --duration 100 --size 320x180 --video "$d/clip.mp4" --quiet) \
        2>/dev/null &
    local pid=$!
    # at once: ffmpeg may not even have opened the file yet
    wait_for "$d" '\.tmp$' || { kill -KILL $pid; return 1; }
    kill -TERM $pid
    wait $pid
    local rc=$?
    sleep 0.5 # ffmpeg sees the pipe close and ends
    [ "$rc" = 143 ] && [ -z "$(ls -A "$d")" ] || { echo "  exit $rc, left: $(ls -A "$d")" >&2; return 1; }
}

t_render_modes() {
    render_ok || return 77
    local d=$T/rmodes
    (umask 027 && "$Q" render --config "$CFG" --duration 0.01 --size 64x64 --out "$d" --quiet) &&
        [ "$(stat -c %a "$d/frame_000000.png")" = 640 ] || return 1
    chmod 604 "$d/frame_000000.png"
    "$Q" render --config "$CFG" --duration 0.01 --size 64x64 --out "$d" --quiet &&
        [ "$(stat -c %a "$d/frame_000000.png")" = 604 ] || return 1
    command -v ffmpeg >/dev/null || return 0
    (umask 022 && "$Q" render --config "$CFG" --duration 0.2 --size 64x64 --video "$d/c.mp4" --quiet) &&
        [ "$(stat -c %a "$d/c.mp4")" = 644 ]
}

check fifo t_fifo
check dev_null t_dev_null
check symlink t_symlink
check summary_full t_summary_full
check events_full t_events_full
check file_size_limit t_file_size_limit
check sigterm t_sigterm
check modes t_modes
check read_only t_read_only
check render_unwritable t_render_unwritable
check render_sigterm t_render_sigterm
check video_sigterm t_video_sigterm
check render_modes t_render_modes
finish
