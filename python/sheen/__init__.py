"""Sheen from Python: the RenderMan Interface as the prman module spells it.

    import sheen
    ri = sheen.Ri()
    ri.Begin(ri.RENDER)            # or ri.Begin("out.rib") to write RIB
    ri.Format(640, 480, 1)
    ri.Display("sphere", "memory", "rgba")
    ri.WorldBegin()
    ri.Sphere(1, -1, 1, 360, {"constant float Kd": 0.5})
    ri.WorldEnd()
    images = ri.End()              # {"sphere": numpy array, height x width x 4}

Every procedure of the RenderMan Interface is a method named as in the
prman module (``Sphere``, ``PointsPolygons``, ``LightSource`` ...); a
parameter list is a dictionary whose keys are tokens, declared inline
(``"uniform color Cs"``), by ``Declare``, or standard (``"P"``, ``"Kd"``);
values are numbers, strings, sequences of them or NumPy arrays of any shape
(flattened). Each call is read as one RIB request by Sheen's own reader and
scene, so ``sheen.Ri`` renders exactly what the same RIB renders.

``Display`` with the driver ``"memory"`` keeps the image: ``End`` (and
``sheen.render``) returns it as a NumPy array, height x width x channels,
``uint8``/``uint16``/``float32`` as ``Quantize`` says, colours premultiplied
by alpha as in Sheen's files.

Errors raise ``sheen.SheenError`` carrying Sheen's message (``file:line:col``,
the request as RIB, a caret); warnings are issued as ``sheen.SheenWarning``.
A value of the wrong type raises ``TypeError`` before anything is sent; a
call before ``Begin`` or after ``End`` raises ``SheenError``.
"""

import json
import math
import numbers
import os
import warnings

from . import _sheen

__all__ = ["Ri", "SheenError", "SheenWarning", "render", "check", "shader_info"]


class SheenError(Exception):
    """A problem Sheen reported, as it reports it: file:line:col, the
    source line, a caret and a sentence."""


class SheenWarning(UserWarning):
    """A warning Sheen reported (the scene still renders)."""


def _settle(problems, what=None):
    """Raises the errors among ``problems`` (warnings are issued)."""
    errors = []
    for is_error, message in problems:
        if is_error:
            errors.append(message)
        else:
            warnings.warn(message, SheenWarning, stacklevel=3)
    if errors:
        raise SheenError("\n\n".join(errors))


def _images(raw):
    """The "memory" displays' images as NumPy arrays, by display name."""
    import numpy as np

    out = {}
    for name, mode, width, height, channels, dtype, data in raw:
        pixels = np.frombuffer(data, dtype=dtype).reshape(height, width, len(channels))
        out[name] = pixels.copy()
    return out


def _source(path_or_rib):
    if isinstance(path_or_rib, os.PathLike):
        return os.fspath(path_or_rib)
    if isinstance(path_or_rib, bytes):
        return path_or_rib.decode("utf-8", "replace")
    if not isinstance(path_or_rib, str):
        raise TypeError(f"expected a RIB file's path or RIB text, not {type(path_or_rib).__name__}")
    return path_or_rib


def render(path_or_rib):
    """Renders a RIB file (by path) or RIB text, as ``sheen render`` does.
    Returns the images of "memory" displays, by name (files are written as
    their displays say). Raises ``SheenError`` if an error was reported."""
    images, problems = _sheen.render(_source(path_or_rib))
    images = _images(images)
    _settle(problems)
    return images


def check(path_or_rib):
    """Every problem ``sheen check`` would report in a RIB file or text,
    without rendering: a list of messages (empty when there are none)."""
    return [message for _, message in _sheen.check(_source(path_or_rib))]


def shader_info(name):
    """What ``sheen info --json`` says of a shader (a ``.sl`` path or a name
    on the shader path): a dictionary of its type, name and parameters."""
    if not isinstance(name, (str, os.PathLike)):
        raise TypeError(f"shader_info: expected a shader name or path, not {type(name).__name__}")
    text, problems = _sheen.shader_info(os.fspath(name))
    _settle(problems)
    if text is None:
        raise SheenError(f"no shader `{name}`")
    return json.loads(text)


