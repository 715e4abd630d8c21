# shellcheck shell=sh
# What the dashboard's tmux end-to-end tests share, sourced by each: the script's arguments
# (QUADTETHER CONFIG_YAML) made absolute into BIN and SRC, a skip (exit 77) without tmux, a
# temporary folder DIR removed at exit, a private tmux server (t), the screen of the session
# named PANE, fail/ok and a polling wait. Set PANE (the tmux session's name) and TMP_PREFIX
# (the temporary folder's) before sourcing.
BIN=$1
SRC=$2
# the pane's shell starts in a temporary folder: absolute paths
case $BIN in /*) ;; *) BIN=$(pwd)/$BIN ;; esac
case $SRC in /*) ;; *) SRC=$(pwd)/$SRC ;; esac

if ! command -v tmux >/dev/null 2>&1; then
    echo "skip: tmux is not installed"
    exit 77
fi

DIR=$(mktemp -d "${TMPDIR:-/tmp}/$TMP_PREFIX-XXXXXX") || exit 1
SOCK="$DIR/tmux.sock"
# a private tmux server: nothing of the user's tmux is touched
t() { tmux -S "$SOCK" -f /dev/null "$@"; }
cleanup() {
    t kill-server >/dev/null 2>&1
    rm -rf "$DIR"
}
trap cleanup EXIT
trap 'exit 1' INT TERM HUP

screen() { t capture-pane -p -t "$PANE"; }
fail() {
    echo "FAIL: $*"
    echo "--- screen ---"
    screen 2>/dev/null
    echo "--------------"
    exit 1
}
ok() { echo "ok   $*"; }

# true once the command "$@" succeeds, polling every 50 ms for at most $LIMIT seconds
LIMIT=5
poll() {
    end=$(($(date +%s) + LIMIT + 1))
    while :; do
        if "$@"; then
            return 0
        fi
        if [ "$(date +%s)" -ge "$end" ]; then
            return 1
        fi
        sleep 0.05
    done
}
shows() { screen | grep -Eq -- "$1"; }
lacks() { ! screen | grep -Eq -- "$1"; }
