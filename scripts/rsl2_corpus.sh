#!/bin/sh
# The RSL 2.0 compatibility count of docs/rsl2.md: every `.sl` file at the
# head of the mirrored public repositories (the directory MIRRORS names,
# each a bare clone in NAME/repo) that uses RSL 2.0 — a class, a struct,
# a `shader` variable, getshader(s)/getlight(s)/getvar, push/resize — is
# checked with `sheen check`, with every directory of its own repository
# that holds a header as an include directory. Prints one line per file,
# "ok" or the first error, then the count.
#   MIRRORS=DIR scripts/rsl2_corpus.sh [path/to/sheen]
set -u
SHEEN=$(realpath "${1:-target/release/sheen}")
MIRRORS=${MIRRORS:?set MIRRORS to the directory of mirrored repositories}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
PATTERN='\bgetshaders?\s*\(|\bgetlights?\s*\(|\bgetvar\s*\(|^\s*(public\s+)?shader\s+[A-Za-z_]+\s*(\[|;|=)|^\s*class\s+[A-Za-z_]+\s*\(|\bresize\s*\(|\bpush\s*\(|^\s*struct\s+[A-Za-z_]+'
total=0; ok=0
for repo in "$MIRRORS"/*/repo; do
    name=$(basename "$(dirname "$repo")")
    files=$(git --git-dir="$repo" grep -l -E "$PATTERN" HEAD -- '*.sl' 2>/dev/null | sed 's/^HEAD://')
    [ -n "$files" ] || continue
    mkdir -p "$WORK/$name"
    # Only the shaders and headers (the mirrors may lack other blobs).
    git --git-dir="$repo" ls-tree -r --name-only HEAD | grep -E '\.(sl|h)$' | while read -r p; do
        mkdir -p "$WORK/$name/$(dirname "$p")"
        git --git-dir="$repo" show "HEAD:$p" >"$WORK/$name/$p" 2>/dev/null
    done
    incs=$(cd "$WORK/$name" && find . -name '*.h' -exec dirname {} \; | sort -u | sed "s|^|-I $WORK/$name/|")
    for f in $files; do
        total=$((total + 1))
        # shellcheck disable=SC2086
        out=$(cd "$WORK/$name/$(dirname "$f")" && SHEEN_SHADER_CACHE=off "$SHEEN" check $incs "$(basename "$f")" 2>&1)
        if [ $? -eq 0 ]; then
            ok=$((ok + 1)); echo "ok    $name/$f"
        else
            echo "FAIL  $name/$f: $(echo "$out" | grep -m1 '^error')"
        fi
    done
done
echo "$ok of $total compile"
