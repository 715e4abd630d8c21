#!/bin/bash
# Campaigns and falsification end to end: the same rows for any --jobs and --shard, merge
# equal to one run, the worst flight replayed by run, every refusal, and falsify's search.
#   test_campaign.sh QUADTETHER SOURCE_DIR [nlopt]
set -u
Q=$1
SRC=$2
NLOPT=${3:-}
CFG=$SRC/config.yaml
QT_TEST_NAME=campaign
# shellcheck source=../cli_lib.sh
. "$(dirname "$0")/../cli_lib.sh"

# a short gust campaign: the gust at 10 s, the swing's peak before 13 s
camp() { # out, then more options
    local out=$1
    shift
    "$Q" campaign --config "$CFG" --scenario gust --set sim.duration=14 --seed 7 --runs 6 \
        --vary 'disturbances.gusts[0].x=uniform(7,10)' \
        --vary 'disturbances.gusts[0].duration=uniform(1.5,4)' --out "$out" "$@"
}

# summary.json without its wall-time lines
steady() { grep -v -e '"wall_s"' -e '"runs_per_second"' "$1"; }

t_jobs() {
    status 0 camp "$T/j1" --jobs 1 && status 0 camp "$T/j2" --jobs 2 || return 1
    cmp "$T/j1/runs.csv" "$T/j2/runs.csv" || return 1
    [ "$(grep -c '^[0-9]' "$T/j1/runs.csv")" = 6 ] || return 1
    head -1 "$T/j1/runs.csv" | grep -q '^# quadtether campaign runs 1, config [0-9a-f]*, runs 6, seed 7, shard 1/1$'
}

t_shards_merge() {
    status 0 camp "$T/one" --jobs 2 || return 1
    for k in 1 2 3; do
        status 0 camp "$T/s$k" --shard $k/3 --jobs 1 || return 1
    done
    [ "$(grep -c '^[0-9]' "$T/s2/runs.csv")" = 2 ] || return 1
    status 0 "$Q" campaign merge "$T/s3" "$T/s1" "$T/s2" --out "$T/merged" || return 1
    cmp "$T/one/runs.csv" "$T/merged/runs.csv" || return 1
    diff <(steady "$T/one/summary.json") <(steady "$T/merged/summary.json") || return 1
    local n=0
    for f in "$T"/one/worst_*.yaml; do
        cmp "$f" "$T/merged/$(basename "$f")" || return 1
        n=$((n + 1))
    done
    [ "$n" -ge 1 ] && [ "$(ls "$T"/merged/worst_*.yaml | wc -l)" = "$n" ]
}

t_worst_replays() {
    status 0 camp "$T/w" --summary json || return 1
    has '"all_safe": false' "$T/out" && [ -f "$T/w/worst_swing_limit.yaml" ] || return 1
    local run
    run=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["rules"]["swing_limit"]["worst_run"])' "$T/w/summary.json")
    status 0 "$Q" run --config "$CFG" --scenario "$T/w/worst_swing_limit.yaml" --summary json ||
        return 1
    python3 - "$T/w/runs.csv" "$run" "$T/out" <<'PY'
import csv, json, sys
rows = [l for l in open(sys.argv[1]) if not l.startswith('#')]
row = [r for r in csv.DictReader(rows) if r['index'] == sys.argv[2]][0]
s = json.load(open(sys.argv[3]))
ok = (float(row['max_tension']) == s['tension']['max']
      and float(row['max_swing']) == s['safety']['swing_limit']['worst']
      and int(row['swing_limit_violations']) == s['safety']['swing_limit']['count'])
if not ok:
    print('  runs.csv', row, 'run', s['tension'], s['safety']['swing_limit'], file=sys.stderr)
sys.exit(0 if ok else 1)
PY
}

t_rerun_drops_stale() {
    status 0 camp "$T/r" && [ -f "$T/r/worst_swing_limit.yaml" ] || return 1
    # gentle gusts break nothing: the old overlay goes
    status 0 "$Q" campaign --config "$CFG" --scenario gust --set sim.duration=14 --runs 2 \
        --vary 'disturbances.gusts[0].x=uniform(0,1)' --out "$T/r" --summary json &&
        has '"all_safe": true' "$T/out" && [ ! -e "$T/r/worst_swing_limit.yaml" ]
}

