#!/usr/bin/env bash
# Renders the benchmark scenes that bench/make_scenes.py writes RUNS times
# each (3 by default) with the release build and prints, per scene, the median
# wall-clock time, the median CPU time (user + system: what a loaded machine
# changes least) and the largest peak memory. Shaders are compiled from
# source on every run (the shader cache is off), as the targets require.
# A fifth scene, `textured`, is `displaced` with its noise surface replaced
# by `paintedplastic` reading a 1024×1024 mip-mapped texture (made once with
# `sheen txmake` before the timing): the cost of texture lookups in a frame.
# `blur_still` is `blur` without motion or lens (the ratio of the two is
# what blur and depth of field cost).
# The ray-traced scenes (`occlusion`, `mirror`) also get one `--stats` run,
# whose rays and rays per second of tracing CPU time (one core's rate)
# are printed after the table.
#
#   scripts/bench.sh [RUNS]        (SHEEN=path/to/sheen to time another build)
#   scripts/bench.sh --scaling [RUNS]   the scaling benchmark, scripts/scaling.sh
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = --scaling ]; then
    shift
    exec scripts/scaling.sh "$@"
fi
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
python3 "$bench/make_scenes.py" "$scenes" > /dev/null
python3 - "$scenes/grid.png" <<'PY'
import struct, sys, zlib
n = 1024
rows = b"".join(
    b"\0" + bytes(v for x in range(n) for v in ((x * 7) & 255, (y * 5) & 255, ((x ^ y) & 64) * 3))
    for y in range(n))
chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))
with open(sys.argv[1], "wb") as f:
    f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", n, n, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(rows, 6)) + chunk(b"IEND", b""))
PY
"$sheen" txmake "$scenes/grid.png" "$scenes/grid.tx" > /dev/null
sed -e 's/Surface "marbleprobe"/Surface "paintedplastic" "texturename" "grid.tx"/' \
    -e 's/displaced\.tif/textured.tif/' "$scenes/displaced.rib" > "$scenes/textured.rib"
# `blur_still`: the `blur` frame still and sharp (no Shutter, no
# DepthOfField, each sphere where it is at shutter open), what blur and
# depth of field are measured against.
python3 - "$scenes/blur.rib" "$scenes/blur_still.rib" <<'PY'
import re, sys
rib = open(sys.argv[1]).read()
rib = re.sub(r"^(Shutter|DepthOfField) .*\n", "", rib, flags=re.M)
rib = re.sub(r"MotionBegin \[[^]]*\]\n(.*\n)(.*\n)*?MotionEnd\n", r"\1", rib)
open(sys.argv[2], "w").write(rib.replace("blur.tif", "blur_still.tif"))
PY
printf '%-10s %10s %10s %10s   %s\n' scene "median s" "cpu s" "peak MB" "runs (s)"
for scene in spheres mesh hair displaced textured blur blur_still occlusion mirror; do
    times=()
    cpus=()
    peak=0
    for _ in $(seq "$runs"); do
        if (cd "$scenes" && SHEEN_SHADER_CACHE=off /usr/bin/time -o "$scenes/time" -f '%e %M %U %S' \
            "$sheen" render --quiet "$scene.rib" > /dev/null 2>&1); then
            read -r t kb user sys < "$scenes/time"
            cpus+=("$(echo "$user $sys" | awk '{print $1 + $2}')")
        else
            t=fail
            kb=0
        fi
        times+=("$t")
        (( kb > peak )) && peak=$kb
    done
    median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
    printf '%-10s %10s %10s %10.0f   %s\n' "$scene" "$(median "${times[@]}")" "$(median "${cpus[@]:-0}")" \
        "$((peak / 1024))" "${times[*]}"
done
for scene in occlusion mirror; do
    line=$(cd "$scenes" && SHEEN_SHADER_CACHE=off "$sheen" render --quiet --stats "$scene.rib" 2>&1 | grep -E '^rays ' || true)
    printf '%-10s %s\n' "$scene" "${line:-no ray statistics}"
done
