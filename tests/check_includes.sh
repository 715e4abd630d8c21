#!/bin/bash
# check_includes SRC: the module walls. Every #include in src/ is checked against the table
# below: a module's files include their own headers, the project headers the table lets them
# see, and only the system and third-party headers their row names. A wrong include fails
# here, naming the file, the line and the rule it breaks.
set -u
src=${1:?usage: check_includes.sh SRC}
cd "$src" || exit 2

# the C11 library and libm: all the core may use
c11='assert.h ctype.h errno.h fenv.h float.h inttypes.h limits.h locale.h math.h stdalign.h
     stdarg.h stdatomic.h stdbool.h stddef.h stdint.h stdio.h stdlib.h stdnoreturn.h string.h
     tgmath.h time.h uchar.h wchar.h wctype.h'
# POSIX headers a module with files, processes or threads may use
posix='dirent.h fcntl.h langinfo.h spawn.h strings.h unistd.h sys/stat.h sys/types.h
       sys/wait.h signal.h pthread.h sys/time.h'

# module: the project headers it may include (a folder/ is every header in it). A viewer's
# row names single headers; each of them may itself include only what that row allows (checked
# below, through every include it makes), so an allowed header cannot open a way to the rest.
#   core: libc and libm, and nn/net.h (a controller evaluates a network; nothing in net.h
#         reads a file); immintrin.h for the batch's vector path. nn: libc, libm and the libraries its row names; its loaders read files.
#   io: libc and POSIX only.
#   config: the core's model (it fills a SimDef), io (saving gains, writing outputs) and nn/
#         (it loads the network controller.nn.model names).
#   sim: the core (the thread steps a Sim; capture.h fills snapshots from it).
#   dash, render: sim/snapshot.h (dash also sim/channel.h), core's plain types and events,
#   and these, each for one reason:
#     core/status.h    SimStatus, Tether and the settle bands: a Snapshot carries them
#     core/ctrlview.h  CtrlView, what a controller shows: a Snapshot carries it
#     core/numfmt.h    (dash) a gain is shown in the same shortest form the config file gets
#     config/settings.h  DashSettings, RenderSettings: plain data, no yaml, no functions
#     io/              (render) frames and videos are written through the output registry
#   api: the core, the config and what the config's header includes (nn/): the library's
#        environments (qtapi.h) are a config and a Sim each, stepped through the batch on threads.
#   assure: the config (it lays sampled values over one and finishes it), the core (it flies
#         and judges the flights), io/ and nn/ (what config.h brings); NLopt in falsify.c alone.
#   session: the core, sim/ (a session's commands are the channel's, applied through the
#         command table cmd.h); nn/load.h for the SHA-256 of the embedded texts (hash.c); io/
#         for the YAML quoted scalars it shares with the effective config.
#   verify: the core's network wiring (nnctrl.h, for the vocabularies and the normalisation)
#         and nn/net.h (it bounds and evaluates a Net); pthreads for its split search.
#   reach: closed-loop reachability; ival.h/ival.c its interval arithmetic (libc and libm, and
#         MPFI with MPFR in ival.c alone); the core (the model it bounds, the Sim its sampled
#         flights fly), verify/ (part 1's bounds of the network) and nn/net.h; pthreads.
#   app: everything; it wires the config, the Sim and the viewers together.
declare -A sees=(
    [core]='nn/net.h'
    [nn]=''
    [io]=''
    [config]='core/ io/ nn/'
    [sim]='core/'
    [session]='core/ sim/ io/ nn/load.h nn/net.h'
    [dash]='sim/channel.h sim/snapshot.h core/types.h core/events.h core/status.h
            core/ctrlview.h core/numfmt.h config/settings.h'
    [render]='sim/snapshot.h core/types.h core/events.h core/status.h core/ctrlview.h
              config/settings.h io/'
    [api]='core/ config/ nn/'
    [assure]='core/ config/ io/ nn/'
    [verify]='core/ nn/net.h'
    [reach]='core/ verify/ nn/net.h'
    [app]='core/ io/ config/ sim/ session/ dash/ render/ nn/ assure/ verify/ reach/'
)
# module: the system headers it may include beyond C11
declare -A sys=(
    [core]='immintrin.h'
    [nn]="$posix immintrin.h cpuid.h sleef.h protobuf-c/protobuf-c.h nettle/sha2.h cblas.h"
    [io]="$posix"
    [config]="$posix yaml.h"
    [sim]="$posix"
    [session]="$posix"
    [dash]="$posix curses.h"
    [render]="$posix png.h GL/osmesa.h GL/glcorearb.h"
    [api]="$posix"
    [assure]="$posix nlopt.h"
    [verify]="$posix"
    [reach]="$posix mpfi.h mpfr.h"
    [app]="$posix"
)
# third-party headers that belong to one file of their module (the walls inside a module)
declare -A only_in=(
    [yaml.h]='config/config.c'
    [protobuf-c/protobuf-c.h]='nn/onnx.c'
    [nettle/sha2.h]='nn/load.c'
    [sleef.h]='nn/kernels.c'
    [nlopt.h]='assure/falsify.c'
    [mpfi.h]='reach/ival.c'
    [mpfr.h]='reach/ival.c'
    [curses.h]='dash/term.c'
    [png.h]='render/pngio.c'
    [GL/osmesa.h]='render/gl_osmesa.c'
    [GL/glcorearb.h]='render/gl_api.h'
)
# headers generated in the build folder, and the one file that includes each
declare -A generated=(
    [onnx.pb-c.h]='nn/onnx.c'
)

