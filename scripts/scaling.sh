#!/usr/bin/env bash
# The scaling benchmark (`scripts/bench.sh --scaling` runs it): does the cost
# grow only with the work?
#
#   spheres  bench/make_scenes.py's 64 spheres at 1×, 4× and 16× the pixels
#            (`Format` scaled, the same view and 4×4 samples a pixel);
#            work = pixels × samples.
#   mesh     the same torus knot at 200 K, 800 K and 3.2 M quads (written
#            by make_scenes.py's own generator with its rings and segments
#            doubled, then doubled again); work = micropolygons, as
#            `sheen render --stats` counts them.
#
# Each step renders RUNS times (3 by default), shaders compiled from source.
# Printed per step: the work and its ratio to the first step, the median
# wall-clock and CPU (user + system) times and their ratios to the first
# step, the CPU time ratio over the work ratio (the target: at most 1.3;
# steps whose CPU or wall time grew more than 1.3× the work are marked, and
# on a shared machine a wall-time mark with a good CPU ratio means the
# render waited for the cores, not that it did more work), and
# the largest peak resident memory with what it grew by over the first
# step, beside what the step itself adds: the output image (8-bit RGBA,
# 4 bytes a pixel) for spheres, the mesh as the scene holds it (u32 counts
# and indices, f32 points: 32 bytes a quad) for mesh; and the RIB file's
# size, since its text is held for messages while the frame renders.
#
#   scripts/scaling.sh [RUNS]      (SHEEN=path/to/sheen to time another build)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-3}
bench=bench
sheen=${SHEEN:-}
if [ -z "$sheen" ]; then
    cargo build --release -q -p sheen
    sheen="${CARGO_TARGET_DIR:-target}/release/sheen"
fi
sheen=$(realpath "$sheen")
scenes=$(mktemp -d)
trap 'rm -rf "$scenes"' EXIT

# The scenes: spheres with Format scaled, the mesh with a finer knot. The
# knot is make_scenes.py's own, its `nu, nv = 2000, 100` line multiplied.
python3 - "$bench/make_scenes.py" "$scenes" <<'PY'
import sys
src_path, out = sys.argv[1], sys.argv[2]
src = open(src_path).read()
old = "nu, nv = 2000, 100"
assert src.count(old) == 1, "make_scenes.py's knot() changed; update scripts/scaling.sh"
for k in (1, 2, 4):
    ns = {"__name__": "make_scenes", "__file__": src_path}
    exec(compile(src.replace(old, f"nu, nv = {2000 * k}, {100 * k}"), src_path, "exec"), ns)
    lines = ns["spheres"]()
    fmt = lines.index("Format 1280 720 1")
    lines[fmt] = f"Format {1280 * k} {720 * k} 1"
    with open(f"{out}/spheres-{k * k}x.rib", "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(f"{out}/mesh-{k * k}x.rib", "w") as f:
        f.write("\n".join(ns["mesh"]()) + "\n")
PY

median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }

# measure RIB: renders RUNS times; sets wall, cpu (medians), kb (largest
# peak) and mp (micropolygons, from --stats).
measure() {
    local t k user sys
    local walls=() cpus=()
    kb=0
    for _ in $(seq "$runs"); do
        (cd "$scenes" && SHEEN_SHADER_CACHE=off /usr/bin/time -o "$scenes/time" -f '%e %M %U %S' \
            "$sheen" render --quiet --stats "$1" > /dev/null 2> "$scenes/stats") \
            || { echo "$1: render failed" >&2; cat "$scenes/stats" >&2; exit 1; }
        read -r t k user sys < "$scenes/time"
        walls+=("$t")
        cpus+=("$(echo "$user $sys" | awk '{print $1 + $2}')")
        (( k > kb )) && kb=$k
    done
    wall=$(median "${walls[@]}")
    cpu=$(median "${cpus[@]}")
    mp=$(awk '$1 == "micropolygons" {print $2}' "$scenes/stats")
}

printf '%-17s %10s %6s %7s %7s %6s %6s %8s %8s %8s %8s %7s\n' step work "work×" "wall s" "cpu s" "wall×" "cpu×" "cpu×/w×" "peak MB" "grew MB" "adds MB" "rib MB"
for scene in spheres mesh; do
    for k in 1 2 4; do
        measure "$scene-$((k * k))x.rib"
        if [ "$scene" = spheres ]; then
            work=$((1280 * k * 720 * k * 16))
            adds=$((1280 * k * 720 * k * 4))
            what="$((1280 * k))x$((720 * k))"
        else
            work=$mp
            adds=$((200000 * k * k * 32))
            what="$((200 * k * k))K quads"
        fi
        rib=$(stat -c %s "$scenes/$scene-$((k * k))x.rib")
        if [ "$k" = 1 ]; then
            work1=$work wall1=$wall cpu1=$cpu kb1=$kb adds1=$adds
        fi
        awk -v s="$scene $what" -v w="$work" -v w1="$work1" -v t="$wall" -v t1="$wall1" -v c="$cpu" -v c1="$cpu1" \
            -v kb="$kb" -v kb1="$kb1" -v a="$adds" -v a1="$adds1" -v rib="$rib" 'BEGIN {
            wr = w / w1; tr = t / t1; cr = c / c1
            printf "%-17s %10d %6.2f %7.2f %7.2f %6.2f %6.2f %8.2f %8.0f %8.0f %8.0f %7.0f%s\n", s, w, wr, t, c, tr, cr, cr / wr,
                kb / 1024, (kb - kb1) / 1024, (a - a1) / 1048576, rib / 1048576,
                (cr / wr > 1.3 ? "  CPU time grew faster than the work" : "") \
                (tr / wr > 1.3 ? "  wall time grew faster than the work" : "")
        }'
    done
done
