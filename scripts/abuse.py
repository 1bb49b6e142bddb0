#!/usr/bin/env python3
"""Bad input for Sheen, as a careless or unlucky user would give it.

    cargo build --release && python3 scripts/abuse.py [-j JOBS] [-k FILTER] [-v]

Generates malformed, truncated and absurd RIB scenes, RSL shaders, texture
files and txmake inputs into a temporary directory and runs the release
binary (target/release/sheen) on each, with a time limit (20 s) and a memory
cap (2 GB of address space). A run is a failure when it

  * panics (stderr mentions "panicked", or exit status 101),
  * is killed by a signal, or runs out of time,
  * exits 0 although an `error:` was printed,
  * exits non-zero with no `error:` printed,
  * leaves a half-written image under a display's name (a picture that does
    not decode to its full size) or a `.sheen-tmp` file behind,
  * reports more errors than the case allows (one typo, one error), or
  * prints a RIB/RSL error without `--> file:line:col` where the case says
    the problem has a place in a file.

Every failure is listed with the command to reproduce it (the case's files
are kept under the printed directory when something failed). The last line
is the summary: `abuse: N cases, F failures (C of them only too many errors
for one mistake)`. `-k` runs only cases whose
name contains FILTER; `-v` prints every case as it runs.
"""
import argparse
import concurrent.futures
import os
import random
import re
import resource
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHEEN = os.path.join(ROOT, "target", "release", "sheen")
TIMEOUT = 20
MEMORY = 2 << 30


# --------------------------------------------------------------------------
# Small picture files, written with the standard library only.


def png_bytes(w, h, channels=3, seed=1):
    rng = random.Random(seed)
    rows = b""
    for y in range(h):
        rows += b"\0" + bytes(
            (((x // 4 + y // 4) % 2) * 200 + rng.randrange(40)) & 255 for x in range(w) for _ in range(channels)
        )
    ctype = {1: 0, 3: 2, 4: 6}[channels]

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, ctype, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(rows))
        + chunk(b"IEND", b"")
    )


def png_with_header(w, h):
    """A PNG whose header declares w x h but whose data is tiny."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(b"\0" * 64))
        + chunk(b"IEND", b"")
    )


def tiff_bytes(w, h, declared=None):
    """An 8-bit RGB uncompressed TIFF; `declared` overrides the size in the header."""
    dw, dh = declared or (w, h)
    pixels = bytes((x * 7 + y * 13) & 255 for y in range(h) for x in range(w) for _ in range(3))
    entries = [
        (256, 4, 1, dw),  # ImageWidth
        (257, 4, 1, dh),  # ImageLength
        (258, 3, 1, 8),  # BitsPerSample (one value, applies to all)
        (259, 3, 1, 1),  # Compression none
        (262, 3, 1, 2),  # RGB
        (273, 4, 1, 0),  # StripOffsets (patched)
        (277, 3, 1, 3),  # SamplesPerPixel
        (278, 4, 1, dh),  # RowsPerStrip
        (279, 4, 1, len(pixels)),  # StripByteCounts
        (284, 3, 1, 1),  # Planar contig
    ]
    ifd_offset = 8
    ifd_size = 2 + 12 * len(entries) + 4
    data_offset = ifd_offset + ifd_size
    out = b"MM\x00\x2a" + struct.pack(">I", ifd_offset) + struct.pack(">H", len(entries))
    for tag, typ, count, value in entries:
        if tag == 273:
            value = data_offset
        if typ == 3:
            out += struct.pack(">HHIHH", tag, typ, count, value, 0)
        else:
            out += struct.pack(">HHII", tag, typ, count, value)
    out += struct.pack(">I", 0)
    return out + pixels


# --------------------------------------------------------------------------
# Is a picture on disk whole?


def png_whole(data):
    if not data.startswith(b"\x89PNG\r\n\x1a\n"):
        return "not a PNG"
    pos, idat, ihdr, seen_end = 8, b"", None, False
    while pos + 8 <= len(data):
        (n,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + n]
        if len(body) != n or pos + 12 + n > len(data):
            return "a chunk runs past the end"
        (crc,) = struct.unpack(">I", data[pos + 8 + n : pos + 12 + n])
        if crc != zlib.crc32(kind + body):
            return "bad chunk CRC"
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            seen_end = True
            break
        pos += 12 + n
    if not seen_end or ihdr is None:
        return "no IEND"
    w, h, depth, ctype = ihdr[:4]
    chans = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}.get(ctype, 1)
    try:
        raw = zlib.decompress(idat)
    except zlib.error:
        return "image data does not inflate"
    if len(raw) != h * (1 + w * chans * depth // 8):
        return "image data is %d bytes, not %d" % (len(raw), h * (1 + w * chans * depth // 8))
    return None


def tiff_whole(data):
    if data[:4] not in (b"II*\0", b"MM\0*"):
        return "not a TIFF"
    e = "<" if data[:2] == b"II" else ">"
    (ifd,) = struct.unpack(e + "I", data[4:8])
    if ifd + 2 > len(data):
        return "IFD past the end"
    (n,) = struct.unpack(e + "H", data[ifd : ifd + 2])
    if ifd + 2 + 12 * n > len(data):
        return "IFD entries past the end"
    tags = {}
    for i in range(n):
        tag, typ, count = struct.unpack(e + "HHI", data[ifd + 2 + 12 * i : ifd + 10 + 12 * i])
        raw = data[ifd + 10 + 12 * i : ifd + 14 + 12 * i]
        size = {1: 1, 3: 2, 4: 4, 11: 4, 12: 8, 16: 8}.get(typ, 1)
        fmt = {1: "B", 3: "H", 4: "I", 16: "Q"}.get(typ)
        if fmt is None:
            continue
        if size * count <= 4:
            vals = list(struct.unpack(e + fmt * count, raw[: size * count]))
        else:
            (off,) = struct.unpack(e + "I", raw)
            if off + size * count > len(data):
                return "tag %d past the end" % tag
            vals = list(struct.unpack(e + fmt * count, data[off : off + size * count]))
        tags[tag] = vals
    for offs, counts in ((273, 279), (324, 325)):
        if offs in tags:
            for o, c in zip(tags[offs], tags.get(counts, [])):
                if o + c > len(data):
                    return "a strip or tile runs past the end"
    return None


def picture_whole(path):
    with open(path, "rb") as f:
        data = f.read()
    if not data:
        return "empty file"
    if data.startswith(b"\x89PNG"):
        return png_whole(data)
    if data[:4] in (b"II*\0", b"MM\0*"):
        return tiff_whole(data)
    if data[:4] == b"\x76\x2f\x31\x01":
        return None  # EXR: magic is enough here (written by a library, then renamed)
    return None


# --------------------------------------------------------------------------
# The cases.

HELLO = open(os.path.join(ROOT, "examples", "hello", "hello.rib"), "rb").read()
HELLO_SMALL = HELLO.replace(b"Format 640 480 1", b"Format 32 24 1").replace(b"PixelSamples 4 4", b"PixelSamples 1 1")

TEXMAP_SL = b"""surface texmap(string texname = ""; float Kd = 1;)
{
    color c = 1;
    if (texname != "")
        c = color texture(texname, s, t);
    normal Nf = faceforward(normalize(N), I);
    Oi = Os;
    Ci = Oi * Cs * c * (0.2 + Kd * diffuse(Nf));
}
"""

PART_RIB = b"""# an archive
AttributeBegin
  Color [0.2 0.8 0.3]
  Sphere 0.3 -0.3 0.3 360
AttributeEnd
"""

# A scene with every primitive kind, a texture made in the scene, a shadow map
# rendered and made in the scene, motion blocks, an archive and a procedural.
KITCHEN = b"""##RenderMan RIB
version 3.04
Option "searchpath" "shader" [".:&"]
FrameBegin 1
  Format 32 32 1
  PixelSamples 1 1
  Display "depth.z" "zfile" "z"
  Projection "perspective" "fov" [60]
  Translate 0 0 6
  WorldBegin
    Sphere 1 -1 1 360
    Polygon "P" [-3 -1 -3  3 -1 -3  3 -1 3  -3 -1 3]
  WorldEnd
FrameEnd
MakeShadow "depth.z" "depth.shd"
MakeTexture "grid.png" "grid.tx" "periodic" "periodic" "gaussian" 2 2
MakeTexture "grid.tif" "grid2.tx" "clamp" "clamp" "box" 1 1
FrameBegin 2
  Format 48 36 1
  PixelSamples 2 2
  PixelFilter "catmull-rom" 2 2
  Exposure 1 2.2
  Quantize "rgba" 255 0 255 0.5
  ShadingRate 2
  Shutter 0 1
  Display "out.tif" "tiff" "rgba"
  Display "+out.png" "png" "rgb"
  Projection "perspective" "fov" [50]
  Clipping 0.1 100
  Translate 0 0 8
  WorldBegin
    LightSource "ambientlight" 1 "intensity" [0.2]
    LightSource "shadowspot" 2 "from" [0 0 -6] "to" [0 0 0] "shadowname" ["depth.shd"] "intensity" [40]
    LightSource "distantlight" 3 "from" [1 1 -1] "to" [0 0 0]
    Declare "texname" "uniform string"
    AttributeBegin
      Surface "texmap" "texname" ["grid.tx"]
      Translate -2.5 1.5 0
      MotionBegin [0 1]
        Translate 0 0 0
        Translate 0.3 0 0
      MotionEnd
      Sphere 0.6 -0.6 0.6 360
    AttributeEnd
    AttributeBegin
      Surface "plastic"
      Translate -1 1.5 0
      Cylinder 0.4 -0.4 0.4 300
      Translate 1 0 0
      Cone 0.8 0.4 360
      Translate 1 0 0
      Disk 0 0.4 360
      Translate 1 0 0
      Torus 0.4 0.1 0 360 360
    AttributeEnd
    AttributeBegin
      Surface "matte"
      Translate -2.5 0 0
      Hyperboloid 0.1 0 -0.3  0.4 0.2 0.3 360
      Translate 1 0 0
      Paraboloid 0.4 0 0.5 360
      Translate 1 0 0
      Patch "bilinear" "P" [-0.4 -0.4 0  0.4 -0.4 0  -0.4 0.4 0  0.4 0.4 0]
      Translate 1 0 0
      Basis "bezier" 3 "bezier" 3
      Patch "bicubic" "P" [-0.4 -0.4 0 -0.1 -0.4 0.2 0.1 -0.4 0.2 0.4 -0.4 0
                          -0.4 -0.1 0.2 -0.1 -0.1 0.4 0.1 -0.1 0.4 0.4 -0.1 0.2
                          -0.4 0.1 0.2 -0.1 0.1 0.4 0.1 0.1 0.4 0.4 0.1 0.2
                          -0.4 0.4 0 -0.1 0.4 0.2 0.1 0.4 0.2 0.4 0.4 0]
      Translate 1 0 0
      PatchMesh "bilinear" 3 "nonperiodic" 2 "nonperiodic" "P" [-0.4 -0.4 0  0 -0.4 0.1  0.4 -0.4 0
                                                              -0.4 0.4 0  0 0.4 0.1  0.4 0.4 0]
    AttributeEnd
    AttributeBegin
      Surface "matte"
      Translate -2.5 -1.5 0
      TrimCurve [1] [3] [0 0 0 1 1 1] [0] [1] [3] [0.2 0.8 0.5] [0.2 0.2 0.8] [1 1 1]
      NuPatch 2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 "P" [-0.4 -0.4 0  0.4 -0.4 0  -0.4 0.4 0  0.4 0.4 0]
      Translate 1 0 0
      Curves "cubic" [4] "nonperiodic" "P" [0 -0.4 0  0.3 -0.1 0  -0.3 0.1 0  0 0.4 0] "constantwidth" [0.05]
      Translate 1 0 0
      Points "P" [0 0 0  0.2 0 0  0 0.2 0  -0.2 -0.2 0] "constantwidth" [0.1]
      Translate 1 0 0
      PointsPolygons [3 3] [0 1 2  0 2 3] "P" [-0.4 -0.4 0  0.4 -0.4 0  0.4 0.4 0  -0.4 0.4 0]
      Translate 1 0 0
      PointsGeneralPolygons [2] [4 3] [0 1 2 3  4 5 6] "P" [-0.4 -0.4 0  0.4 -0.4 0  0.4 0.4 0  -0.4 0.4 0
                                                          -0.1 -0.1 0  0.1 -0.1 0  0 0.1 0]
    AttributeEnd
    AttributeBegin
      Surface "matte"
      Translate -2.5 -2.5 0
      SubdivisionMesh "catmull-clark" [4 4] [0 1 4 3  1 2 5 4] ["interpolateboundary"] [0 0] [] []
        "P" [-0.4 -0.2 0  0 -0.2 0.1  0.4 -0.2 0  -0.4 0.2 0  0 0.2 0.1  0.4 0.2 0]
      Translate 1 0 0
      Polygon "P" [-0.3 -0.3 0  0.3 -0.3 0  0 0.3 0] "Cs" [1 0 0  0 1 0  0 0 1]
      Translate 1 0 0
      GeneralPolygon [4 3] "P" [-0.4 -0.4 0  0.4 -0.4 0  0.4 0.4 0  -0.4 0.4 0  -0.1 -0.1 0  0.1 -0.1 0  0 0.1 0]
      Translate 1 0 0
      Blobby 2 [1001 0  1001 16  0 2 0 1] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1  1 0 0 0 0 1 0 0 0 0 1 0 0.3 0 0 1] [""]
      Translate 1 0 0
      ReadArchive "part.rib"
      Translate 1 0 0
      Procedural "DelayedReadArchive" ["part.rib"] [-0.5 0.5 -0.5 0.5 -0.5 0.5]
    AttributeEnd
    AttributeBegin
      Surface "texmap" "texname" ["grid2.tx"]
      Translate 0 -3.2 0
      Rotate 10 0 0 1
      Scale 1 1 1
      Skew 10 0 1 0 1 0 0
      ConcatTransform [1 0 0 0  0 1 0 0  0 0 1 0  0 0 0 1]
      MotionBegin [0 1]
        Sphere 0.3 -0.3 0.3 360
        Sphere 0.4 -0.4 0.4 360
      MotionEnd
    AttributeEnd
  WorldEnd