# refused: one line naming what is wrong, exit 2, no output folder
# has, the text taken as it is (messages hold [N] and parentheses)
hasf() { grep -qF -- "$1" "$2" || { echo "  '$1' not in $2:" >&2; sed 's/^/  | /' "$2" >&2; return 1; }; }

refused() { # message, then the arguments after campaign
    local msg=$1
    shift
    status 2 "$Q" campaign --config "$CFG" --runs 3 --out "$T/no" "$@" && one_line "$T/err" &&
        hasf "$msg" "$T/err" && [ ! -e "$T/no" ]
}

t_refusals() {
    refused 'model.nope: not a numeric key' --vary 'model.nope=uniform(0,1)' &&
        refused 'unknown distribution' --vary 'model.m_p=beta(1,2)' &&
        refused 'expected a number inside' --vary 'model.m_p=uniform(a,1)' &&
        refused 'a range with a > b' --vary 'model.m_p=uniform(2,1)' &&
        refused 'controller.type: not a numeric key' --vary 'controller.type=choice(1,2)' &&
        refused 'scenario.name: not a numeric key' --vary 'scenario.name=uniform(0,1)' &&
        refused 'no such item' --vary 'disturbances.gusts[3].x=uniform(0,1)' &&
        refused 'model.m_p=range(0.3,1): range(a,b) is the box falsify searches' \
            --vary 'model.m_p=range(0.3,1)' &&
        refused '--shard: expected K/N with 1 <= K <= N' --shard 4/3 &&
        refused '--shard: expected K/N' --shard 0/3 &&
        refused '--shard: expected K/N' --shard 3 &&
        refused '--runs: expected 1 to' --runs 0 &&
        refused '--jobs: expected 1 to 1024' --jobs 0 &&
        refused 'unknown key' --set model.nope=1 &&
        status 2 "$Q" campaign --config "$CFG" --out "$T/no" && has '--runs N is needed' "$T/err" &&
        [ ! -e "$T/no" ]
}

