#!/bin/bash
# render --reach DIR through the binary: a good enclosure is drawn and summed up; every bad
# one is refused with one line naming the file and line, exit 2, and nothing written.
#   test_reach_cli.sh QUADTETHER SOURCE_DIR
set -u
Q=$1
SRC=$2
GOOD=$SRC/tests/render/data/reach_swing
QT_TEST_NAME=reach
# shellcheck source=../cli_lib.sh
. "$SRC/tests/cli_lib.sh"

small=(--config "$SRC/config.yaml" --scenario swing --duration 0.5 --fps 4 --size 320x180 --quiet)

t_good() {
    status 0 "$Q" render --config "$SRC/config.yaml" --scenario swing --duration 0.5 --fps 4 \
        --size 320x180 --out "$T/good" --reach "$GOOD" &&
        has "enclosure: 100 rows, t = 0 .. 2 s" "$T/out" &&
        [ "$(ls "$T/good" | wc -l)" = 3 ]
}

# bad NAME WANT: a copy of the sample changed by the stdin sed script is refused
bad() {
    local name=$1 want=$2
    mkdir -p "$T/$name"
    sed -f /dev/stdin "$GOOD/reach.csv" >"$T/$name/reach.csv"
    refused "$T/$name" "$want"
}

# refused DIR WANT: render --reach DIR exits 2 with one line holding WANT, writes nothing
refused() {
    local out=$T/out-$RANDOM
    status 2 "$Q" render "${small[@]}" --out "$out" --reach "$1" && one_line "$T/err" &&
        has "$2" "$T/err" && [ ! -e "$out" ] || { echo "  ($1)" >&2; return 1; }
}

t_missing_folder() { refused "$T/nowhere" "$T/nowhere: no such folder"; }
t_not_a_folder() { refused "$GOOD/reach.csv" "reach.csv: not a folder"; }
t_missing_file() { mkdir -p "$T/empty" && refused "$T/empty" "$T/empty/reach.csv: No such file"; }
t_first_line() { echo '1s/v1/v2/' | bad first "first/reach.csv:1: expected the first line '# quadtether reach v1'"; }
t_header() { echo '2s/q_hi/Q_hi/' | bad header "header/reach.csv:2: expected the header 't0,t1,x_q_lo,"; }
t_non_numeric() { echo '7s/^\([^,]*,[^,]*,[^,]*\),[^,]*/\1,abc/' | bad nonnum "nonnum/reach.csv:7: x_q_hi: expected a finite number, got 'abc'"; }
t_nan() { echo '9s/,[^,]*$/,nan/' | bad nan "nan/reach.csv:9: q_hi: expected a finite number, got 'nan'"; }
t_short_row() { echo '5s/,[^,]*$//' | bad short "short/reach.csv:5: expected 14 values, found 13"; }
t_t0_t1() { echo '4s/^\([^,]*\),[^,]*/\1,\1/' | bad t0t1 "t0t1/reach.csv:4: t0 = 0.02 is not before t1 = 0.02"; }
t_lo_hi() { echo '6s/^\([^,]*,[^,]*,[^,]*,[^,]*\),[^,]*,[^,]*/\1,9,8/' | bad lohi "lohi/reach.csv:6: z_q_lo = 9 is above z_q_hi = 8"; }
t_order() { echo '8{h;d};9G' | bad order "order/reach.csv:8: t0 = 0.12 is after a gap from the previous row's t1 = 0.10000000000000001"; }
t_backwards() { echo '11s/^0.16,/0.1,/' | bad back "back/reach.csv:11: t0 = 0.10000000000000001 is before the previous row's t1 = 0.16"; }
t_no_rows() { echo '3,$d' | bad norows "norows/reach.csv:3: no rows after the header"; }
t_truncated() {
    mkdir -p "$T/trunc" && head -c -40 "$GOOD/reach.csv" >"$T/trunc/reach.csv" &&
        refused "$T/trunc" "trunc/reach.csv:102: the last line has no newline (the file is truncated?)"
}

check good t_good
check missing_folder t_missing_folder
check not_a_folder t_not_a_folder
check missing_file t_missing_file
check first_line t_first_line
check header t_header
check non_numeric t_non_numeric
check nan t_nan
check short_row t_short_row
check t0_not_before_t1 t_t0_t1
check lo_above_hi t_lo_hi
check rows_out_of_order t_order
check rows_backwards t_backwards
check no_rows t_no_rows
check truncated t_truncated
finish