FrameEnd
"""


class Case:
    def __init__(self, name, args, files=None, stdin=None, outputs=(), max_errors=None, located=False,
                 timeout=TIMEOUT):
        self.name = name
        self.args = args
        self.files = files or {}
        self.stdin = stdin
        self.outputs = outputs
        self.max_errors = max_errors
        self.located = located
        self.timeout = timeout


def base_files():
    return {
        "texmap.sl": TEXMAP_SL,
        "part.rib": PART_RIB,
        "grid.png": png_bytes(16, 16),
        "grid.tif": tiff_bytes(16, 16),
    }


def rib_case(name, rib, outputs=("out.png",), extra=None, **kw):
    files = base_files()
    files["scene.rib"] = rib if isinstance(rib, bytes) else rib.encode()
    files.update(extra or {})
    return Case(name, ["render", "scene.rib"], files, outputs=outputs, **kw)


def small_scene(body, header="", display='Display "out.png" "png" "rgba"\n', fmt="Format 16 16 1\n"):
    """A 16x16 scene around `body`; shaders are found in the case's directory."""
    search = 'Option "searchpath" "shader" [".:&"]\n'
    body = body.replace(search, "")
    return (
        fmt
        + "PixelSamples 1 1\n"
        + display
        + search
        + header
        + 'Projection "perspective" "fov" [40]\nTranslate 0 0 5\nWorldBegin\n'
        + 'LightSource "distantlight" 1\nSurface "matte"\n'
        + body
        + "\nWorldEnd\n"
    )


