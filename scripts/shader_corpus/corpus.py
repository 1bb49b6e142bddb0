#!/usr/bin/env python3
"""Render every public RSL shader in a set of git mirrors with Sheen and report
crashes, hangs and non-finite pixels.  See README.md beside this file.

    scripts/shader_corpus/corpus.py [STEP] [--mirrors DIR] [--out DIR]
                                    [--sheen PATH] [--jobs N]

STEP is `all` (the default: extract, compile, render, report), one of those
four steps alone (each reads what the step before it wrote into --out), or
`selftest`, which checks that the detectors fire.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time

sys.dont_write_bytecode = True   # leave no __pycache__ in the source tree

HERE = os.path.dirname(os.path.abspath(__file__))
REPO_ROOT = os.path.dirname(os.path.dirname(HERE))

# The render step reads float TIFFs with numpy + tifffile.  A machine without
# them gets a private venv under --out (made once, then reused), so nothing is
# installed system-wide.
NEEDS_NUMPY = ('all', 'render', 'selftest')
VENV_MARK = 'SHADER_CORPUS_VENV'   # set once we are running inside that venv


class Config:
    """Every path the steps use, derived from the command line."""

    def __init__(self, args):
        self.mirrors = os.path.abspath(args.mirrors) if args.mirrors else None
        self.out = os.path.abspath(args.out)
        sheen = args.sheen or os.path.join(REPO_ROOT, 'target', 'release', 'sheen')
        self.sheen = os.path.abspath(sheen)   # renders run in their own dirs
        self.jobs = args.jobs
        # The standard helpers (plastic, matte, ...) come from this checkout,
        # so they match the shaders built into a binary built from it.
        self.std_shaders = os.path.join(REPO_ROOT, 'shaders')
        self.src = os.path.join(self.out, 'src')
        self.cache = os.path.join(self.out, 'cache')
        self.runs = os.path.join(self.out, 'runs')
        self.repro = os.path.join(self.out, 'repro')
        # A private shader cache: the run starts cold and touches no user cache.
        self.env = dict(os.environ, SHEEN_SHADER_CACHE=self.cache)

    def path(self, name):
        return os.path.join(self.out, name)


def have_numpy():
    try:
        import numpy, tifffile  # noqa: F401
        return True
    except ImportError:
        return False


def reexec_in_venv(out):
    """Re-run this command under out/venv, creating it and installing numpy
    and tifffile first when they are not there yet."""
    if os.environ.get(VENV_MARK):
        sys.exit('numpy/tifffile are still missing inside %s/venv' % out)
    venv = os.path.join(out, 'venv')
    py = os.path.join(venv, 'bin', 'python')
    if not os.path.exists(py):
        print('numpy/tifffile not found: creating %s' % venv, flush=True)
        os.makedirs(out, exist_ok=True)
        subprocess.run([sys.executable, '-m', 'venv', venv], check=True)
    probe = subprocess.run([py, '-c', 'import numpy, tifffile'], capture_output=True)
    if probe.returncode != 0:
        subprocess.run([py, '-m', 'pip', 'install', '--quiet', 'numpy', 'tifffile'], check=True)
    os.environ[VENV_MARK] = '1'
    os.execv(py, [py, os.path.abspath(__file__)] + sys.argv[1:])


# What a step run alone needs from the steps before it.
NEEDS_FILES = {'compile': ['extract.json'], 'render': ['manifest.json'],
               'report': ['extract.json', 'manifest.json', 'results.json']}


def check_inputs(cfg, step):
    """Fail early, with a hint, rather than with a traceback halfway."""
    if cfg.jobs < 1:
        sys.exit('--jobs must be at least 1')
    if step in ('all', 'extract') and cfg.mirrors is None:
        sys.exit('which mirrors? give --mirrors DIR (or set SHEEN_CORPUS_MIRRORS)')
    if step in ('all', 'extract') and not os.path.isdir(cfg.mirrors):
        sys.exit('no mirrors directory %s (give --mirrors DIR)' % cfg.mirrors)
    if step in ('all', 'compile', 'render', 'selftest') and not os.access(cfg.sheen, os.X_OK):
        sys.exit('no sheen binary at %s: run `cargo build --release` or give --sheen PATH' % cfg.sheen)
    for name in NEEDS_FILES.get(step, []):
        if not os.path.exists(cfg.path(name)):
            sys.exit('no %s: run the steps before `%s` first (or run them all)' % (cfg.path(name), step))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('step', nargs='?', default='all',
                    choices=['all', 'extract', 'compile', 'render', 'report', 'selftest'])
    ap.add_argument('--mirrors', default=os.environ.get('SHEEN_CORPUS_MIRRORS'),
                    help='bare git mirrors, one owner+name dir each (default $SHEEN_CORPUS_MIRRORS; '
                    'needed by the extract step)')
    ap.add_argument('--out', default='/tmp/shader_corpus', help='work and report dir (default %(default)s)')
    ap.add_argument('--sheen', default=None, help='sheen binary (default target/release/sheen of this repository)')
    ap.add_argument('--jobs', type=int, default=2, help='compiles/renders at once (default %(default)s)')
    args = ap.parse_args()
    cfg = Config(args)
    check_inputs(cfg, args.step)
    if args.step in NEEDS_NUMPY and not have_numpy():
        reexec_in_venv(cfg.out)
    os.makedirs(cfg.out, exist_ok=True)

    # Imported here so the venv switch above happens before numpy is needed.
    import extract, classify, render, report, selftest

    if args.step == 'selftest':
        sys.exit(selftest.selftest(cfg))
    steps = {'extract': extract.extract, 'compile': classify.classify,
             'render': render.render_all, 'report': report.report}
    todo = list(steps) if args.step == 'all' else [args.step]
    if args.step == 'all':
        # A full run starts from nothing (the venv is kept): a cold shader
        # cache, so compile times are real, and no stale run dirs.
        for d in (cfg.src, cfg.cache, cfg.runs, cfg.repro):
            shutil.rmtree(d, ignore_errors=True)
    timings_file = cfg.path('timings.json')
    timings = json.load(open(timings_file)) if args.step != 'all' and os.path.exists(timings_file) else {}
    for name in todo:
        print('== %s' % name, flush=True)
        t0 = time.monotonic()
        if name == 'report':
            json.dump(timings, open(timings_file, 'w'), indent=1)   # the report prints them
        steps[name](cfg)
        timings[name] = round(time.monotonic() - t0, 1)
    json.dump(timings, open(timings_file, 'w'), indent=1)
    if args.step == 'all':
        print('wrote %s and %s' % (cfg.path('REPORT.md'), cfg.path('results.json')))


if __name__ == '__main__':
    main()