fail=0
# may module $1 include project header $2 (as written, "dir/name.h")?
allowed() { # mod header
    local s
    [[ ${2%%/*} == "$1" ]] && return 0
    for s in ${sees[$1]}; do
        [[ $s == */ && $2 == "$s"* ]] && return 0
        [[ $s == "$2" ]] && return 0
    done
    return 1
}
word_in() { # word list...
    local w=$1 x
    shift
    for x in $*; do [[ $x == "$w" ]] && return 0; done
    return 1
}
while IFS= read -r -d '' f; do
    mod=${f%%/*}
    [[ -v "sees[$mod]" ]] || { echo "$f: module '$mod' has no row in check_includes.sh"; fail=1; continue; }
    n=0
    while IFS= read -r line; do
        n=$((n + 1))
        [[ $line =~ ^[[:space:]]*#[[:space:]]*include[[:space:]]*([\"\<])([^\"\>]+)[\"\>] ]] || continue
        kind=${BASH_REMATCH[1]} h=${BASH_REMATCH[2]}
        if [[ $kind == '"' ]]; then
            if [[ $h != */* ]]; then
                [[ -f $mod/$h ]] && continue
                [[ -v "generated[$h]" && ${generated[$h]} == "$f" ]] && continue
                echo "$f:$n: \"$h\" is not a header of $mod/"
                fail=1
                continue
            fi
            if ! allowed "$mod" "$h"; then
                echo "$f:$n: $mod/ may not include \"$h\" (it sees: $(echo ${sees[$mod]:-only itself}))"
                fail=1
            fi
        else
            if ! word_in "$h" $c11 && ! word_in "$h" ${sys[$mod]}; then
                echo "$f:$n: $mod/ may not include <$h> (C11 and: $(echo ${sys[$mod]:-nothing else}))"
                fail=1
            elif [[ -v "only_in[$h]" ]] && ! word_in "$f" ${only_in[$h]}; then
                echo "$f:$n: <$h> belongs to ${only_in[$h]} alone"
                fail=1
            fi
        fi
    done <"$f"
done < <(find . -name '*.[ch]' -printf '%P\0' | sort -z)
# the single headers a row names: what they include, and what that includes, on to the end,
# must be allowed to the row's module too
for mod in "${!sees[@]}"; do
    todo=()
    for s in ${sees[$mod]}; do
        [[ $s == */ ]] || todo+=("$s")
    done
    declare -A seen=()
    while ((${#todo[@]})); do
        h=${todo[0]}
        todo=("${todo[@]:1}")
        [[ -v "seen[$h]" ]] && continue
        seen[$h]=1
        [[ -f $h ]] || { echo "check_includes.sh: $mod's row names $h, which does not exist"; fail=1; continue; }
        while IFS= read -r inc; do
            [[ $inc == */* ]] || inc=${h%%/*}/$inc
            if ! allowed "$mod" "$inc"; then
                echo "$h includes \"$inc\", which $mod/ may not see (through $mod's row)"
                fail=1
            elif [[ ${inc%%/*} != "$mod" ]]; then
                todo+=("$inc")
            fi
        done < <(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$h")
    done
    unset seen
done
((fail)) && exit 1
echo "check_includes: every include within its module's walls"