t_config_section() {
    cat >"$T/camp.yaml" <<'YAML'
campaign:
  runs: 6
  seed: 7
  vary:
    - disturbances.gusts[0].x=uniform(7,10)
    - disturbances.gusts[0].duration=uniform(1.5,4)
YAML
    status 0 camp "$T/cl" && status 0 "$Q" campaign --config "$CFG" --scenario gust \
        --scenario "$T/camp.yaml" --set sim.duration=14 --out "$T/cs" || return 1
    # the same flights; the first line's hash differs, the config holding the section
    diff <(tail -n +2 "$T/cl/runs.csv") <(tail -n +2 "$T/cs/runs.csv") || return 1
    # the same as a flow list on the command line, its items quoted
    status 0 "$Q" campaign --config "$CFG" --scenario gust --set sim.duration=14 \
        --set campaign.runs=6 --set campaign.seed=7 --set 'campaign.vary=["disturbances.gusts[0].x=uniform(7,10)", "disturbances.gusts[0].duration=uniform(1.5,4)"]' \
        --out "$T/cf" || return 1
    diff <(tail -n +2 "$T/cl/runs.csv") <(tail -n +2 "$T/cf/runs.csv") || return 1
    # the effective config writes the list back: the worst flight's overlay holds it, and a
    # campaign over that overlay samples the same keys
    grep -qF 'vary: ["disturbances.gusts[0].x=uniform(7,10)", "disturbances.gusts[0].duration=uniform(1.5,4)"]' \
        "$T/cs/worst_swing_limit.yaml" || return 1
    status 0 "$Q" campaign --config "$CFG" --scenario "$T/cs/worst_swing_limit.yaml" \
        --out "$T/cw" || return 1
    diff <(tail -n +2 "$T/cl/runs.csv") <(tail -n +2 "$T/cw/runs.csv") || return 1
    refused '--set campaign.vary=["model.m_p=uniform(2,1)"]: campaign.vary[0]: model.m_p=uniform(2,1): a range with a > b' \
        --set 'campaign.vary=["model.m_p=uniform(2,1)"]' || return 1
    # a flow list's comma ends an unquoted item
    refused "campaign.vary[0]: model.m_p=uniform(0.3: no ')': in a [flow, list] quote each item" \
        --set 'campaign.vary=[model.m_p=uniform(0.3,0.7)]' || return 1
    refused 'campaign.vary[0]: model.m_p=range(0.3,0.7): range(a,b) is the box falsify searches' \
        --set 'campaign.vary=["model.m_p=range(0.3,0.7)"]' || return 1
    # from a file: where it is, the item's line
    printf 'campaign:\n  vary:\n    - model.m_p=uniform(0.3,0.7)\n    - model.q=uniform(0,1)\n' \
        >"$T/bad.yaml"
    refused "$T/bad.yaml:4:7: campaign.vary[1]: model.q=uniform(0,1): model.q: not a numeric key" \
        --scenario "$T/bad.yaml" || return 1
    # every command reads the config strictly
    status 2 "$Q" run --config "$CFG" --scenario "$T/bad.yaml" && one_line "$T/err" &&
        hasf "$T/bad.yaml:4:7: campaign.vary[1]" "$T/err" || return 1
    # an item whose list entry does not exist: the list's place and the item
    printf 'campaign:\n  vary: ["disturbances.gusts[3].x=uniform(0,1)"]\n' >"$T/bad.yaml"
    refused "$T/bad.yaml:2:9: campaign.vary[0]: disturbances.gusts[3].x=uniform(0,1): " \
        --scenario "$T/bad.yaml" && has 'no such item' "$T/err" || return 1
    # the old "A; B" string is refused, not read as one item
    printf 'campaign:\n  vary: "model.m_p=uniform(0.3,0.7); model.d=uniform(1,2)"\n' >"$T/bad.yaml"
    refused "$T/bad.yaml:2:9: campaign.vary: expected a list, one item a line (- ITEM) or [\"ITEM\", ...], got one string" \
        --scenario "$T/bad.yaml"
}

# a config that never sets campaign.seed: its campaign uses sim.seed, and so does a campaign
# on its effective config; a worst overlay holds the seed its campaign used (here --seed 7)
t_effective_seed() {
    local vary=(--vary 'disturbances.gusts[0].x=uniform(7,10)'
        --vary 'disturbances.gusts[0].duration=uniform(1.5,4)')
    local over=(--config "$CFG" --scenario gust --set sim.duration=14 --set sim.seed=5)
    status 0 "$Q" campaign "${over[@]}" --runs 4 "${vary[@]}" --out "$T/e1" &&
        status 0 "$Q" run "${over[@]}" --save-config "$T/eff.yaml" || return 1
    sed -n '/^campaign:/,$p' "$T/eff.yaml" | grep -q '^  seed: 5$' || return 1
    status 0 "$Q" campaign --config "$T/eff.yaml" --runs 4 "${vary[@]}" --out "$T/e2" || return 1
    diff <(tail -n +2 "$T/e1/runs.csv") <(tail -n +2 "$T/e2/runs.csv") || return 1
    head -1 "$T/e2/runs.csv" | grep -q ', seed 5, ' || return 1
    status 0 camp "$T/e3" &&
        sed -n '/^campaign:/,$p' "$T/e3/worst_swing_limit.yaml" | grep -q '^  seed: 7$' || return 1
    status 0 "$Q" campaign --config "$CFG" --scenario "$T/e3/worst_swing_limit.yaml" --runs 6 \
        "${vary[@]}" --out "$T/e4" || return 1
    diff <(tail -n +2 "$T/e3/runs.csv") <(tail -n +2 "$T/e4/runs.csv")
}

