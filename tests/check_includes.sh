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

# module: the project headers it may include (a folder/ is every header in it)
declare -A sees=(
    [core]=''
    [io]=''
    [config]='core/ io/'
    [sim]='core/'
    [dash]='sim/channel.h sim/snapshot.h core/types.h core/events.h core/pid.h core/ctrlview.h
            core/numfmt.h config/settings.h'
    [render]='sim/snapshot.h core/types.h core/events.h core/pid.h core/ctrlview.h
              core/numfmt.h config/settings.h io/'
    [app]='core/ io/ config/ sim/ dash/ render/'
)
# module: the system headers it may include beyond C11
declare -A sys=(
    [core]=''
    [io]="$posix"
    [config]="$posix yaml.h"
    [sim]="$posix"
    [dash]="$posix curses.h"
    [render]="$posix png.h GL/osmesa.h GL/glcorearb.h"
    [app]="$posix"
)
# third-party headers that belong to one file of their module (the walls inside a module)
declare -A only_in=(
    [yaml.h]='config/config.c'
    [curses.h]='dash/term.c'
    [png.h]='render/pngio.c'
    [GL/osmesa.h]='render/gl_osmesa.c'
    [GL/glcorearb.h]='render/gl_api.h'
)

fail=0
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
                echo "$f:$n: \"$h\" is not a header of $mod/"
                fail=1
                continue
            fi
            ok=1
            [[ ${h%%/*} == "$mod" ]] && ok=0
            for s in ${sees[$mod]}; do
                [[ $s == */ && $h == "$s"* ]] && ok=0
                [[ $s == "$h" ]] && ok=0
            done
            if ((ok)); then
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
((fail)) && exit 1
echo "check_includes: every include within its module's walls"
