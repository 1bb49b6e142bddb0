#!/usr/bin/env python3
"""tile_scaling.py [--runs N] [--sheen PATH] — what splitting a frame into tiles costs.

Renders the bench `spheres` scene (1280x720, 4x4 samples) whole and as
1x1, 2x2, 4x4 and 8x8 tiles, every task on one thread, and stitches the
tiles; prints per split the CPU time summed over the tasks (user + system,
from getrusage of the children, so other work on the machine counts only
through the caches it shares), the stitch's CPU time, the frame's pixels
per CPU second, the overhead against the whole render, and the wall time
N machines would take if each ran its share of the tiles (total / N plus
one tile's own time). Median of N alternated runs (3 by default). Checks
that every stitched frame is the whole render byte for byte.
"""
import argparse, os, resource, shutil, subprocess, sys, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def cpu_of(cmd, cwd):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(cmd, cwd=cwd, check=True, stdout=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--sheen", default=os.path.join(HERE, "..", "target", "release", "sheen"))
    a = ap.parse_args()
    sheen = os.path.abspath(a.sheen)
    work = tempfile.mkdtemp(prefix="sheen-tiles-")
    try:
        gen = os.path.join(HERE, "..", "bench", "make_scenes.py")
        subprocess.run([sys.executable, gen, work], check=True, stdout=subprocess.DEVNULL)
        env_cache = os.path.join(work, "cache")
        os.environ["SHEEN_SHADER_CACHE"] = env_cache
        subprocess.run([sheen, "render", "-q", "spheres.rib"], cwd=work, check=True)  # fills the cache
        os.rename(os.path.join(work, "spheres.tif"), os.path.join(work, "whole.tif"))
        whole_bytes = open(os.path.join(work, "whole.tif"), "rb").read()
        splits = [(1, 1), (2, 2), (4, 4), (8, 8)]
        times = {"whole": []}
        for s in splits:
            times[s] = []
        for _ in range(a.runs):
            times["whole"].append(
                (cpu_of([sheen, "render", "-q", "--threads", "1", "spheres.rib"], work), 0.0, 0.0))
            for (c, r) in splits:
                n = c * r
                per = []
                for i in range(n):
                    per.append(cpu_of([sheen, "render", "-q", "--threads", "1", "--tiles", f"{c}x{r}",
                                       "--tile", str(i), "spheres.rib"], work))
                tiles = sorted(f for f in os.listdir(work) if f.endswith(f"of{n}.sheentile"))
                os.remove(os.path.join(work, "spheres.tif"))
                st = cpu_of([sheen, "stitch", *tiles], work)
                if open(os.path.join(work, "spheres.tif"), "rb").read() != whole_bytes:
                    sys.exit(f"{c}x{r}: the stitched frame differs from the whole render")
                for t in tiles:
                    os.remove(os.path.join(work, t))
                times[(c, r)].append((sum(per), st, max(per)))
        med = lambda v: sorted(v)[len(v) // 2]
        pixels = 1280 * 720
        w = med([t[0] for t in times["whole"]])
        print(f"whole frame, one task: {w:.2f} CPU s, {pixels / w / 1e6:.2f} M pixels per CPU second")
        print("| tiles | tasks' CPU s | stitch CPU s | M pixels / CPU s | overhead | wall on N = tasks machines |")
        print("|---|---|---|---|---|---|")
        for (c, r) in splits:
            n = c * r
            total = med([t[0] for t in times[(c, r)]])
            st = med([t[1] for t in times[(c, r)]])
            longest = med([t[2] for t in times[(c, r)]])
            print(f"| {c}x{r} | {total:.2f} | {st:.3f} | {pixels / (total + st) / 1e6:.2f} | "
                  f"{(total + st) / w - 1:+.0%} | {longest + st:.2f} s ({w / (longest + st):.1f}x faster) |")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
