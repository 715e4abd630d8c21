# The shell tests' harness, sourced by test_cli.sh and test_outputs.sh: a private temporary
# folder $T, check NAME CMD... (ok / FAIL / skip on 77), status, has and one_line assertions,
# and finish for the last line and the exit status.
T=$(mktemp -d "/tmp/qt-${QT_TEST_NAME:-sh}-XXXXXX")
trap 'chmod -R u+w "$T"; rm -rf "$T"' EXIT
passed=0
failed=0
skipped=0

check() { # name, then a command that must succeed (or return 77 to skip)
    local name=$1
    shift
    "$@"
    local rc=$?
    if [ "$rc" = 0 ]; then
        passed=$((passed + 1))
        echo "ok   $name" >&2
    elif [ "$rc" = 77 ]; then
        skipped=$((skipped + 1))
        echo "skip $name" >&2
    else
        failed=$((failed + 1))
        echo "FAIL $name" >&2
    fi
}

# status CODE CMD...: CMD exits with CODE (its stderr in $T/err, stdout in $T/out)
status() {
    local want=$1
    shift
    "$@" >"$T/out" 2>"$T/err"
    local got=$?
    if [ "$got" != "$want" ]; then
        echo "  exit $got, wanted $want: $*" >&2
        sed 's/^/  | /' "$T/err" >&2
        return 1
    fi
}

has() { grep -q -- "$1" "$2" || { echo "  '$1' not in $2:" >&2; sed 's/^/  | /' "$2" | head -20 >&2; return 1; }; }
one_line() { [ "$(wc -l <"$1")" = 1 ] || { echo "  not one line:" >&2; cat "$1" >&2; return 1; }; }

# the summary line and the exit status of the whole script
finish() {
    echo "$passed passed, $failed failed, $skipped skipped" >&2
    [ "$failed" = 0 ]
}
