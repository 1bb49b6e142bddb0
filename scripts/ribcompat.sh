#!/usr/bin/env bash
# ribcompat.sh — read every .rib file under a directory with `sheen check`,
# then render it with `sheen render`, and report how each one fared.
#
#   scripts/ribcompat.sh DIR [-t SECONDS] [-k] [-v]
#
# The whole directory is first copied to a scratch directory, and each scene
# is checked and rendered from its own directory in that copy, so the
# relative paths it reads (archives, shaders, textures) work as they would
# beside the original and the images it writes land in the copy, not next to
# the corpus. A scene is classed as
#
#   clean     check and render both exit 0 and print no warning
#   warnings  both exit 0, with warnings
#   errors    either reports an error (exit status 1)
#   panic     either panics (a Rust panic message, or exit status 101)
#   timeout   the render takes longer than the timeout (default 60 s)
#
# Shaders are also looked for in the scene's own directory (SHEEN_SHADERS
# is set to `.` unless it is set already), as on a site whose renderer
# configuration puts `.` in the shader path, as many PRMan and Aqsis
# installations do.
#
# The first error (or the panic message, or the first warning) of each
# non-clean scene is listed. -k keeps the scratch directory (its path is
# printed) so the rendered pictures can be looked at; -v prints the full
# output of every scene that is not clean. SHEEN (default:
# target/release/sheen, else `sheen` on PATH) picks the binary.
set -u
usage() { echo "usage: $0 DIR [-t SECONDS] [-k] [-v]" >&2; exit 2; }
[ $# -ge 1 ] || usage
dir=$1; shift
limit=60; keep=0; verbose=0
while [ $# -gt 0 ]; do
    case $1 in
        -t) [ $# -ge 2 ] || usage; limit=$2; shift 2 ;;
        -k) keep=1; shift ;;
        -v) verbose=1; shift ;;
        *) usage ;;
    esac
done
[ -d "$dir" ] || { echo "$0: $dir is not a directory" >&2; exit 2; }
dir=$(cd "$dir" && pwd)
here=$(cd "$(dirname "$0")/.." && pwd)
sheen=${SHEEN:-}
if [ -z "$sheen" ]; then
    if [ -x "$here/target/release/sheen" ]; then sheen=$here/target/release/sheen
    else sheen=$(command -v sheen) || { echo "no sheen binary: build it or set SHEEN" >&2; exit 2; }
    fi
fi
export SHEEN_SHADERS=${SHEEN_SHADERS-.}
scratch=$(mktemp -d "${TMPDIR:-/tmp}/ribcompat.XXXXXX")
[ $keep -eq 1 ] || trap 'rm -rf "$scratch"' EXIT
cp -R "$dir" "$scratch/tree"

clean=0; warned=0; errored=0; panicked=0; timedout=0; lines=()
first_of() { # the first line of $1 matching the pattern $2, else empty
    printf '%s\n' "$1" | grep -m1 -E "$2"
}
while IFS= read -r -d '' f; do
    rel=${f#"$dir"/}
    work=$scratch/tree/$(dirname "$rel")
    name=$(basename "$f")
    out=$(cd "$work" && RUST_BACKTRACE=0 "$sheen" check "$name" 2>&1); cs=$?
    out2=$(cd "$work" && RUST_BACKTRACE=0 timeout "$limit" "$sheen" render "$name" 2>&1); rs=$?
    all=$(printf '%s\n%s\n' "$out" "$out2")
    panic=$(first_of "$all" "panicked at|^thread '.*' panicked")
    if [ -n "$panic" ] || [ $cs -eq 101 ] || [ $rs -eq 101 ]; then
        panicked=$((panicked + 1)); class=PANIC
        detail=${panic:-"exit status 101"}
        [ -n "$panic" ] && detail="$panic $(printf '%s\n' "$all" | grep -A1 -m1 -E 'panicked at' | tail -n1)"
    elif [ $rs -eq 124 ]; then
        timedout=$((timedout + 1)); class=TIMEOUT; detail="render took longer than ${limit} s"
    elif [ $cs -ne 0 ] || [ $rs -ne 0 ]; then
        errored=$((errored + 1)); class=ERROR
        detail=$(first_of "$all" '(^|: )error')
        [ -n "$detail" ] || detail="exit status check $cs, render $rs: $(printf '%s\n' "$all" | head -n1)"
    elif [ -n "$(first_of "$all" '(^|: )warning')" ]; then
        warned=$((warned + 1)); class=WARN; detail=$(first_of "$all" '(^|: )warning')
    else
        clean=$((clean + 1)); class=""
    fi
    if [ -n "$class" ]; then
        lines+=("$(printf '%-7s %s: %s' "$class" "$rel" "$detail")")
        if [ $verbose -eq 1 ]; then printf '=== %s (%s)\n%s\n' "$rel" "$class" "$all"; fi
    fi
done < <(find "$dir" -name '*.rib' -type f -print0 | sort -z)
total=$((clean + warned + errored + panicked + timedout))
for l in "${lines[@]+"${lines[@]}"}"; do echo "$l"; done
if [ $total -gt 0 ]; then
    echo "$total scenes: $clean clean, $warned warnings only, $errored errors, $panicked panics, $timedout timeouts"
else
    echo "no .rib files under $dir"
fi
[ $keep -eq 1 ] && echo "rendered pictures kept in $scratch"
[ $errored -eq 0 ] && [ $panicked -eq 0 ] && [ $timedout -eq 0 ]
