"""Step 2: drop duplicate .sl files, compile each unique one with `sheen check`,
and get its shader type from `sheen info --json`.  Writes <out>/manifest.json
and <out>/compile_failures.txt."""
import concurrent.futures as cf
import hashlib
import json
import os
import re

from common import run_tool

# The type keyword in front of a shader definition; used when `sheen info`
# prints nothing usable.
SHADER_DEF = re.compile(r'\b(surface|displacement|light|volume|imager|transformation)\s+(\w+)\s*\(')


def scan(src):
    """Per repo: its .sl files, the dirs holding headers (.h or any other
    #included file; everything extracted that is not .sl) and the dirs
    holding .sl files.  Walked in sorted order so ids are stable."""
    repos = sorted(d for d in os.listdir(src) if os.path.isdir(os.path.join(src, d)))
    all_sl, header_dirs, sl_dirs = [], {}, {}
    for repo in repos:
        hs, ss = set(), set()
        for dp, dn, fn in os.walk(os.path.join(src, repo)):
            dn.sort()
            for f in sorted(fn):
                if f.lower().endswith('.sl'):
                    ss.add(dp)
                    all_sl.append((repo, os.path.join(dp, f)))
                else:
                    hs.add(dp)
        header_dirs[repo], sl_dirs[repo] = sorted(hs), sorted(ss)
    all_sl.sort()
    return repos, all_sl, header_dirs, sl_dirs


def tree_distance(a, b):
    """Steps up from a to the common ancestor, then down to b."""
    pa, pb = a.split('/'), b.split('/')
    i = 0
    while i < min(len(pa), len(pb)) and pa[i] == pb[i]:
        i += 1
    return (len(pa) - i) + (len(pb) - i)


def nearest(d, dirs):
    """dirs other than d, nearest first (ties by name)."""
    return [x for x in sorted(dirs, key=lambda x: (tree_distance(d, x), x)) if x != d]


def include_dirs(d, header_dirs, sl_dirs):
    """The repo's header dirs, then its other .sl dirs, each nearest first.
    .sl dirs count because some shaders #include a .sl file, and `render`
    also looks for includes along the shader search path."""
    inc = nearest(d, header_dirs)
    return inc + [x for x in nearest(d, sl_dirs) if x not in inc]


def content_hash(path):
    """SHA-1 with all whitespace removed: reindented copies are duplicates."""
    with open(path, 'rb') as f:
        return hashlib.sha1(re.sub(rb'\s+', b'', f.read())).hexdigest()


def check_args(d, inc):
    return ['-I', d] + [a for x in inc for a in ('-I', x)]


def compile_one(cfg, i, repo, path, h, header_dirs, sl_dirs):
    d = os.path.dirname(path)
    inc = include_dirs(d, header_dirs[repo], sl_dirs[repo])
    args = check_args(d, inc)
    rc, so, se = run_tool(cfg, ['check'] + args + [path])
    out = so + se
    own_dir_only = False
    if rc != 0 and inc:
        # The repository's other header dirs are this run's guess at the
        # include path, and among dirs equally near the first by name wins
        # (RMR's FGShaders/ finds BMRTShaders/patterns.h, an older copy
        # without smoothpulse, before arman/patterns.h). A user compiling
        # the shader in its own dir has that dir and the renderer's own
        # headers; when that compiles, the shader compiles (noted as such).
        rc2, so2, se2 = run_tool(cfg, ['check', '-I', d, path])
        if rc2 == 0:
            inc, args, rc, out, own_dir_only = [], ['-I', d], 0, so2 + se2, True
    errs = [l for l in out.splitlines() if l.startswith('error')]
    ent = {'id': 's%04d' % i, 'repo': repo, 'path': path, 'hash': h, 'dir': d, 'incdirs': inc,
           'sldirs': nearest(d, sl_dirs[repo]), 'check_rc': rc,
           'check_cmd': ' '.join([cfg.sheen, 'check'] + args + [path]),
           'check_errors': len(errs), 'own_dir_only': own_dir_only}
    # The first error line, or for a failure without one its last output line.
    ent['check_first_error'] = errs[0] if errs else (out.strip().splitlines()[-1] if rc and out.strip() else '')
    if rc == 0:
        _, iout, ierr = run_tool(cfg, ['info', '--json'] + args + [path])
        try:
            js = json.loads(iout)
            ent['type'], ent['name'], ent['nparams'] = js['type'], js['name'], len(js['parameters'])
        except Exception:
            ent['info_error'] = (iout + ierr)[-500:]
            with open(path, errors='replace') as f:
                m = SHADER_DEF.search(f.read())
            if m:
                ent['type'], ent['name'] = m.group(1), m.group(2)
    return ent


def classify(cfg):
    repos, all_sl, header_dirs, sl_dirs = scan(cfg.src)
    # The first copy in sorted path order is kept; the others are compiled in
    # their own places for the all-files count, but not rendered.
    seen, uniq, dups = {}, [], []
    for repo, path in all_sl:
        h = content_hash(path)
        if h in seen:
            dups.append((repo, path, seen[h]))
        else:
            seen[h] = path
            uniq.append((repo, path, h))
    print('  %d .sl files, %d unique, %d duplicates' % (len(all_sl), len(uniq), len(dups)), flush=True)

    with cf.ThreadPoolExecutor(cfg.jobs) as ex:
        shaders = list(ex.map(lambda t: compile_one(cfg, t[0], *t[1], header_dirs, sl_dirs), enumerate(uniq)))

        def check_dup(t):
            repo, path, kept = t
            d = os.path.dirname(path)
            inc = include_dirs(d, header_dirs[repo], sl_dirs[repo])
            rc, _, _ = run_tool(cfg, ['check'] + check_args(d, inc) + [path])
            return {'path': path, 'kept': kept, 'check_rc': rc}
        dup_results = list(ex.map(check_dup, dups))

    ok = [s for s in shaders if s['check_rc'] == 0]
    print('  unique: %d compile (%d of them only with their own dir and the renderer\'s headers), %d fail; '
          'all files (duplicates in place): %d compile'
          % (len(ok), sum(1 for s in ok if s['own_dir_only']), len(shaders) - len(ok),
             len(ok) + sum(1 for d in dup_results if d['check_rc'] == 0)))
    with open(cfg.path('manifest.json'), 'w') as f:
        json.dump({'repos': repos, 'n_sl': len(all_sl), 'n_unique': len(uniq), 'dups': dup_results,
                   'shaders': shaders}, f, indent=1)
    with open(cfg.path('compile_failures.txt'), 'w') as f:
        f.write('# unique shaders that `sheen check` rejected: path <TAB> first error line\n')
        for s in shaders:
            if s['check_rc'] != 0:
                f.write('%s\t%s\n' % (os.path.relpath(s['path'], cfg.src), s['check_first_error']))