# --- RIB spelling -----------------------------------------------------

def _number(x, what):
    if isinstance(x, bool) or isinstance(x, numbers.Integral):
        return str(int(x))
    if isinstance(x, numbers.Real):
        x = float(x)
        if math.isnan(x):
            raise ValueError(f"{what}: NaN is not a value RIB can carry")
        if math.isinf(x):
            return "3.4028235e38" if x > 0 else "-3.4028235e38"
        return repr(x)
    raise TypeError(f"{what}: expected a number, not {type(x).__name__}")


def _integer(x, what):
    if isinstance(x, numbers.Integral):
        return str(int(x))
    if isinstance(x, numbers.Real) and float(x).is_integer():
        return str(int(x))
    raise TypeError(f"{what}: expected an integer, not {type(x).__name__} {x!r}")


def _string(s, what):
    if isinstance(s, os.PathLike):
        s = os.fspath(s)
    if not isinstance(s, str):
        raise TypeError(f"{what}: expected a string, not {type(s).__name__}")
    escaped = s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


def _flat(v, what):
    """A value, a sequence or a NumPy array, flattened to a list."""
    if hasattr(v, "tolist") and not isinstance(v, (str, bytes)):
        v = v.tolist()
    if isinstance(v, (str, numbers.Number)):
        return [v]
    if isinstance(v, (list, tuple)):
        out = []
        for x in v:
            out.extend(_flat(x, what))
        return out
    raise TypeError(f"{what}: expected numbers or strings (or sequences, NumPy arrays of them), "
                    f"not {type(v).__name__}")


def _array(v, what, kind):
    items = _flat(v, what)
    if kind == "s":
        return "[" + " ".join(_string(x, what) for x in items) + "]"
    if kind == "i":
        return "[" + " ".join(_integer(x, what) for x in items) + "]"
    return "[" + " ".join(_number(x, what) for x in items) + "]"


def _params(params, request):
    if params is None:
        return ""
    if not isinstance(params, dict):
        raise TypeError(f"{request}: the parameter list must be a dict of token: value, "
                        f"not {type(params).__name__}")
    out = []
    for token, value in params.items():
        if not isinstance(token, str):
            raise TypeError(f"{request}: a parameter's token must be a string, not {type(token).__name__}")
        what = f"{request}: parameter {token!r}"
        items = _flat(value, what)
        strings = [isinstance(x, str) for x in items]
        if any(strings) and not all(strings):
            raise TypeError(f"{what}: holds both strings and numbers")
        kind = "s" if items and all(strings) else "f"
        out.append(f"{_string(token, what)} {_array(items, what, kind)}")
    return (" " + " ".join(out)) if out else ""


