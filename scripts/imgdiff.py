#!/usr/bin/env python3
"""imgdiff.py A B — prints `mean frac alpha mean8` for two images of one size.

mean: mean absolute difference of the RGB channels (in [0, 1]) over all
pixels; frac: the fraction of pixels whose largest channel difference is
over 0.1; alpha: the mean absolute alpha difference (nan unless both have
alpha); mean8: the mean difference of the two images each averaged over
8×8-pixel blocks (the image cut to whole blocks), which ignores detail finer
than 8 pixels — noise patterns or edges that differ point by point but not
in tone. Exit status 2 when either cannot be read or the sizes differ.
Needs numpy, and tifffile or Pillow.
"""
import sys

import numpy as np


def load(path):
    try:
        import tifffile
        a = np.asarray(tifffile.imread(path))
    except Exception:
        from PIL import Image
        a = np.asarray(Image.open(path))
    scale = {np.dtype(np.uint8): 255.0, np.dtype(np.uint16): 65535.0}.get(a.dtype, 1.0)
    a = a.astype(np.float64) / scale
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim == 3 and a.shape[0] <= 4 and a.shape[2] > 4:  # planar samples first
        a = np.moveaxis(a, 0, -1)
    if a.ndim != 3:
        raise ValueError(f'shape {a.shape}')
    return a


def main():
    try:
        a, b = load(sys.argv[1]), load(sys.argv[2])
    except Exception as e:
        print('unreadable', e)
        sys.exit(2)
    if a.shape[:2] != b.shape[:2]:
        print(f'size {a.shape[:2]} vs {b.shape[:2]}')
        sys.exit(2)
    c = min(a.shape[2], b.shape[2], 3)
    d = np.abs(a[:, :, :c] - b[:, :, :c])
    alpha = float('nan')
    if a.shape[2] >= 4 and b.shape[2] >= 4:
        alpha = float(np.abs(a[:, :, 3] - b[:, :, 3]).mean())
    h, w = (a.shape[0] // 8) * 8, (a.shape[1] // 8) * 8
    mean8 = float('nan')
    if h and w:
        def blocks(x):
            return x[:h, :w, :c].reshape(h // 8, 8, w // 8, 8, c).mean(axis=(1, 3))
        mean8 = float(np.abs(blocks(a) - blocks(b)).mean())
    print('%.4f %.4f %.4f %.4f' % (d.mean(), (d.max(axis=2) > 0.1).mean(), alpha, mean8))


main()