t_merge_refusals() {
    status 0 camp "$T/m1" --shard 1/2 && status 0 camp "$T/m2" --shard 2/2 || return 1
    status 0 camp "$T/other" --shard 2/2 --set model.m_p=0.6 || return 1
    status 2 "$Q" campaign merge "$T/m1" "$T/other" --out "$T/no" && one_line "$T/err" &&
        has 'from a different campaign' "$T/err" && [ ! -e "$T/no" ] || return 1
    status 2 "$Q" campaign merge "$T/m1" --out "$T/no" && has 'shard 2/2 is missing' "$T/err" &&
        [ ! -e "$T/no" ] || return 1
    status 2 "$Q" campaign merge "$T/m1" "$T/m1" --out "$T/no" && has 'is also in' "$T/err" ||
        return 1
    status 2 "$Q" campaign merge "$T/nowhere" --out "$T/no" && has 'cannot read' "$T/err" &&
        [ ! -e "$T/no" ] || return 1
    status 0 "$Q" campaign merge "$T/m2" "$T/m1" --out "$T/mm"
}

check jobs_invariance t_jobs
check shards_merge_equal_one_run t_shards_merge
check worst_overlay_replays t_worst_replays
check rerun_drops_stale_overlay t_rerun_drops_stale
check refusals t_refusals
check merge_refusals t_merge_refusals
check config_section t_config_section
check effective_seed t_effective_seed
fals() { # out, then more options
    local out=$1
    shift
    "$Q" falsify --config "$CFG" --scenario gust --set sim.duration=14 --out "$out" \
        --vary 'disturbances.gusts[0].x=range(0,10)' \
        --vary 'disturbances.gusts[0].duration=range(0.5,4)' "$@"
}

t_falsify_finds() {
    [ "$NLOPT" = nlopt ] || return 77
    status 0 fals "$T/f" --budget 300 --seed 3 --summary json && has '"found": true' "$T/out" ||
        return 1
    [ -f "$T/f/counterexample.yaml" ] && head -1 "$T/f/search.csv" | grep -q '^sim,phase,' ||
        return 1
    local sims
    sims=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["sims"])' "$T/out")
    [ "$(($(wc -l <"$T/f/search.csv") - 1))" = "$sims" ] || return 1
    # the overlay replays the broken flight
    status 0 "$Q" run --config "$CFG" --scenario "$T/f/counterexample.yaml" --summary json &&
        python3 -c 'import json,sys; sys.exit(json.load(open(sys.argv[1]))["safety"]["swing_limit"]["count"] < 1)' "$T/out"
}

t_falsify_none() {
    [ "$NLOPT" = nlopt ] || return 77
    # gentle gusts cannot break the swing limit: the budget ends the search, exit 0
    status 0 "$Q" falsify --config "$CFG" --scenario gust --set sim.duration=14 --out "$T/g" \
        --vary 'disturbances.gusts[0].x=range(0,2)' --budget 12 --summary json &&
        has '"found": false' "$T/out" && has '"sims": 12' "$T/out" &&
        [ ! -e "$T/g/counterexample.yaml" ]
}

t_falsify_refusals() {
    [ "$NLOPT" = nlopt ] || return 77
    local a=(--config "$CFG" --out "$T/no")
    status 2 "$Q" falsify "${a[@]}" --vary 'model.m_p=uniform(0.1,1)' && one_line "$T/err" &&
        has 'give range(a,b)' "$T/err" || return 1
    status 2 "$Q" falsify "${a[@]}" --vary 'model.m_p=range(1,0.1)' && has 'a > b' "$T/err" ||
        return 1
    status 2 "$Q" falsify "${a[@]}" --vary 'model.m_p=range(0.1,1)' --rule nope &&
        has "no rule 'nope'" "$T/err" || return 1
    status 2 "$Q" falsify "${a[@]}" && has 'give the box' "$T/err" || return 1
    status 2 "$Q" falsify "${a[@]}" --vary 'model.m_p=range(0.1,1)' --budget 0 &&
        has 'expected 1 to' "$T/err" && [ ! -e "$T/no" ]
}

check falsify_finds_gust t_falsify_finds
check falsify_budget_ends t_falsify_none
check falsify_refusals t_falsify_refusals
finish