# Each procedure's positional arguments, in order:
#   f float, i integer, s string, t handle (integer or string),
#   F I S arrays of floats, integers, strings (sequences or NumPy arrays),
#   P a point (three floats, written inline), M a 4x4 matrix (16 floats),
#   B a bound (6 floats), b a basis (a name or 16 floats),
#   * an optional parameter dictionary (also accepted as keyword arguments).
# A count that C passes before an array (RiPolygon's nverts, RiPointsPolygons'
# npolys, ...) is left out, as the prman module does; given, it is ignored.
_REQUESTS = {
    # Blocks.
    "FrameBegin": "i", "FrameEnd": "", "WorldBegin": "", "WorldEnd": "",
    "AttributeBegin": "", "AttributeEnd": "", "TransformBegin": "", "TransformEnd": "",
    "SolidBegin": "s", "SolidEnd": "", "MotionBegin": "F", "MotionEnd": "",
    "ResourceBegin": "", "ResourceEnd": "",
    "IfBegin": "s", "ElseIf": "s", "Else": "", "IfEnd": "",
    # Options.
    "Format": "iif", "FrameAspectRatio": "f", "ScreenWindow": "ffff", "CropWindow": "ffff",
    "Projection": "s*", "Clipping": "ff", "ClippingPlane": "ffffff", "DepthOfField": "fff",
    "Shutter": "ff", "PixelVariance": "f", "PixelSamples": "ff", "PixelFilter": "sff",
    "Exposure": "ff", "Imager": "s*", "Quantize": "siiif", "Display": "sss*",
    "DisplayChannel": "s*", "Hider": "s*", "ColorSamples": "FF", "RelativeDetail": "f",
    "Option": "s*", "Camera": "s*", "System": "s",
    # Attributes and transformations.
    "Color": "F", "Opacity": "F", "TextureCoordinates": "ffffffff", "Illuminate": "ti",
    "Surface": "s*", "Displacement": "s*", "Atmosphere": "s*", "Interior": "s*",
    "Exterior": "s*", "Shader": "ss*", "ShadingRate": "f", "ShadingInterpolation": "s",
    "Matte": "i", "Bound": "B", "Detail": "B", "DetailRange": "ffff",
    "GeometricApproximation": "sf", "Orientation": "s", "ReverseOrientation": "", "Sides": "i",
    "Identity": "", "Transform": "M", "ConcatTransform": "M", "Perspective": "f",
    "Translate": "fff", "Rotate": "ffff", "Scale": "fff", "Skew": "fffffff",
    "Deformation": "s*", "CoordinateSystem": "s", "ScopedCoordinateSystem": "s",
    "CoordSysTransform": "s", "Attribute": "s*", "Basis": "bibi", "Resource": "ss*",
    # Geometry.
    "Polygon": "*", "GeneralPolygon": "I*", "PointsPolygons": "II*",
    "PointsGeneralPolygons": "III*", "Patch": "s*", "PatchMesh": "sisis*",
    "NuPatch": "iiFffiiFff*", "TrimCurve": "IIFFFIFFF", "SubdivisionMesh": "sIISIIF*",
    "Sphere": "ffff*", "Cone": "fff*", "Cylinder": "ffff*", "Hyperboloid": "PPf*",
    "Paraboloid": "ffff*", "Disk": "fff*", "Torus": "fffff*", "Points": "*",
    "Curves": "sIs*", "Blobby": "iIFS*", "Geometry": "s*", "ObjectInstance": "t",
    # Textures.
    "MakeTexture": "sssssff*", "MakeLatLongEnvironment": "sssff*",
    "MakeCubeFaceEnvironment": "sssssssfsff*", "MakeShadow": "ss*",
}

# Where C passes a count that the prman module leaves out: the position at
# which an integer given there is dropped.
_COUNTS = {
    "Polygon": 0, "Points": 0, "GeneralPolygon": 0, "PointsPolygons": 0,
    "PointsGeneralPolygons": 0, "TrimCurve": 0, "Curves": 1,
}

_ERROR_HANDLERS = {"ignore", "print", "abort"}