def truncation_cases():
    out = []
    for label, rib, outs, n in (
        ("hello", HELLO_SMALL, ("hello.png",), 40),
        ("kitchen", KITCHEN, ("out.tif", "out.png", "depth.z"), 70),
    ):
        step = max(1, len(rib) // n)
        for cut in range(0, len(rib), step):
            out.append(rib_case("truncate-%s-%d" % (label, cut), rib[:cut], outputs=outs))
    # The same, gzip-compressed and cut.
    import gzip

    gz = gzip.compress(HELLO_SMALL)
    for cut in range(0, len(gz), max(1, len(gz) // 15)):
        out.append(rib_case("truncate-gzip-%d" % cut, gz[:cut], outputs=("hello.png",)))
    return out


TOKEN_RE = re.compile(rb'"[^"\n]*"|\[|\]|[^\s\[\]"]+')


def typo_cases():
    """One mistake in a good scene, one token at a time: deleted, doubled,
    or a quote or bracket dropped from it. Each is at most one error."""
    out = []
    text = HELLO_SMALL
    body = text[text.index(b"version"):]
    start = len(text) - len(body)
    for k, m in enumerate(TOKEN_RE.finditer(body)):
        a, b = start + m.start(), start + m.end()
        tok = text[a:b]
        variants = [("delete", text[:a] + text[b:]), ("double", text[:b] + b" " + tok + text[b:])]
        if tok.startswith(b'"'):
            variants.append(("unquote", text[:a] + tok[1:] + text[b:]))
            variants.append(("unclose", text[:b - 1] + text[b:]))
        for how, t in variants:
            out.append(rib_case("typo-%s-%d" % (how, k), t, outputs=("hello.png",), max_errors=1, located=True))
    return out


def garbage_cases():
    out = []
    rng = random.Random(1234)
    for i in range(40):
        data = bytearray(KITCHEN if i % 2 else HELLO_SMALL)
        for _ in range(1 + i % 8):
            data[rng.randrange(len(data))] = rng.randrange(256)
        out.append(rib_case("byteflip-%d" % i, bytes(data), outputs=("out.tif", "out.png", "hello.png")))
    for i in range(15):
        n = rng.choice([1, 10, 100, 5000])
        out.append(rib_case("garbage-%d" % i, bytes(rng.randrange(256) for _ in range(n)), outputs=()))
    for i in range(10):
        # Binary RIB opcodes with random payloads.
        data = bytes(rng.choice([0o200, 0o220, 0o240, 0o244, 0o246, 0o250, 0o310, 0o314, 0o315, 0o246])
                     if rng.random() < 0.3 else rng.randrange(256) for _ in range(300))
        out.append(rib_case("binary-garbage-%d" % i, data, outputs=()))
    bomb = zlib.compressobj(9, zlib.DEFLATED, 31)
    data = bomb.compress(b"Format 16 16 1\n") + b"".join(bomb.compress(b" " * (1 << 20)) for _ in range(3000))
    out.append(rib_case("gzip-bomb", data + bomb.flush(), outputs=()))
    out.append(rib_case("empty-file", b"", outputs=()))
    out.append(rib_case("only-comment", b"# nothing\n", outputs=()))
    out.append(rib_case("nul-bytes", b"\0" * 100, outputs=()))
    out.append(rib_case("huge-string", b'Display "' + b"x" * 5000000 + b'" "png" "rgb"\nWorldBegin\nWorldEnd\n',
                        outputs=()))
    out.append(rib_case("huge-array", b"WorldBegin\nPolygon \"P\" [" + b"0 " * 3000000 + b"]\nWorldEnd\n", outputs=()))
    out.append(rib_case("deep-attributes", small_scene("AttributeBegin\n" * 100000 + "Sphere 1 -1 1 360\n"),
                        outputs=("out.png",)))
    out.append(rib_case("deep-attribute-ends", small_scene("AttributeEnd\n" * 1000), outputs=("out.png",)))
    out.append(rib_case("deep-array-nesting", b"WorldBegin\nPolygon \"P\" " + b"[" * 100000 + b"\nWorldEnd\n",
                        outputs=()))
    out.append(rib_case("unterminated-string", b'WorldBegin\nSurface "matte\nSphere 1 -1 1 360\nWorldEnd\n',
                        outputs=(), max_errors=1, located=True))
    out.append(rib_case("one-typo", small_scene("Spher 1 -1 1 360\nSphere 1 -1 1 360"), max_errors=0))
    out.append(rib_case("one-bad-number", small_scene("Sphere 1 -1 1.2.3 360"), max_errors=1, located=True))
    out.append(rib_case("readarchive-self", b"ReadArchive \"scene.rib\"\n", outputs=(), located=True))
    out.append(rib_case("readarchive-missing", small_scene('ReadArchive "nothere.rib"'), located=True,
                        max_errors=1))
    out.append(rib_case("procedural-missing", small_scene(
        'Procedural "DelayedReadArchive" ["nothere.rib"] [-1 1 -1 1 -1 1]'), max_errors=1))
    out.append(rib_case("procedural-self", small_scene(
        'Procedural "DelayedReadArchive" ["scene.rib"] [-1 1 -1 1 -1 1]')))
    out.append(rib_case("procedural-bad-bound", small_scene(
        'Procedural "DelayedReadArchive" ["part.rib"] [1 -1 1e38 -1e38]'), located=True))
    out.append(rib_case("procedural-runprogram-missing", small_scene(
        'Procedural "RunProgram" ["/nonexistent/prog" ""] [-1 1 -1 1 -1 1]'), max_errors=1))
    out.append(rib_case("procedural-runprogram-false", small_scene(
        'Procedural "RunProgram" ["false" ""] [-1 1 -1 1 -1 1]')))
    out.append(rib_case("procedural-runprogram-garbage", small_scene(
        'Procedural "RunProgram" ["yes" ""] [-1 1 -1 1 -1 1]')))
    out.append(rib_case("procedural-runprogram-cat", small_scene(
        'Procedural "RunProgram" ["cat" ""] [-1 1 -1 1 -1 1]'), timeout=45))
    out.append(rib_case("procedural-unknown", small_scene('Procedural "Nope" ["x"] [-1 1 -1 1 -1 1]')))
    out.append(rib_case("procedural-dynamicload", small_scene(
        'Procedural "DynamicLoad" ["/nonexistent.so" ""] [-1 1 -1 1 -1 1]')))
    # stdin
    out.append(Case("stdin-garbage", ["render", "-"], base_files(), stdin=b"\x00\xff\xfe garbage [[[", outputs=()))
    out.append(Case("stdin-empty", ["render", "-"], base_files(), stdin=b"", outputs=()))
    out.append(Case("missing-rib", ["render", "nothere.rib"], {}, outputs=(), max_errors=1))
    out.append(Case("rib-is-directory", ["render", "."], {}, outputs=(), max_errors=1))
    out.append(Case("check-missing", ["check", "nothere.sl"], {}, outputs=(), max_errors=1))
    out.append(Case("info-missing", ["info", "nothere"], {}, outputs=(), max_errors=1))
    out.append(Case("compile-missing", ["compile", "nothere.sl", "--emit", "ir"], {}, outputs=(), max_errors=1))
    out.append(Case("format-garbage", ["rib", "scene.rib", "--format"], {"scene.rib": b"\xa4\x7f\xc0"}, outputs=()))
    # The command line itself.
    scene = {"scene.rib": small_scene("Sphere 1 -1 1 360").encode()}
    for i, args in enumerate([["render"], ["render", "--threads", "0", "scene.rib"],
                              ["render", "--threads", "100000", "scene.rib"], ["render", "--threads", "30000", "scene.rib"],
                              ["render", "--threads", "-1", "scene.rib"], ["render", "--nope", "scene.rib"],
                              ["render", "scene.rib", "scene.rib"], ["nope"], [], ["check"],
                              ["compile", "scene.rib", "--emit", "nope"], ["compile", "scene.rib", "--emit", "ir"],
                              ["info", "scene.rib"], ["info", ""], ["txmake", "scene.rib"],
                              ["rib", "scene.rib", "--format", "--nope"], ["check", "scene.rib", "-I"],
                              ["render", "--quiet", "--stats", "scene.rib"]]):
        out.append(Case("cli-%d" % i, args, scene, outputs=("out.png",)))
    for cut in range(0, len(HELLO_SMALL), len(HELLO_SMALL) // 10):
        out.append(Case("format-truncated-%d" % cut, ["rib", "scene.rib", "--format"], {"scene.rib": HELLO_SMALL[:cut]},
                        outputs=()))
        out.append(Case("check-truncated-%d" % cut, ["check", "scene.rib"], {"scene.rib": HELLO_SMALL[:cut]},
                        outputs=()))
    return out


NUMBERS = ["0", "-0", "1e38", "-1e38", "3.4e38", "1e-45", "-1", "1e39", "nan", "2147483648", "-2147483649", "2147483647",
           "-2147483648", "65536", "1000000",
           "4294967296"]

PRIMITIVES = [
    "Sphere 1 -1 1 360",
    "Cylinder 1 -1 1 360",
    "Cone 1 1 360",
    "Disk 0 1 360",
    "Torus 1 0.3 0 360 360",
    "Hyperboloid 0.2 0 -1 1 0.5 1 360",
    "Paraboloid 1 0 1 360",
    'Patch "bilinear" "P" [-1 -1 0 1 -1 0 -1 1 0 1 1 0]',
    'PatchMesh "bilinear" 2 "nonperiodic" 2 "nonperiodic" "P" [-1 -1 0 1 -1 0 -1 1 0 1 1 0]',
    'PatchMesh "bicubic" 4 "periodic" 4 "periodic" "P" [' + " ".join("%d %d 0" % (i, j) for j in range(4) for i in range(4)) + "]",
    'NuPatch 2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 "P" [-1 -1 0 1 -1 0 -1 1 0 1 1 0]',
    'NuPatch 2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 "Pw" [-1 -1 0 1 1 -1 0 1 -1 1 0 1 1 1 0 1]',
    'TrimCurve [1] [3] [0 0 0 1 1 1] [0] [1] [3] [0.2 0.8 0.5] [0.2 0.2 0.8] [1 1 1]\n'
    'NuPatch 2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 "P" [-1 -1 0 1 -1 0 -1 1 0 1 1 0]',
    'Curves "cubic" [4] "nonperiodic" "P" [0 -1 0 0.5 -0.3 0 -0.5 0.3 0 0 1 0] "constantwidth" [0.1]',
    'Curves "linear" [2] "nonperiodic" "P" [0 -1 0 0 1 0] "width" [0.1 0.2]',
    'Points "P" [0 0 0 0.5 0 0] "width" [0.2 0.3]',
    'PointsPolygons [3] [0 1 2] "P" [-1 -1 0 1 -1 0 0 1 0]',
    'PointsGeneralPolygons [1] [3] [0 1 2] "P" [-1 -1 0 1 -1 0 0 1 0]',
    'SubdivisionMesh "catmull-clark" [4] [0 1 2 3] ["crease" "corner"] [2 1 1 1] [0 1 2 1.5] "P" [-1 -1 0 1 -1 0 1 1 0 -1 1 0]',
    'Polygon "P" [-1 -1 0 1 -1 0 0 1 0]',
    'GeneralPolygon [3 3] "P" [-1 -1 0 1 -1 0 0 1 0 -0.2 -0.2 0 0.2 -0.2 0 0 0.2 0]',
    'Blobby 1 [1001 0 0 1 0] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] [""]',
    "Translate 1 2 3\nSphere 1 -1 1 360",
    "Rotate 30 0 1 0\nSphere 1 -1 1 360",
    "Scale 1 1 1\nSphere 1 -1 1 360",
    "Skew 30 0 1 0 1 0 0\nSphere 1 -1 1 360",
    "ConcatTransform [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1]\nSphere 1 -1 1 360",
    "Transform [1 0 0 0 0 1 0 0 0 0 1 0 0 0 5 1]\nSphere 1 -1 1 360",
    "Perspective 30\nSphere 1 -1 1 360",
    "Color [1 1 1]\nOpacity [1 1 1]\nSphere 1 -1 1 360",
    'Attribute "displacementbound" "sphere" [1]\nSphere 1 -1 1 360',
    'LightSource "pointlight" 2 "intensity" [1] "from" [0 0 0]\nSphere 1 -1 1 360',
    'LightSource "spotlight" 2 "coneangle" [1] "conedeltaangle" [0.1] "beamdistribution" [2]\nSphere 1 -1 1 360',
    'Surface "plastic" "roughness" [0.1] "Ks" [1]\nSphere 1 -1 1 360',
    'TextureCoordinates 0 0 1 0 0 1 1 1\nSphere 1 -1 1 360',
    'Bound -1 1 -1 1 -1 1\nDetailRange 0 0 10 10\nSphere 1 -1 1 360',
    'GeometricApproximation "flatness" 1\nSphere 1 -1 1 360',
]

NUM_RE = re.compile(r"(?<![A-Za-z\"])-?\d+(?:\.\d*)?(?:e-?\d+)?")


def numeric_cases():
    out = []
    for pi, prim in enumerate(PRIMITIVES):
        spots = [m for m in NUM_RE.finditer(prim)]
        # Every numeric argument, but cap the arrays: the first 14 numbers.
        for si, m in enumerate(spots[:14]):
            for v in NUMBERS:
                text = prim[: m.start()] + v + prim[m.end() :]
                out.append(rib_case("numeric-%d-%s-%d-%s" % (pi, prim.split()[0], si, v), small_scene(text),
                                    max_errors=None if v in ("nan", "1e39") else None))
        # Binary-encoded NaN and infinity (the lexer's ASCII check cannot see them).
    for prim in PRIMITIVES[:8]:
        m = NUM_RE.search(prim)
        for bits in (struct.pack(">f", float("nan")), struct.pack(">f", float("inf"))):
            text = small_scene(prim[: m.start()] + "@@" + prim[m.end() :]).encode()
            out.append(rib_case("binary-nonfinite-%s-%s" % (prim.split()[0].replace("\"", ""), bits.hex()),
                                text.replace(b"@@", b"\xa4" + bits)))
    return out


OPTIONS = [
    ("Format", ["Format 0 0 1", "Format -5 -5 1", "Format 1000000 1000000 1", "Format 16 16 0", "Format 16 16 -1",
                "Format 16 16 1e38", "Format 100000 1 1", "Format 1 1 1"]),
    ("PixelSamples", ["PixelSamples 0 0", "PixelSamples 1e5 1e5", "PixelSamples -1 2", "PixelSamples 0.5 0.5",
                      "PixelSamples 1e38 1"]),
    ("ShadingRate", ["ShadingRate 0", "ShadingRate -1", "ShadingRate 1e-30", "ShadingRate 1e38"]),
    ("Clipping", ["Clipping 10 1", "Clipping 0 0", "Clipping -1 10", "Clipping 1e-30 1e38", "Clipping 5 5"]),
    ("ScreenWindow", ["ScreenWindow 0 0 0 0", "ScreenWindow 1 -1 1 -1", "ScreenWindow -1e38 1e38 -1e38 1e38",
                      "ScreenWindow -1e-30 1e-30 -1 1"]),
    ("CropWindow", ["CropWindow 0 0 0 0", "CropWindow 1 0 1 0", "CropWindow 0.5 0.5 0 1", "CropWindow -1 2 -1 2",
                    "CropWindow 0.99 1 0.99 1"]),
    ("Projection", ['Projection "perspective" "fov" [0]', 'Projection "perspective" "fov" [180]',
                    'Projection "perspective" "fov" [-30]', 'Projection "perspective" "fov" [1e38]',
                    'Projection "perspective" "fov" [360]', 'Projection "orthographic"', 'Projection "nope"',
                    'Projection "perspective" "fov" [1 2 3]', 'Projection "perspective" "fov" "x"']),
    ("DepthOfField", ["DepthOfField 0 1 5", "DepthOfField 1e38 1 5", "DepthOfField 2.8 -1 5",
                      "DepthOfField 2.8 1 0", "DepthOfField 2.8 1 -5", "DepthOfField 0.0001 1e38 1e-30",
                      "DepthOfField 2.8 1 1e38"]),
    ("Shutter", ["Shutter 1 0", "Shutter 0 1e38", "Shutter -1e38 1e38", "Shutter 0.5 0.5"]),
    ("PixelFilter", ['PixelFilter "gaussian" 0 0', 'PixelFilter "box" 1e6 1e6', 'PixelFilter "sinc" -1 -1',
                     'PixelFilter "nope" 2 2', 'PixelFilter "catmull-rom" 1e-30 1e-30',
                     'PixelFilter "mitchell" 1000 1000', 'PixelFilter "triangle" 1e38 1']),
    ("Exposure", ["Exposure 1 0", "Exposure 0 0", "Exposure -1 -1", "Exposure 1e38 1e-38", "Exposure 1 1e38"]),
    ("Quantize", ['Quantize "rgba" 0 0 0 0', 'Quantize "rgba" -1 -5 5 0.5', 'Quantize "rgba" 1e38 1e38 1e38 1e38',
                  'Quantize "rgba" 255 255 0 0.5', 'Quantize "rgba" 4294967296 0 4294967296 0',
                  'Quantize "z" 255 0 255 1e38', 'Quantize "nope" 255 0 255 0.5']),
    ("PixelVariance", ["PixelVariance 0", "PixelVariance -1"]),
    ("FrameAspectRatio", ["FrameAspectRatio 0", "FrameAspectRatio -1", "FrameAspectRatio 1e38"]),
    ("Hider", ['Hider "hidden" "jitter" [0]', 'Hider "nope"', 'Hider "hidden" "depthfilter" "nope"']),
    ("Option", ['Option "limits" "bucketsize" [0 0]', 'Option "limits" "bucketsize" [100000 100000]',
                'Option "limits" "gridsize" [0]', 'Option "limits" "gridsize" [1000000000]',
                'Option "limits" "eyesplits" [0]', 'Option "limits" "eyesplits" [100000]',
                'Option "limits" "texturememory" [0]', 'Option "limits" "texturememory" [-1]',
                'Option "searchpath" "shader" [""]', 'Option "searchpath" "shader" ["&:&:&"]']),
    ("ColorSamples", ["ColorSamples [1 0 0] [1 0 0]", "ColorSamples [] []", "ColorSamples [1] [1 2]"]),
    ("RelativeDetail", ["RelativeDetail 0", "RelativeDetail -1", "RelativeDetail 1e38"]),
]


TOPOLOGY = [
    'PointsPolygons [3] [0 1 5] "P" [0 0 0 1 0 0 0 1 0]',
    'PointsPolygons [3] [0 1 -1] "P" [0 0 0 1 0 0 0 1 0]',
    'PointsPolygons [0] [] "P" [0 0 0 1 0 0 0 1 0]',
    'PointsPolygons [1000000000] [0 1 2] "P" [0 0 0 1 0 0 0 1 0]',
    'PointsPolygons [-3] [0 1 2] "P" [0 0 0 1 0 0 0 1 0]',
    'PointsPolygons [3 3] [0 1 2] "P" [0 0 0 1 0 0 0 1 0]',
    'PointsPolygons [3] [0 1 2] "P" [0 0 0 1 0 0 0 1]',
    'PointsPolygons [3] [0 1 2] "P" [0 0 0 1 0 0 0 1 0] "N" [0 0 1]',
    'PointsPolygons [3] [0 1 2] "P" [0 0 0 1 0 0 0 1 0] "st" [0 0 1 0]',
    'PointsPolygons [3] [0 0 0] "P" [0 0 0 1 0 0 0 1 0]',
    'PointsPolygons [3] [0 1 2] "P" [0 0 0 0 0 0 0 0 0]',
    'PointsPolygons [4] [0 1 2 3] "P" [0 0 0 1 0 0 1 1 0 0 1 0] "facevarying float q" [1 2]',
    'PointsGeneralPolygons [2] [3] [0 1 2] "P" [0 0 0 1 0 0 0 1 0]',
    'PointsGeneralPolygons [1] [3 3] [0 1 2 0 1 2] "P" [0 0 0 1 0 0 0 1 0]',
    'PointsGeneralPolygons [1] [0] [] "P" [0 0 0 1 0 0 0 1 0]',
    'PointsGeneralPolygons [1] [3] [0 1 9] "P" [0 0 0 1 0 0 0 1 0]',
    'GeneralPolygon [3 10] "P" [0 0 0 1 0 0 0 1 0]',
    'GeneralPolygon [0] "P" [0 0 0 1 0 0 0 1 0]',
    'GeneralPolygon [-1] "P" [0 0 0 1 0 0 0 1 0]',
    'Polygon "P" [0 0 0 1 0 0]',
    'Polygon "P" []',
    'Polygon "P" [0 0 0 1 0 0 0 1 0 0.5 0.5 0 2 2 0 -1 3 0]',
    'Polygon "P" [0 0 0 1 1 1 2 2 2]',
    'Polygon "Cs" [1 0 0]',
    'Polygon "P" [0 0 0 1 0 0 0 1 0] "Cs" [1 0 0]',
    'Polygon "P" [0 0 0 1 0 0 0 1 0] "Os" [1 0 0 1 0 0 1 0 0]',
    'Polygon "Pw" [0 0 0 0 1 0 0 0 0 1 0 0]',
    'Polygon "Pz" [1 2 3]',
    'SubdivisionMesh "catmull-clark" [4] [0 1 2 9] [] [] [] [] "P" [0 0 0 1 0 0 1 1 0 0 1 0]',
    'SubdivisionMesh "catmull-clark" [3 3 3] [0 1 2 0 1 3 0 1 4] [] [] [] [] "P" [0 0 0 1 0 0 0 1 0 0 -1 0 0 0 1]',
    'SubdivisionMesh "catmull-clark" [4] [0 0 0 0] [] [] [] [] "P" [0 0 0 1 0 0 1 1 0 0 1 0]',
    'SubdivisionMesh "catmull-clark" [2] [0 1] [] [] [] [] "P" [0 0 0 1 0 0]',
    'SubdivisionMesh "catmull-clark" [4] [0 1 2 3] ["crease"] [2 1] [0 1] [1e38] "P" [0 0 0 1 0 0 1 1 0 0 1 0]',
    'SubdivisionMesh "catmull-clark" [4] [0 1 2 3] ["crease"] [100 1] [0 1] [1] "P" [0 0 0 1 0 0 1 1 0 0 1 0]',
    'SubdivisionMesh "catmull-clark" [4] [0 1 2 3] ["corner"] [1 1] [77] [1] "P" [0 0 0 1 0 0 1 1 0 0 1 0]',
    'SubdivisionMesh "catmull-clark" [4] [0 1 2 3] ["hole"] [1 0] [5] [] "P" [0 0 0 1 0 0 1 1 0 0 1 0]',
    'SubdivisionMesh "catmull-clark" [4] [0 1 2 3] ["nope"] [0 0] [] [] "P" [0 0 0 1 0 0 1 1 0 0 1 0]',
    'SubdivisionMesh "loop" [3] [0 1 2] [] [] [] [] "P" [0 0 0 1 0 0 0 1 0]',
    'SubdivisionMesh "nope" [3] [0 1 2] [] [] [] [] "P" [0 0 0 1 0 0 0 1 0]',
    'SubdivisionMesh "catmull-clark" [' + " ".join(["4"] * 400) + '] [' + " ".join("0 1 2 3" for _ in range(400))
    + '] [] [] [] [] "P" [0 0 0 1 0 0 1 1 0 0 1 0]',
    'HierarchicalSubdivisionMesh "catmull-clark" [4] [0 1 2 3] [] [] [] [] [] "P" [0 0 0 1 0 0 1 1 0 0 1 0]',
    'NuPatch 2 2 [1 0 0 1] 0 1 2 2 [0 0 1 1] 0 1 "P" [-1 -1 0 1 -1 0 -1 1 0 1 1 0]',
    'NuPatch 2 0 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 "P" [-1 -1 0 1 -1 0 -1 1 0 1 1 0]',
    'NuPatch 2 5 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 "P" [-1 -1 0 1 -1 0 -1 1 0 1 1 0]',
    'NuPatch 2 2 [0 0 0 0] 0 0 2 2 [0 0 1 1] 0 1 "P" [-1 -1 0 1 -1 0 -1 1 0 1 1 0]',
    'NuPatch 2 2 [0 0 1 1] 1 0 2 2 [0 0 1 1] 0 1 "P" [-1 -1 0 1 -1 0 -1 1 0 1 1 0]',
    'NuPatch 2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 "Pw" [-1 -1 0 0 1 -1 0 0 -1 1 0 0 1 1 0 0]',
    'NuPatch 1000000 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 "P" [-1 -1 0 1 -1 0 -1 1 0 1 1 0]',
    'NuPatch 40 40 [' + " ".join(["0"] * 40 + ["1"] * 40) + '] 0 1 2 2 [0 0 1 1] 0 1 "P" ['
    + " ".join("%d %d 0" % (i % 40, i // 40) for i in range(80)) + ']',
    'TrimCurve [1] [3] [0 0 0 1 1 1] [0] [1] [3] [0.2 0.8 0.5] [0.2 0.2 0.8] [1 1 1]\nTrimCurve [1] [3] [0 0 0 1 1 1] [0] [1] [3] [0.2 0.8 0.5] [0.2 0.2 0.8] [1 1 1]\n'
    'NuPatch 2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 "P" [-1 -1 0 1 -1 0 -1 1 0 1 1 0]',
    'TrimCurve [5] [3] [0 0 0 1 1 1] [0] [1] [3] [0.2 0.8 0.5] [0.2 0.2 0.8] [1 1 1]\n'
    'NuPatch 2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 "P" [-1 -1 0 1 -1 0 -1 1 0 1 1 0]',
    'TrimCurve [1] [0] [] [0] [1] [0] [] [] []\nNuPatch 2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 "P" [-1 -1 0 1 -1 0 -1 1 0 1 1 0]',
    'TrimCurve [1] [3] [1 0 0 1 1 1] [0] [1] [3] [0.2 0.8 0.5] [0.2 0.2 0.8] [0 0 0]\n'
    'NuPatch 2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 "P" [-1 -1 0 1 -1 0 -1 1 0 1 1 0]',
    'TrimCurve [1] [2] [0 0 1 1] [0] [1] [1000000] [0.2 0.8] [0.2 0.2] [1 1]\n'
    'NuPatch 2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 "P" [-1 -1 0 1 -1 0 -1 1 0 1 1 0]',
    'Curves "cubic" [3] "nonperiodic" "P" [0 0 0 1 0 0 2 0 0] "constantwidth" [0.1]',
    'Curves "cubic" [5] "nonperiodic" "P" [0 0 0 1 0 0 2 0 0 3 0 0] "constantwidth" [0.1]',
    'Curves "cubic" [4] "periodic" "P" [0 0 0 1 0 0 2 0 0 3 0 0] "constantwidth" [0.1]',
    'Curves "linear" [1] "nonperiodic" "P" [0 0 0] "constantwidth" [0.1]',
    'Curves "linear" [0] "nonperiodic" "P" [] "constantwidth" [0.1]',
    'Curves "linear" [2] "nope" "P" [0 0 0 1 0 0] "constantwidth" [0.1]',
    'Curves "nope" [2] "nonperiodic" "P" [0 0 0 1 0 0] "constantwidth" [0.1]',
    'Curves "linear" [2] "nonperiodic" "P" [0 0 0 1 0 0] "width" [0.1]',
    'Curves "linear" [2] "nonperiodic" "P" [0 0 0 1 0 0] "constantwidth" [-1]',
    'Curves "linear" [2] "nonperiodic" "P" [0 0 0 1 0 0] "constantwidth" [1e38]',
    'Curves "linear" [2] "nonperiodic" "P" [0 0 0 0 0 0] "constantwidth" [0.1]',
    'Curves "linear" [2] "nonperiodic" "P" [0 0 0 0 0 1] "constantwidth" [0.1] "N" [0 0 0 0 0 0]',
    'Points "P" [0 0 0] "width" [-1]',
    'Points "P" [0 0 0] "constantwidth" [0]',
    'Points "P" []',
    'Points "P" [0 0 0] "width" [1 2 3]',
    'Points "P" [' + " ".join("%f 0 0" % (i / 10000.0) for i in range(30000)) + '] "constantwidth" [0.001]',
    'Patch "bicubic" "P" [0 0 0 1 0 0]',
    'Patch "bilinear" "P" [0 0 0 1 0 0 0 1 0 1 1 0] "st" [0 0]',
    'Patch "bilinear" "Pz" [0 1 2 3]',
    'Patch "bilinear" "Pw" [0 0 0 0 1 0 0 0 0 1 0 0 1 1 0 0]',
    'PatchMesh "bilinear" 3 "nonperiodic" 2 "nonperiodic" "P" [0 0 0 1 0 0 0 1 0 1 1 0]',
    'PatchMesh "bicubic" 4 "periodic" 4 "nonperiodic" "P" [' + " ".join("%d %d 0" % (i, j) for j in range(4) for i in range(4)) + ']',
    'PatchMesh "bicubic" 5 "nonperiodic" 4 "nonperiodic" "P" [' + " ".join("%d %d 0" % (i, j) for j in range(4) for i in range(5)) + ']',
    'PatchMesh "bilinear" 0 "nonperiodic" 0 "nonperiodic" "P" []',
    'PatchMesh "bilinear" -2 "nonperiodic" 2 "nonperiodic" "P" [0 0 0 1 0 0 0 1 0 1 1 0]',
    'PatchMesh "bilinear" 2 "nope" 2 "nonperiodic" "P" [0 0 0 1 0 0 0 1 0 1 1 0]',
    'Blobby 1 [1001 5 0 1 0] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] [""]',
    'Blobby 1 [1001 0 0 7 0 1 2 3 4 5 6] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] [""]',
    'Blobby 2 [1001 0 1001 16 0 2 0 0] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] [""]',
    'Blobby 1 [9999 0] [1] [""]',
    'Blobby 1 [] [] []',
    'Blobby 1000000 [1001 0] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] [""]',
    'Blobby 1 [1001 0 1 -5] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] [""]',
    'Blobby 1 [1001 0 3 1 0 99] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] [""]',
    'Blobby 1 [1001 0 4 0 0] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] [""]',
    'Blobby 1 [1001 0 0 1 0] [0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 1] [""]',
    'Blobby 1 [1004 0 0 0 0 1 0] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] ["nothere.zfile"]',
    'Sphere 1 -1 1 360 "Cs" [1 0 0 0 1 0]',
    'Sphere 1 -1 1 360 "varying color Cs" [1 0 0]',
    'Sphere 1 -1 1 360 "vertex point P" [0 0 0]',
    'Sphere 1 -1 1 360 "constant float[1000000000] x" [1]',
    'Sphere 1 -1 1 360 "uniform nope x" [1]',
    'Sphere 1 -1 1 360 "st" [0 0 1 0 0 1 1 1 0 0]',
    'ObjectBegin 1\nSphere 1 -1 1 360\nObjectEnd\nObjectInstance 2\nObjectInstance 1',
    'ObjectBegin 1\nObjectInstance 1\nObjectEnd\nObjectInstance 1',
    'ObjectBegin "a"\nObjectBegin "b"\nObjectEnd\nObjectEnd\nObjectInstance "a"',
    'ArchiveBegin "a"\nReadArchive "a"\nArchiveEnd\nReadArchive "a"',
    'SolidBegin "nope"\nSphere 1 -1 1 360\nSolidEnd',
    'SolidBegin "union"\nSolidBegin "intersection"\nSphere 1 -1 1 360\nSolidEnd',
    'IfBegin "$nope == 1"\nSphere 1 -1 1 360\nIfEnd',
    'IfBegin "((((("\nSphere 1 -1 1 360\nIfEnd',
    'IfBegin "1"\nElse\nElse\nIfEnd\nElseIf "1"',
    'IfBegin "' + "(" * 10000 + '1' + ")" * 10000 + '"\nIfEnd',
    'CoordSysTransform "nope"\nSphere 1 -1 1 360',
    'Illuminate 99 1\nIlluminate "nope" 0\nSphere 1 -1 1 360',
    'AreaLightSource "pointlight" 5\nSphere 1 -1 1 360',
    'Displacement "bumpy" "Km" [1e38]\nAttribute "displacementbound" "sphere" [1e38]\nSphere 1 -1 1 360',
    'Attribute "displacementbound" "sphere" [-1] "coordinatesystem" ["nope"]\nSphere 1 -1 1 360',
    'Atmosphere "fog"\nSphere 1 -1 1 360',
    'Interior "nope"\nExterior "nope"\nSphere 1 -1 1 360',
    'Orientation "nope"\nSides 0\nSides 3\nSphere 1 -1 1 360',
    'ShadingInterpolation "nope"\nMatte 2\nSphere 1 -1 1 360',
    'Scale 0 0 0\nSphere 1 -1 1 360',
    'Scale 1e-30 1e-30 1e-30\nSphere 1 -1 1 360',
    'Scale 1e30 1e30 1e30\nSphere 1 -1 1 360',
    'Scale -1 1 1\nSphere 1 -1 1 360',
    'Rotate 1e38 1 0 0\nSphere 1 -1 1 360',
    'Rotate 30 0 0 0\nSphere 1 -1 1 360',
    'Skew 90 0 1 0 0 1 0\nSphere 1 -1 1 360',
    'Skew 45 0 0 0 0 0 0\nSphere 1 -1 1 360',
    'Transform [0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0]\nSphere 1 -1 1 360',
    'Transform [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 0]\nSphere 1 -1 1 360',
    'Transform [1 0 0 1 0 1 0 1 0 0 1 1 0 0 0 1]\nSphere 1 -1 1 360',
    'ConcatTransform [1 2 3]\nSphere 1 -1 1 360',
    'TransformBegin\nTransformEnd\nTransformEnd\nSphere 1 -1 1 360',
    'Translate 0 0 -5\nSphere 1 -1 1 360',
    'Translate 0 0 -4.9999\nSphere 1 -1 1 360',
    'Translate 0 0 1e30\nSphere 1e30 -1e30 1e30 360',
]


def option_cases():
    out = []
    for group, lines in OPTIONS:
        for i, line in enumerate(lines):
            if line.startswith("Format"):
                text = small_scene("Sphere 1 -1 1 360", fmt=line + "\n")
            elif line.startswith("Projection"):
                text = small_scene("Sphere 1 -1 1 360").replace('Projection "perspective" "fov" [40]', line)
            else:
                text = small_scene("Sphere 1 -1 1 360", header=line + "\n")
            if group in ("DepthOfField", "Shutter"):
                text = text.replace("Sphere 1 -1 1 360",
                                    "MotionBegin [0 1]\nTranslate 0 0 0\nTranslate 0.5 0 0\nMotionEnd\nSphere 1 -1 1 360")
            out.append(rib_case("option-%s-%d" % (group, i), text))
    for i, body in enumerate(TOPOLOGY):
        out.append(rib_case("topology-%d-%s" % (i, body.split()[0]), small_scene(body)))
    # Motion blocks.
    for i, body in enumerate([
        "MotionBegin [0 1]\nTranslate 0 0 0\nMotionEnd\nSphere 1 -1 1 360",
        "MotionBegin [0 1]\nTranslate 0 0 0\nTranslate 1 0 0\nTranslate 2 0 0\nMotionEnd\nSphere 1 -1 1 360",
        "MotionBegin [0 0.5 1]\nSphere 1 -1 1 360\nSphere 1 -1 1 360\nMotionEnd",
        "MotionBegin [0 1]\nSphere 1 -1 1 360\nCylinder 1 -1 1 360\nMotionEnd",
        "MotionBegin [0 1]\nSphere 1 -1 1 360\nSphere 1 -1 1 180\nMotionEnd",
        "MotionBegin [1 0]\nTranslate 0 0 0\nTranslate 1 0 0\nMotionEnd\nSphere 1 -1 1 360",
        "MotionBegin [0 0]\nTranslate 0 0 0\nTranslate 1 0 0\nMotionEnd\nSphere 1 -1 1 360",
        "MotionBegin []\nMotionEnd\nSphere 1 -1 1 360",
        "MotionBegin [0 1]\nSphere 1 -1 1 360",
        "MotionEnd\nSphere 1 -1 1 360",
        "MotionBegin [0 1]\nMotionBegin [0 1]\nTranslate 0 0 0\nMotionEnd\nMotionEnd\nSphere 1 -1 1 360",
        "MotionBegin [0 1]\nTranslate 0 0 0\nRotate 30 0 1 0\nMotionEnd\nSphere 1 -1 1 360",
        "MotionBegin [0 1]\nTranslate 0 0 0\nTranslate 1 0 0\nMotionEnd\nMotionBegin [0 1]\nPolygon \"P\" [0 0 0 1 0 0 0 1 0]\nPolygon \"P\" [0 0 0 1 0 0 0 1 0 1 1 0]\nMotionEnd",
        "MotionBegin [0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20]\n" + "Translate 0 0 0\n" * 21 + "MotionEnd\nSphere 1 -1 1 360",
        "MotionBegin [0 1]\nAttributeBegin\nMotionEnd\nAttributeEnd\nSphere 1 -1 1 360",
    ]):
        out.append(rib_case("motion-%d" % i, small_scene(body, header="Shutter 0 1\n")))
    # Basis.
    for i, line in enumerate(['Basis "bezier" 0 "bezier" 0', 'Basis "bezier" -1 "bezier" 3', 'Basis "bspline" 100 "bspline" 1',
                              'Basis "nope" 3 "bezier" 3', 'Basis [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] 1e38 "bezier" 3',
                              'Basis [1 2 3] 3 "bezier" 3', 'Basis "bezier" 4294967296 "bezier" 3']):
        for pk, prim in enumerate(('PatchMesh "bicubic" 7 "nonperiodic" 4 "nonperiodic" "P" ['
                     + " ".join("%d %d 0" % (i, j) for j in range(4) for i in range(7)) + "]",
                     'Curves "cubic" [7] "nonperiodic" "P" [' + " ".join("%d 0 0" % k for k in range(7)) + '] "constantwidth" [0.1]',
                     'Curves "cubic" [4] "periodic" "P" [' + " ".join("%d 0 0" % k for k in range(4)) + '] "constantwidth" [0.1]')):
            out.append(rib_case("basis-%d-%d" % (i, pk), small_scene(line + "\n" + prim)))
    # Displays.
    files = {"afile": b"not a directory"}
    for i, line in enumerate([
        'Display "afile/out.png" "png" "rgba"',
        'Display "/nonexistent/dir/out.png" "png" "rgba"',
        'Display "out.png" "png" "nope"',
        'Display "out.png" "nope" "rgba"',
        'Display "out.png" "png" ""',
        'Display "" "png" "rgba"',
        'Display "out.png" "png" "rgba" "quantize" [0 0 0 0]',
        'Display "out.tif" "tiff" "rgbaz"',
        'Display "out.exr" "openexr" "rgba"\nDisplay "+out.png" "png" "Ci"',
        'Display "out.png" "png" "nosuchvar"',
        'Display "out.png" "png" "rgba"\nDisplay "+afile/x.png" "png" "rgba"',
        'Display "out.z" "zfile" "rgba"',
        'Display "out.shd" "shadow" "rgb"',
        'Display "out.png" "png" "float Ci"',
        'Display "." "png" "rgba"',
        'Display "out.png" "png" "rgba" "compression" ["zip"]',
    ]):
        out.append(rib_case("display-%d" % i, small_scene("Sphere 1 -1 1 360", display=line + "\n"),
                            outputs=("out.png", "out.tif", "out.exr", "out.z", "out.shd"), extra=files))
    return out


def texture_cases():
    out = []
    contents = {
        "missing": None,
        "empty": b"",
        "garbage": bytes(random.Random(5).randrange(256) for _ in range(3000)),
        "truncated-png": png_bytes(64, 64)[:200],
        "truncated-tif": tiff_bytes(64, 64)[:300],
        "huge-png": png_with_header(1 << 30, 1 << 30),
        "huge-tif": tiff_bytes(4, 4, declared=(1 << 31, 1 << 31)),
        "zero-tif": tiff_bytes(4, 4, declared=(0, 0)),
        "text": b"hello, world\n" * 10,
    }
    exts = [".tif", ".tx", ".png", ".exr", ".jpg", ".shd", ".z"]
    for label, data in contents.items():
        for ext in exts:
            name = "bad" + ext
            extra = {} if data is None else {name: data}
            # Used as a texture, an environment and a shadow map from a shader.
            sl = ("surface uses(string m = \"\";)\n{\n    Ci = color texture(m, s, t) + color environment(m, I)"
                  " + shadow(m, P);\n    Oi = 1;\n}\n").encode()
            extra2 = dict(extra)
            extra2["uses.sl"] = sl
            text = small_scene('Option "searchpath" "shader" [".:&"]\nSurface "uses" "string m" ["%s"]\n'
                               'Sphere 1 -1 1 360' % name)
            out.append(rib_case("texture-%s%s" % (label, ext), text, extra=extra2))
            # As a shadow map through the standard light.
            text = small_scene('LightSource "shadowspot" 2 "shadowname" ["%s"]\nSphere 1 -1 1 360' % name)
            out.append(rib_case("shadowmap-%s%s" % (label, ext), text, extra=extra))
            # As the input of MakeTexture / MakeShadow inside a scene.
            text = 'MakeTexture "%s" "made.tx" "black" "black" "box" 1 1\nMakeShadow "%s" "made.shd"\n' % (name, name)
            out.append(rib_case("maketexture-%s%s" % (label, ext), text, outputs=("made.tx", "made.shd"),
                                extra=extra))
            # And txmake.
            for flags in ([], ["-shadow"], ["-envlatl"]):
                out.append(Case("txmake%s-%s%s" % ("".join(flags), label, ext), ["txmake"] + flags + [name, "out.tx"],
                                extra, outputs=("out.tx",), max_errors=1))
    out.append(Case("txmake-envcube-missing", ["txmake", "-envcube", "a", "b", "c", "d", "e", "f", "out.tx"], {},
                    outputs=("out.tx",), max_errors=1))
    out.append(Case("txmake-no-args", ["txmake"], {}, outputs=(), max_errors=1))
    out.append(Case("txmake-same-file", ["txmake", "grid.png", "grid.png"], {"grid.png": png_bytes(8, 8)},
                    outputs=(), max_errors=1))
    for i, flags in enumerate([["-filterwidth", "0"], ["-filterwidth", "1e38"], ["-filterwidth", "nan"],
                               ["-filterwidth", "-1"], ["-fov", "0"], ["-fov", "nan"], ["-resize", "up"],
                               ["-filter", "nope"], ["-mode", "nope"], ["-byte"], ["-float"]]):
        out.append(Case("txmake-flags-%d" % i, ["txmake"] + flags + ["grid.png", "out.tx"],
                        {"grid.png": png_bytes(8, 8)}, outputs=("out.tx",)))
    out.append(Case("txmake-big-resize", ["txmake", "-resize", "up", "grid.png", "out.tx"],
                    {"grid.png": png_bytes(1025, 3)}, outputs=("out.tx",)))
    out.append(Case("txmake-to-unwritable", ["txmake", "grid.png", "afile/out.tx"],
                    {"grid.png": png_bytes(8, 8), "afile": b"x"}, outputs=(), max_errors=1))
    # A texture file that is fine but the lookups are absurd.
    absurd = ("surface absurd()\n{\n    float n = 0; float z = n / n;\n"
              "    Ci = color texture(\"grid.tx\", z, z, \"blur\", 1e38, \"width\", z)"
              " + color texture(\"grid.tx\", 1e38, -1e38, \"swidth\", -1, \"twidth\", 1e38, \"samples\", 1e9)"
              " + color texture(\"grid.tx\"[0], s, t, \"fill\", z)"
              " + shadow(\"grid.tx\", P, \"samples\", 1e9, \"bias\", z);\n    Oi = 1;\n}\n")
    out.append(rib_case("texture-absurd-lookups", small_scene(
        'Option "searchpath" "shader" [".:&"]\nSurface "absurd"\nSphere 1 -1 1 360',
        header='MakeTexture "grid.png" "grid.tx" "black" "black" "box" 1 1\n'), extra={"absurd.sl": absurd.encode()}))
    return out


GOOD_SL = """surface good(float Kd = 1; string name = "x";)
{
    float a[3] = {1, 2, 3};
    color c = 0;
    uniform float i;
    for (i = 0; i < 3; i += 1) {
        c += a[i] * Cs;
    }
    if (s > 0.5) {
        c = mix(c, color(1, 0, 0), t);
    } else {
        c *= 0.5;
    }
    normal Nf = faceforward(normalize(N), I);
    Ci = Kd * c * diffuse(Nf);
    Oi = Os;
}
"""


def shader_case(name, sl, render=True, **kw):
    """`sheen check` on the shader and, when `render`, a small render that uses it."""
    sl = sl if isinstance(sl, bytes) else sl.encode()
    files = {"s.sl": sl}
    out = [Case("rsl-check-" + name, ["check", "s.sl"], files, outputs=(), **kw),
           Case("rsl-ir-" + name, ["compile", "s.sl", "--emit", "ir"], files, outputs=()),
           Case("rsl-info-" + name, ["info", "s.sl"], files, outputs=())]
    if render:
        m = re.search(rb"^\s*(surface|displacement|light|volume|imager)\s+(\w+)", sl, re.M)
        sname = m.group(2).decode() if m else "s"
        kind = m.group(1).decode() if m else "surface"
        req = {"surface": "Surface", "displacement": "Displacement", "light": "LightSource",
               "volume": "Atmosphere", "imager": "Imager"}[kind]
        line = '%s "%s"%s' % (req, sname, " 9" if req == "LightSource" else "")
        rfiles = dict(files)
        rfiles["%s.sl" % sname] = sl
        text = small_scene('Option "searchpath" "shader" [".:&"]\n%s\nSphere 1 -1 1 360' % line)
        if req == "Imager":
            text = text.replace("WorldBegin", line + "\nWorldBegin")
        rfiles["scene.rib"] = text.encode()
        out.append(Case("rsl-render-" + name, ["render", "scene.rib"], rfiles, outputs=("out.png",)))
    return out


RSL_TOKEN_RE = re.compile(r'"[^"\n]*"|[A-Za-z_]\w*|\d+(?:\.\d*)?|[-+*/=<>!]=|&&|\|\||\S')


def rsl_typo_cases():
    """One token of a good shader deleted or doubled: at most one error."""
    out = []
    for k, m in enumerate(RSL_TOKEN_RE.finditer(GOOD_SL)):
        a, b = m.start(), m.end()
        for how, t in (("delete", GOOD_SL[:a] + GOOD_SL[b:]), ("double", GOOD_SL[:b] + " " + m.group() + GOOD_SL[b:])):
            out.append(Case("rsl-typo-%s-%d" % (how, k), ["check", "s.sl"], {"s.sl": t.encode()}, outputs=(),
                            max_errors=1, located=True))
    return out


def rsl_cases():
    out = rsl_typo_cases()
    # Truncation of a good shader at every few bytes.
    for cut in range(0, len(GOOD_SL), 9):
        out += shader_case("truncate-%d" % cut, GOOD_SL[:cut], render=cut % 45 == 0, located=True)
    rng = random.Random(99)
    for i in range(25):
        data = bytearray(GOOD_SL.encode())
        for _ in range(1 + i % 4):
            data[rng.randrange(len(data))] = rng.choice(b"{}()[];,\"'#/*\\0aZ\x00\xff")
        out += shader_case("byteflip-%d" % i, bytes(data), render=i % 3 == 0)
    out += shader_case("garbage", bytes(rng.randrange(256) for _ in range(2000)))
    out += shader_case("empty", b"")
    # One typo, one error.
    out += shader_case("typo-semicolon", GOOD_SL.replace("c *= 0.5;", "c *= 0.5"), max_errors=1, located=True)
    out += shader_case("typo-identifier", GOOD_SL.replace("Ci = Kd", "Ci = Kdd"), max_errors=1, located=True)
    out += shader_case("typo-brace", GOOD_SL.replace("    } else {", "    } else "), max_errors=1, located=True)
    out += shader_case("typo-paren", GOOD_SL.replace("mix(c,", "mix(c"), max_errors=1, located=True)
    out += shader_case("typo-type", GOOD_SL.replace("color c = 0;", "colr c = 0;"), max_errors=1, located=True)
    out += shader_case("typo-function", GOOD_SL.replace("diffuse(Nf)", "difuse(Nf)"), max_errors=1, located=True)
    out += shader_case("unterminated-comment", GOOD_SL.replace("Ci = Kd", "/* Ci = Kd"), max_errors=1, located=True)
    out += shader_case("unterminated-string", GOOD_SL.replace('"x"', '"x'), max_errors=1, located=True)
    # Deep nesting and huge things.
    out += shader_case("deep-parens", "surface s() { float x = " + "(" * 10000 + "1" + ")" * 10000 + "; Ci = x; }",
                       located=True)
    out += shader_case("deep-blocks", "surface s() { " + "{" * 10000 + "Ci = 1;" + "}" * 10000 + " }")
    out += shader_case("deep-ifs", "surface s() { " + "if (s > 0.5) " * 10000 + "Ci = 1; }")
    out += shader_case("deep-unary", "surface s() { float x = " + "-" * 10000 + "1; Ci = x; }")
    out += shader_case("deep-unclosed", "surface s() { " + "{" * 10000, located=True)
    out += shader_case("long-expression", "surface s() { float x = " + " + ".join(["s"] * 20000) + "; Ci = x; }")
    out += shader_case("huge-array", "surface s() { float a[1000000000]; a[0] = 1; Ci = a[0]; }", located=True)
    out += shader_case("huge-array-param", "surface s(float a[1000000000] = {1}) { Ci = a[0]; }", located=True)
    out += shader_case("negative-array", "surface s() { float a[-1]; Ci = 1; }", located=True)
    out += shader_case("zero-array", "surface s() { float a[0]; Ci = a[0]; }")
    out += shader_case("array-oob", "surface s() { float a[3] = {1,2,3}; Ci = a[5] + a[-1]; }")
    out += shader_case("array-oob-varying", "surface s() { float a[3] = {1,2,3}; Ci = a[s * 100 - 50]; }")
    out += shader_case("array-index-nan", "surface s() { float a[3] = {1,2,3}; float z = 0; Ci = a[z / z]; }")
    out += shader_case("array-index-inf", "surface s() { float a[3] = {1,2,3}; float z = 0; Ci = a[1 / z]; }")
    out += shader_case("array-initializer-too-long", "surface s() { float a[2] = {1,2,3,4}; Ci = a[0]; }")
    out += shader_case("array-huge-literal-index", "surface s() { float a[2] = {1,2}; Ci = a[1e30]; }")
    out += shader_case("recursive-function", "float f(float x) { return f(x); }\nsurface s() { Ci = f(1); }",
                       located=True)
    out += shader_case("mutual-recursion",
                       "float g(float x);\nfloat f(float x) { return g(x); }\nfloat g(float x) { return f(x); }\n"
                       "surface s() { Ci = f(1); }")
    out += shader_case("nested-recursion",
                       "surface s() { float f(float x) { return f(x) + 1; } Ci = f(1); }", located=True)
    out += shader_case("macro-recursion", "#define A B\n#define B A\nsurface s() { float A = 1; Ci = A; }")
    out += shader_case("macro-self", "#define A A+1\nsurface s() { float x = 1; Ci = A; }", located=True)
    out += shader_case("macro-explosion",
                       "#define A(x) x x\n#define B(x) A(A(A(A(x))))\n#define C(x) B(B(B(B(x))))\n"
                       "#define D(x) C(C(C(C(x))))\nsurface s() { float y = 1; Ci = D(y); }")
    out += shader_case("macro-unclosed", "#define F(x) x\nsurface s() { Ci = F(1; }", located=True)
    out += shader_case("include-self", '#include "s.sl"\nsurface s() { Ci = 1; }', located=True)
    out += shader_case("include-missing", '#include "nothere.h"\nsurface s() { Ci = 1; }', max_errors=1,
                       located=True)
    out += shader_case("include-directory", '#include "."\nsurface s() { Ci = 1; }', located=True)
    out += shader_case("if-unclosed", "#if 1\nsurface s() { Ci = 1; }", located=True)
    out += shader_case("if-garbage", "#if 1 / 0\n#endif\nsurface s() { Ci = 1; }", located=True)
    out += shader_case("if-huge", "#if 99999999999999999999999999 * 99999999999999999\n#endif\nsurface s() { Ci = 1; }")
    out += shader_case("line-directive", "#line 999999999999 \"x\"\nsurface s() { Ci = 1 }")
    # Strings.
    out += shader_case("string-huge", 'surface s() { string x = "' + "a" * 1000000 + '"; Ci = 1; }')
    out += shader_case("string-escapes", 'surface s() { string x = "\\q\\x\\777\\"; Ci = 1; }', located=True)
    out += shader_case("string-arith", 'surface s() { Ci = "a" + 1; }', max_errors=1, located=True)
    out += shader_case("string-concat-loop",
                       'surface s() { string x = "ab"; uniform float i; for (i = 0; i < 40; i += 1) '
                       "x = concat(x, x); Ci = 1; }")
    # Runtime numerics.
    out += shader_case("divide-zero", "surface s() { float z = 0; Ci = 1 / z + z / z; Oi = 1 / z; }")
    out += shader_case("divide-zero-uniform", "surface s() { uniform float z = 0; Ci = 1 / z; }")
    out += shader_case("divide-zero-const", "surface s() { Ci = 1 / 0; }")
    out += shader_case("integer-mod", "surface s() { float z = 0; Ci = mod(1, z) + mod(-1e38, 1e-38); }")
    out += shader_case("math-domain",
                       "surface s() { Ci = pow(-1, 0.5) + log(-1) + log(0) + sqrt(-1) + acos(2) + asin(-2) "
                       "+ log(-1, -2) + pow(0, -1) + exp(1e38) + inversesqrt(0) + atan(0, 0); }")
    out += shader_case("noise-nonfinite",
                       "surface s() { float z = 0; Ci = noise(z / z) + cellnoise(1 / z) + pnoise(P, point(0)) "
                       "+ noise(point(1e38)) + random(); }")
    out += shader_case("normalize-zero",
                       "surface s() { vector v = 0; Ci = xcomp(normalize(v)) + length(v) + ycomp(reflect(v, v)) "
                       "+ zcomp(refract(v, v, 0)) + xcomp(faceforward(v, v)) + distance(v, v) + xcomp(v / length(v)); }")
    out += shader_case("matrix-singular",
                       "surface s() { matrix m = 0; matrix n = 1 / m; point p = transform(m, P); "
                       "Ci = determinant(n) + xcomp(p) + comp(n, 0, 0) + xcomp(vtransform(m, I)) + xcomp(ntransform(n, N)); }")
    out += shader_case("matrix-bad-space",
                       'surface s() { matrix m = matrix "nospace" 1; point p = transform("nospace", P); '
                       'Ci = xcomp(p) + comp(m, 5, -1); }')
    out += shader_case("matrix-comp-nan", "surface s() { matrix m = 1; float z = 0; Ci = comp(m, z / z, 1 / z); }")
    out += shader_case("spline-few",
                       "surface s() { Ci = spline(s, 1) + spline(s, 1, 2) + spline(\"linear\", s, 1) "
                       "+ spline(\"nope\", s, 1, 2, 3, 4); }")
    out += shader_case("spline-array-short",
                       "surface s() { float k[2] = {1, 2}; float z = 0; Ci = spline(s, k) + spline(z/z, k) "
                       "+ spline(\"bspline\", 1e38, k); }")
    out += shader_case("spline-array-empty", "surface s() { float k[1] = {1}; Ci = spline(s, k); }")
    out += shader_case("smoothstep-inverted", "surface s() { Ci = smoothstep(1, 0, s) + smoothstep(0, 0, s) + "
                       "filterstep(0, s, \"width\", -1) + step(0/0, s) + clamp(s, 1, 0); }")
    # printf / format / match.
    for i, fmt in enumerate(["%", "%*d", "%999999999f", "%f %f %f %f", "%s", "%c", "%n", "%999999999s",
                             "%.999999999f", "%-+#0 99.99e", "%%%%%", "%p %x %lld", "%1$d", "\\", "%m"]):
        out += shader_case("printf-%d" % i,
                           'surface s() { printf("%s\\n", 1); string x = format("%s", s); Ci = 1; }' % (fmt, fmt))
    out += shader_case("printf-many-args", 'surface s() { printf("%f\\n", 1, 2, 3, 4, P, "x"); Ci = 1; }')
    out += shader_case("printf-no-args", 'surface s() { printf(); Ci = 1; }', max_errors=1, located=True)
    out += shader_case("printf-nonstring", 'surface s() { printf(1); Ci = 1; }', max_errors=1, located=True)
    out += shader_case("printf-array", 'surface s() { float a[3] = {1,2,3}; printf("%f %s\\n", a, a); Ci = 1; }')
    for i, rx in enumerate(["(", "[", "*", "a{99999999}", "(?<", "\\", "(a*)*b", "a{1000}{1000}{1000}",
                            "(((((((((((((((((((((((((((((((a)))))))))))))))))))))))))))))))"]):
        out += shader_case("match-%d" % i, 'surface s() { Ci = match("%s", "aaaaaaaaaaaaaaaaaaaaaa"); }'
                           % rx.replace("\\", "\\\\"))
    # Loops that never end.
    out += shader_case("infinite-while", "surface s() { while (1) { } Ci = 1; }")
    out += shader_case("infinite-for", "surface s() { uniform float i; for (i = 0; i >= 0; i += 1) { } Ci = 1; }")
    out += shader_case("infinite-varying", "surface s() { float x = s; while (x < 2) { x = x * 1; } Ci = x; }")
    out += shader_case("infinite-illuminance",
                       "surface s() { color c = 0; while (1) { illuminance(P) { c += Cl; } } Ci = c; }")
    out += shader_case("long-loop", "surface s() { float x = 0; uniform float i; "
                       "for (i = 0; i < 1e12; i += 1) { x += 1; } Ci = x; }")
    # Messages and odd globals.
    out += shader_case("message-abuse",
                       'surface s() { float x = 0; string y = ""; color c = 0; surface("Kd", x); '
                       'displacement("nope", y); lightsource("x", c); attribute("nope", x); option("nope", x); '
                       'textureinfo("nothere.tx", "resolution", x); rendererinfo("nope", x); Ci = x; }')
    out += shader_case("light-abuse",
                       "light s() { float z = 0; illuminate(P, N, z / z) { Cl = 1 / z; } solar(vector(0), -1) "
                       "{ Cl = 1; } }")
    out += shader_case("displacement-abuse",
                       "displacement s() { float z = 0; P += N * (1 / z); N = calculatenormal(P * 1e38); }")
    out += shader_case("displacement-huge", "displacement s() { P += N * 1e30 * noise(P); N = calculatenormal(P); }")
    out += shader_case("imager-abuse", "imager s() { uniform float z = 0; Ci = z / z; alpha = 1 / z; }")
    out += shader_case("volume-abuse", "volume s() { float z = 0; Ci = z / z; Oi = 1 / z; }")
    out += shader_case("Oi-nan", "surface s() { float z = 0; Ci = 1; Oi = z / z; }")
    out += shader_case("Ci-huge", "surface s() { Ci = 1e38 * 1e38; Oi = -1e38; }")
    out += shader_case("derivative-abuse",
                       "surface s() { float z = 0; Ci = Du(z / z) + Dv(1 / z) + Deriv(s, z) + area(P * 1e38); }")
    out += shader_case("param-defaults", "surface s(float a = 1 / 0; string b = concat(\"a\", 1); "
                       "color c = color \"nospace\" (1, 2, 3);) { Ci = a; }")
    out += shader_case("many-params", "surface s(" + "".join("float p%d = %d; " % (i, i) for i in range(5000))
                       + ") { Ci = p4999; }")
    out += shader_case("many-locals", "surface s() { " + "".join("float v%d = %d; " % (i, i) for i in range(20000))
                       + " Ci = v19999; }")
    out += shader_case("two-shaders", "surface a() { Ci = 1; }\nsurface b() { Ci = 2; }")
    out += shader_case("no-shader", "float f(float x) { return x; }")
    out += shader_case("keyword-abuse", "surface surface() { float float = 1; Ci = float; }", located=True)
    out += shader_case("binary-junk", b"surface s() { Ci = 1; }\x00\x01\xff\xfe", located=True)
    out += shader_case("crlf", b"surface s()\r\n{\r\n  Ci = 1\r\n}\r\n", max_errors=1, located=True)
    out += shader_case("utf8", "surface s() { float é = 1; Ci = é; }".encode(), located=True)
    out += shader_case("bom", b"\xef\xbb\xbfsurface s() { Ci = 1; }")
    # Parameters passed from RIB that are absurd.
    sl = "surface p(float k = 1; float a[2] = {1, 2}; string m = \"\"; color c = 1;) { Ci = k * a[1] * c; }\n"
    for i, args in enumerate(['"k" [1e38]', '"k" [1 2 3]', '"k" ["x"]', '"a" [1]', '"a" [1 2 3 4 5]',
                              '"float a[1000000000]" [1]', '"m" [1]', '"c" [1]', '"nope" [1]',
                              '"uniform float k" [1 2]', '"varying float k" [1]', '"vertex float k" [1 2 3 4]',
                              '"float[2] a" [1 2]', '"color c" "x"', '"k"', '"k" [] "m" []']):
        out.append(rib_case("shader-params-%d" % i, small_scene(
            'Option "searchpath" "shader" [".:&"]\nSurface "p" %s\nSphere 1 -1 1 360' % args),
            extra={"p.sl": sl.encode()}))
    return out


# --------------------------------------------------------------------------
# Running.


def limit():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    os.setsid()


ERROR_RE = re.compile(r"^error(\[[^\]]*\])?:", re.M)
SUMMARY_RE = re.compile(r"^(\d+) errors?, (\d+) warnings?$", re.M)


def run_case(case, workdir, cache):
    d = os.path.join(workdir, re.sub(r"[^A-Za-z0-9_.-]", "_", case.name))
    os.makedirs(d, exist_ok=True)
    for name, data in case.files.items():
        if data is None:
            continue
        with open(os.path.join(d, name), "wb") as f:
            f.write(data)
    env = dict(os.environ)
    env["RUST_BACKTRACE"] = "0"
    env["SHEEN_SHADER_CACHE"] = cache
    env.pop("SHEEN_SHADERS", None)
    problems = []
    try:
        p = subprocess.Popen([SHEEN] + case.args, cwd=d, env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, preexec_fn=limit)
        try:
            _, err = p.communicate(case.stdin or b"", timeout=case.timeout)
            rc = p.returncode
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, 9)
            _, err = p.communicate()
            rc = None
            problems.append("timed out after %d s" % case.timeout)
    except OSError as e:
        return case, d, ["could not run: %s" % e], ""
    err = err.decode("utf-8", "replace")
    if rc is not None:
        if "panicked" in err or rc == 101:
            problems.append("panicked")
        elif rc < 0:
            problems.append("killed by signal %d" % -rc)
        errors = len(ERROR_RE.findall(err))
        if rc == 0 and errors:
            problems.append("exit 0 after %d error(s)" % errors)
        usage = rc == 2 and not case.args  # `sheen` alone prints its help
        if rc > 0 and rc != 101 and not errors and not usage:
            problems.append("exit %d with no error printed" % rc)
        m = SUMMARY_RE.search(err)
        # One message at many places is shown 20 times, then noted once.
        held_back = "places; the rest are counted in the total but not shown" in err
        if m and int(m.group(1)) != errors and not (held_back and int(m.group(1)) > errors):
            problems.append("summary says %s errors, %d printed" % (m.group(1), errors))
        if case.max_errors is not None and errors > case.max_errors:
            problems.append("%d errors, at most %d expected" % (errors, case.max_errors))
        if case.located and errors:
            blocks = re.split(r"\n(?=error|warning)", err)
            for b in blocks:
                if ERROR_RE.match(b) and not re.search(r"\n *--> ", b):
                    problems.append("error without a location: %s" % b.splitlines()[0][:120])
                    break
        for name in case.outputs:
            path = os.path.join(d, name)
            if os.path.isfile(path):
                why = picture_whole(path)
                if why:
                    problems.append("`%s` is not whole: %s" % (name, why))
        for root, _, names in os.walk(d):
            for n in names:
                if ".sheen-tmp" in n:
                    problems.append("temporary file left behind: %s" % n)
    return case, d, problems, err


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-j", type=int, default=2)
    ap.add_argument("-k", default="")
    ap.add_argument("-v", action="store_true")
    ap.add_argument("--keep", action="store_true", help="keep every case's directory")
    ap.add_argument("--log", help="write every case's exit status and stderr to this file")
    args = ap.parse_args()
    if not os.path.exists(SHEEN):
        sys.exit("abuse: %s is missing; run `cargo build --release` first" % SHEEN)
    cases = (truncation_cases() + typo_cases() + garbage_cases() + numeric_cases() + option_cases() + texture_cases()
             + rsl_cases())
    cases = [c for c in cases if args.k in c.name]
    names = set()
    for c in cases:
        assert c.name not in names, c.name
        names.add(c.name)
    workdir = tempfile.mkdtemp(prefix="sheen-abuse-")
    cache = os.path.join(workdir, "shader-cache")
    failures = []
    log = open(args.log, "w") if args.log else None
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.j) as pool:
        for case, d, problems, err in pool.map(lambda c: run_case(c, workdir, cache), cases):
            if args.v:
                print("%-50s %s" % (case.name, "; ".join(problems) or "ok"), flush=True)
            if log:
                log.write("=== %s: %s\n%s\n" % (case.name, " ".join(case.args), err))
            if problems:
                failures.append((case, d, problems, err))
            elif not args.keep:
                shutil.rmtree(d, ignore_errors=True)
    for case, d, problems, err in failures:
        print("FAIL %s: %s" % (case.name, "; ".join(problems)))
        print("     (cd %s && %s %s)" % (d, SHEEN, " ".join(case.args)))
        tail = [l for l in err.splitlines() if l.strip()][-6:]
        for l in tail:
            print("     | " + l[:200])
    if not failures and not args.keep:
        shutil.rmtree(workdir, ignore_errors=True)
    cascades = sum(all(re.match(r"\d+ errors, at most", p) for p in f[2]) for f in failures)
    print("abuse: %d cases, %d failures (%d of them only too many errors for one mistake)%s"
          % (len(cases), len(failures), cascades, (" (kept in %s)" % workdir) if failures or args.keep else ""))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