_TOKENS = {
    "FRAMEBUFFER": "framebuffer", "FILE": "file", "RGB": "rgb", "RGBA": "rgba",
    "RGBZ": "rgbz", "RGBAZ": "rgbaz", "A": "a", "Z": "z", "AZ": "az",
    "PERSPECTIVE": "perspective", "ORTHOGRAPHIC": "orthographic",
    "HIDDEN": "hidden", "PAINT": "paint", "CONSTANT": "constant",
    "SMOOTH": "smooth", "FLATNESS": "flatness", "FOV": "fov",
    "AMBIENTLIGHT": "ambientlight", "POINTLIGHT": "pointlight",
    "DISTANTLIGHT": "distantlight", "SPOTLIGHT": "spotlight",
    "INTENSITY": "intensity", "LIGHTCOLOR": "lightcolor", "FROM": "from",
    "TO": "to", "CONEANGLE": "coneangle", "CONEDELTAANGLE": "conedeltaangle",
    "BEAMDISTRIBUTION": "beamdistribution", "MATTE": "matte", "METAL": "metal",
    "SHINYMETAL": "shinymetal", "PLASTIC": "plastic",
    "PAINTEDPLASTIC": "paintedplastic", "KA": "Ka", "KD": "Kd", "KS": "Ks",
    "ROUGHNESS": "roughness", "KR": "Kr", "TEXTURENAME": "texturename",
    "SPECULARCOLOR": "specularcolor", "DEPTHCUE": "depthcue", "FOG": "fog",
    "BUMPY": "bumpy", "MINDISTANCE": "mindistance",
    "MAXDISTANCE": "maxdistance", "BACKGROUND": "background",
    "DISTANCE": "distance", "AMPLITUDE": "amplitude", "RASTER": "raster",
    "SCREEN": "screen", "CAMERA": "camera", "WORLD": "world",
    "OBJECT": "object", "INSIDE": "inside", "OUTSIDE": "outside", "LH": "lh",
    "RH": "rh", "P": "P", "PZ": "Pz", "PW": "Pw", "N": "N", "NP": "Np",
    "CS": "Cs", "OS": "Os", "S": "s", "T": "t", "ST": "st",
    "BILINEAR": "bilinear", "BICUBIC": "bicubic", "LINEAR": "linear",
    "CUBIC": "cubic", "PRIMITIVE": "primitive", "INTERSECTION": "intersection",
    "UNION": "union", "DIFFERENCE": "difference", "WRAP": "wrap",
    "NOWRAP": "nowrap", "PERIODIC": "periodic", "NONPERIODIC": "nonperiodic",
    "CLAMP": "clamp", "BLACK": "black", "IGNORE": "ignore", "PRINT": "print",
    "ABORT": "abort", "HANDLER": "handler", "ORIGIN": "origin",
    "IDENTIFIER": "identifier", "NAME": "name", "COMMENT": "comment",
    "STRUCTURE": "structure", "VERBATIM": "verbatim", "WIDTH": "width",
    "CONSTANTWIDTH": "constantwidth", "CURRENT": "current", "SHADER": "shader",
    "EYE": "eye", "NDC": "NDC",
}


def _argument(code, value, what):
    if code == "f":
        return _number(value, what)
    if code == "i":
        return _integer(value, what)
    if code == "s":
        return _string(value, what)
    if code == "t":
        return _integer(value, what) if isinstance(value, numbers.Integral) else _string(value, what)
    if code in "FIS":
        return _array(value, what, code.lower() if code != "F" else "f")
    if code == "P":
        items = _flat(value, what)
        if len(items) != 3:
            raise TypeError(f"{what}: expected a point of 3 numbers, not {len(items)}")
        return " ".join(_number(x, what) for x in items)
    if code in "MB":
        items = _flat(value, what)
        n = 16 if code == "M" else 6
        if len(items) != n:
            raise TypeError(f"{what}: expected {n} numbers, not {len(items)}")
        return _array(items, what, "f")
    if code == "b":
        if isinstance(value, str):
            return _string(value, what)
        return _argument("M", value, what)
    raise AssertionError(code)


def _request(name, code):
    positional = code.rstrip("*")
    takes_params = code.endswith("*")

    def method(self, *args, **kwargs):
        args = list(args)
        params = None
        if takes_params and args and isinstance(args[-1], dict):
            params = args.pop()
        if kwargs:
            if not takes_params:
                raise TypeError(f"{name}() takes no parameter list")
            params = {**(params or {}), **kwargs}
        if name in _COUNTS and len(args) == len(positional) + 1:
            at = _COUNTS[name]
            if isinstance(args[at], numbers.Integral):
                del args[at]
        if len(args) != len(positional):
            raise TypeError(f"{name}() takes {len(positional)} argument{'s' if len(positional) != 1 else ''}"
                            f"{' and a parameter dict' if takes_params else ''}, not {len(args)}")
        words = [name]
        for i, (c, value) in enumerate(zip(positional, args)):
            words.append(_argument(c, value, f"{name}: argument {i + 1}"))
        self._send(name, " ".join(words) + _params(params, name))

    method.__name__ = name
    method.__doc__ = f"Ri{name}: sent as the RIB request `{name}`."
    return method


class Ri:
    """The RenderMan Interface, spelled as the prman module spells it."""

    RENDER = "__render"
    INFINITY = 3.4028235e38
    # Filters, bases and their steps, error handlers, standard procedurals:
    # what C passes as functions or matrices, by the name RIB gives them.
    BoxFilter, TriangleFilter, CatmullRomFilter = "box", "triangle", "catmull-rom"
    GaussianFilter, SincFilter, MitchellFilter = "gaussian", "sinc", "mitchell"
    SeparableCatmullRomFilter, BlackmanHarrisFilter = "separable-catmull-rom", "blackman-harris"
    BezierBasis, BSplineBasis, CatmullRomBasis = "bezier", "b-spline", "catmull-rom"
    HermiteBasis, PowerBasis = "hermite", "power"
    BEZIERSTEP, BSPLINESTEP, CATMULLROMSTEP, HERMITESTEP, POWERSTEP = 3, 1, 1, 2, 4
    ErrorIgnore, ErrorPrint, ErrorAbort = "ignore", "print", "abort"
    ProcDelayedReadArchive, ProcRunProgram, ProcDynamicLoad = (
        "DelayedReadArchive", "RunProgram", "DynamicLoad")
    ProcFree = None

    def __init__(self):
        self._context = None
        self._lights = 0
        self._objects = 0
        self.images = {}

    # --- the stream ---------------------------------------------------

    def Begin(self, name=None):
        """``RENDER`` (or ``None``) renders; a file name writes RIB there."""
        if name is not None and name != self.RENDER and not isinstance(name, (str, os.PathLike)):
            raise TypeError(f"Begin: expected RENDER or a file name, not {type(name).__name__}")
        if self._context is not None:
            raise SheenError("Begin: a context is already open; call End first (or use GetContext/Context)")
        target = None if name in (None, "", self.RENDER) else os.fspath(name)
        self._context = _sheen.Context(target)
        self._lights = self._objects = 0
        self.images = {}

    def End(self):
        """Ends the context (a world still open is rendered). Returns the
        images of "memory" displays, by name, also kept as ``self.images``."""
        c = self._current("End")
        self._context = None
        images, problems = c.end()
        self.images = _images(images)
        _settle(problems)
        return self.images

    def GetContext(self):
        return self._context

    def Context(self, context):
        if context is not None and not isinstance(context, _sheen.Context):
            raise TypeError(f"Context: expected what GetContext returned, not {type(context).__name__}")
        self._context = context

    def _current(self, request):
        if self._context is None or self._context.ended():
            raise SheenError(f"{request} called before Begin (or after End)")
        return self._context

    def _send(self, request, text, block=0):
        c = self._current(request)
        _settle(c.send(text, block))

    # --- requests that are more than their RIB ------------------------

    def Declare(self, name, declaration):
        self._send("Declare", f"Declare {_string(name, 'Declare: name')} "
                              f"{_string(declaration, 'Declare: declaration')}")
        return name

    def LightSource(self, name, params=None, **kwargs):
        """Returns the light's handle (for ``Illuminate``)."""
        return self._light("LightSource", name, params, kwargs)

    def AreaLightSource(self, name, params=None, **kwargs):
        return self._light("AreaLightSource", name, params, kwargs)

    def _light(self, request, name, params, kwargs):
        self._current(request)
        self._lights += 1
        params = {**(params or {}), **kwargs}
        self._send(request, f"{request} {_string(name, request + ': name')} {self._lights}"
                            + _params(params, request))
        return self._lights

    def ObjectBegin(self):
        """Returns the object's handle (for ``ObjectInstance``)."""
        self._current("ObjectBegin")
        self._objects += 1
        self._send("ObjectBegin", f"ObjectBegin {self._objects}", block=1)
        return self._objects

    def ObjectEnd(self):
        self._send("ObjectEnd", "ObjectEnd", block=-1)

    def ArchiveBegin(self, name, params=None, **kwargs):
        params = {**(params or {}), **kwargs}
        self._send("ArchiveBegin", f"ArchiveBegin {_string(name, 'ArchiveBegin: name')}"
                   + _params(params, "ArchiveBegin"), block=1)
        return name

    def ArchiveEnd(self):
        self._send("ArchiveEnd", "ArchiveEnd", block=-1)

    def TransformPoints(self, fromspace, tospace, points):
        """The points (a sequence of (x, y, z), or a NumPy array of them)
        carried from space ``fromspace`` to ``tospace`` as the scene stands
        now: an n x 3 NumPy array of float32. The spaces are those of the C
        ``RiTransformPoints``; where C returns NULL (an unknown space, a
        matrix that cannot be inverted) this raises ``SheenError``."""
        import numpy as np

        for space in (fromspace, tospace):
            if not isinstance(space, str):
                raise TypeError(f"TransformPoints: expected a space name, not {type(space).__name__}")
        flat = _flat(points, "TransformPoints: points")
        if any(isinstance(x, str) for x in flat) or len(flat) % 3:
            raise TypeError("TransformPoints: expected points of three numbers each")
        c = self._current("TransformPoints")
        out, why = c.transform_points(fromspace, tospace, [float(x) for x in flat])
        if out is None:
            raise SheenError(f'TransformPoints: cannot transform from "{fromspace}" to "{tospace}": {why}')
        return np.array(out, dtype=np.float32).reshape(-1, 3)

    def ReadArchive(self, name, callback=None, params=None, **kwargs):
        params = {**(params or {}), **kwargs}
        self._send("ReadArchive", f"ReadArchive {_string(name, 'ReadArchive: name')}"
                   + _params(params, "ReadArchive"))

    def ArchiveRecord(self, kind, format, *args):
        """``"comment"`` (``# text``), ``"structure"`` (``##text``) or
        ``"verbatim"`` (the text as it is)."""
        if not isinstance(format, str):
            raise TypeError(f"ArchiveRecord: expected a format string, not {type(format).__name__}")
        text = format % args if args else format
        if kind == self.COMMENT:
            line = "# " + text
        elif kind == self.STRUCTURE:
            line = "##" + text
        elif kind == self.VERBATIM:
            line = text
        else:
            raise ValueError(f"ArchiveRecord: the kind is \"comment\", \"structure\" or \"verbatim\", not {kind!r}")
        self._send("ArchiveRecord", line.rstrip("\n") + "\n")

    def ErrorHandler(self, handler):
        if handler not in _ERROR_HANDLERS:
            raise ValueError(f"ErrorHandler: expected ErrorIgnore, ErrorPrint or ErrorAbort, not {handler!r}")
        self._send("ErrorHandler", f"ErrorHandler {_string(handler, 'ErrorHandler')}")

    def Procedural(self, data, bound, subdivide, free=None):
        """The standard procedurals (``ProcDelayedReadArchive``,
        ``ProcRunProgram``, ``ProcDynamicLoad``) become RIB ``Procedural``
        requests; a Python function is called at once with ``INFINITY`` for
        the detail, inside an attribute block, then ``free`` if given."""
        if subdivide in (self.ProcDelayedReadArchive, self.ProcRunProgram, self.ProcDynamicLoad):
            strings = _flat(data, "Procedural: data")
            self._send("Procedural", f"Procedural {_string(subdivide, 'Procedural')} "
                                     f"{_array(strings, 'Procedural: data', 's')} "
                                     f"{_argument('B', bound, 'Procedural: bound')}")
        elif callable(subdivide):
            _argument("B", bound, "Procedural: bound")
            self.AttributeBegin()
            try:
                subdivide(data, self.INFINITY)
            finally:
                self.AttributeEnd()
        else:
            raise TypeError("Procedural: the subdivide function is ProcDelayedReadArchive, ProcRunProgram, "
                            f"ProcDynamicLoad or a Python function, not {type(subdivide).__name__}")
        if callable(free):
            free(data)


for _name, _code in _REQUESTS.items():
    setattr(Ri, _name, _request(_name, _code))
for _name, _value in _TOKENS.items():
    setattr(Ri, _name, _value)
del _name, _code, _value
