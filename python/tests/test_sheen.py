"""The Python module against the renderer it wraps: the issue's plastic
sphere from sheen.Ri gives the bytes its RIB gives (as a file and as a
NumPy array through the "memory" display), Begin("file.rib") writes RIB
that `sheen rib --format` gives back unchanged, and bad input raises
Python exceptions with Sheen's located messages."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import sheen

ROOT = pathlib.Path(__file__).resolve().parents[2]
SPHERE_RIB = ROOT / "examples" / "c" / "sphere.rib"


def sheen_binary():
    path = pathlib.Path(os.environ.get("SHEEN_BIN", ROOT / "target" / "release" / "sheen"))
    if not path.exists():
        pytest.fail(f"the sheen binary is not built at {path} (cargo build --release)")
    return path


def plastic_sphere(ri, display, driver):
    """examples/c/sphere.rib, call by call."""
    ri.Format(96, 96, 1)
    ri.PixelSamples(2, 2)
    ri.Display(display, driver, ri.RGBA)
    ri.Projection(ri.ORTHOGRAPHIC)
    ri.ScreenWindow(-1.25, 1.25, -1.25, 1.25)
    ri.Translate(0, 0, 5)
    ri.WorldBegin()
    ri.LightSource(ri.AMBIENTLIGHT, {ri.INTENSITY: 0.2})
    ri.LightSource(ri.DISTANTLIGHT, {"intensity": [1], "from": np.array([-1, 1, -1], np.float32),
                                     "to": (0, 0, 0)})
    ri.AttributeBegin()
    ri.Color([1, 0.5, 0.2])
    ri.Surface(ri.PLASTIC, {"Kd": 0.6, "Ks": 0.5, "roughness": 0.15})
    ri.Sphere(1, -1, 1, 360)
    ri.AttributeEnd()
    ri.WorldEnd()


def test_the_plastic_sphere_from_python_is_the_bytes_of_its_rib(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    ri = sheen.Ri()
    ri.Begin(ri.RENDER)
    plastic_sphere(ri, "from_python.tif", ri.FILE)
    assert ri.End() == {}
    assert sheen.render(str(SPHERE_RIB)) == {}
    from_python = (tmp_path / "from_python.tif").read_bytes()
    from_rib = (tmp_path / "sphere_rib.tif").read_bytes()
    assert len(from_python) > 96 * 96 * 4
    assert from_python == from_rib

    # The same pixels as a NumPy array, through the memory display: the
    # TIFF holds them uncompressed, row by row.
    ri.Begin(ri.RENDER)
    plastic_sphere(ri, "sphere", "memory")
    images = ri.End()
    pixels = images["sphere"]
    assert pixels.shape == (96, 96, 4) and pixels.dtype == np.uint8
    assert pixels.tobytes() in from_rib
    assert pixels[48, 48, 3] == 255 and pixels[0, 0, 3] == 0
    # And from RIB text, through sheen.render.
    text = SPHERE_RIB.read_text().replace('"sphere_rib.tif" "file"', '"sphere" "memory"')
    assert np.array_equal(sheen.render(text)["sphere"], pixels)


def test_begin_with_a_file_name_writes_rib_that_formats_unchanged(tmp_path):
    out = tmp_path / "out.rib"
    ri = sheen.Ri()
    ri.Begin(str(out))
    plastic_sphere(ri, "sphere.tif", ri.FILE)
    ri.End()
    written = out.read_text()
    assert 'Surface "plastic" "Kd" [0.6] "Ks" [0.5] "roughness" [0.15]\n' in written
    formatted = subprocess.run([sheen_binary(), "rib", "--format", out], capture_output=True, text=True)
    assert formatted.returncode == 0, formatted.stderr
    assert formatted.stdout == written
    # And it renders what the calls render.
    os.chdir(tmp_path)
    sheen.render(str(out))
    sheen.render(str(SPHERE_RIB))
    assert (tmp_path / "sphere.tif").read_bytes() == (tmp_path / "sphere_rib.tif").read_bytes()


def test_numpy_arrays_go_wherever_an_array_goes():
    def square(ri, nverts, verts, points):
        ri.Begin(ri.RENDER)
        ri.Format(8, 8, 1)
        ri.Display("square", "memory", "rgba")
        ri.Projection("orthographic")
        ri.WorldBegin()
        ri.Translate(0, 0, 1)
        ri.PointsPolygons(nverts, verts, {"P": points, "constant color Cs": np.array([1, 0.5, 0])})
        ri.WorldEnd()
        return ri.End()["square"]

    ri = sheen.Ri()
    lists = square(ri, [4], [0, 1, 2, 3], [-0.5, -0.5, 0, 0.5, -0.5, 0, 0.5, 0.5, 0, -0.5, 0.5, 0])
    arrays = square(ri, np.array([4], np.int32), np.arange(4),
                    np.array([[-0.5, -0.5, 0], [0.5, -0.5, 0], [0.5, 0.5, 0], [-0.5, 0.5, 0]], np.float32))
    assert np.array_equal(lists, arrays)
    assert tuple(int(c) for c in arrays[4, 4]) == (255, 127, 0, 255)
    assert arrays[0, 0, 3] == 0


def test_a_wrong_type_raises_type_error_and_sends_nothing():
    ri = sheen.Ri()
    ri.Begin(ri.RENDER)
    ri.WorldBegin()
    with pytest.raises(TypeError, match="Sphere: argument 1: expected a number, not str"):
        ri.Sphere("one", -1, 1, 360)
    with pytest.raises(TypeError, match=r"Sphere\(\) takes 4 arguments and a parameter dict, not 3"):
        ri.Sphere(1, -1, 1)
    with pytest.raises(TypeError, match="parameter 'Kd': expected numbers or strings"):
        ri.Sphere(1, -1, 1, 360, {"Kd": object()})
    with pytest.raises(TypeError, match="holds both strings and numbers"):
        ri.Surface("plastic", {"Kd": [1, "x"]})
    with pytest.raises(TypeError, match="Format: argument 1: expected an integer"):
        ri.Format(1.5, 2, 1)
    ri.Sphere(1, -1, 1, 360)
    ri.WorldEnd()
    ri.End()


def test_calls_out_of_order_raise():
    ri = sheen.Ri()
    with pytest.raises(sheen.SheenError, match="^Sphere called before Begin"):
        ri.Sphere(1, -1, 1, 360)
    ri.Begin(ri.RENDER)
    with pytest.raises(sheen.SheenError, match="a context is already open"):
        ri.Begin(ri.RENDER)
    ri.End()
    with pytest.raises(sheen.SheenError, match="^WorldBegin called before Begin"):
        ri.WorldBegin()


def test_errors_carry_sheens_located_message():
    ri = sheen.Ri()
    ri.Begin(ri.RENDER)
    with pytest.raises(sheen.SheenError) as e:
        ri.Sphere(1, -1, 1, 360)
    assert str(e.value) == (
        "error: `Sphere` outside a world block is ignored\n"
        "  --> <Ri call 1>:1:1\n  |\n1 | Sphere 1 -1 1 360\n  | ^^^^^^\n  |\n"
        "  = is a `WorldBegin` missing? Geometry up to the next one is ignored without more messages")
    ri.End()
    with pytest.raises(sheen.SheenError) as e:
        sheen.render("WorldBegin\nSphere 1 -1 1 [360\nWorldEnd\n")
    assert str(e.value).startswith("error: this array is not closed before `WorldEnd`\n  --> <rib text>:2:15\n")


def test_check_reports_without_rendering(tmp_path):
    problems = sheen.check('Display "never.tif" "file" "rgb"\nWorldBegin\nSurfce "plastic"\nWorldEnd\n')
    assert len(problems) == 1 and problems[0].startswith("warning: unknown request `Surfce`"), problems
    assert sheen.check("WorldBegin\nWorldEnd\n") == []
    assert not (tmp_path / "never.tif").exists()


def test_shader_info_says_what_sheen_info_json_says():
    info = sheen.shader_info("plastic")
    out = subprocess.run([sheen_binary(), "info", "--json", "plastic"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert info == json.loads(out.stdout)
    assert info["type"] == "surface" and [p["name"] for p in info["parameters"]][:2] == ["Ka", "Kd"]
    with pytest.raises(sheen.SheenError, match="no shader called `nosuch`"):
        sheen.shader_info("nosuch")


def test_a_compiled_procedural_adds_its_spheres(tmp_path, monkeypatch):
    """examples/c/spheres_procedural.c, loaded from Python: its Ri calls
    find this module's interface, and the image is that of its spheres
    written directly in RIB."""
    monkeypatch.chdir(tmp_path)
    built = subprocess.run([os.environ.get("CC", "cc"), "-shared", "-fPIC", "-std=c99",
                            str(ROOT / "examples/c/spheres_procedural.c"),
                            "-I", str(ROOT / "crates/sheen-ri/include"), "-o", "spheres_procedural.so"],
                           capture_output=True, text=True)
    assert built.returncode == 0, built.stderr
    sheen.render(str(ROOT / "examples/c/spheres_procedural.rib"))
    sheen.render(str(ROOT / "examples/c/spheres.rib"))
    assert (tmp_path / "spheres_procedural.tif").read_bytes() == (tmp_path / "spheres.tif").read_bytes()
    with pytest.raises(sheen.SheenError, match="there is no procedural plug-in `trees.so`"):
        sheen.render('WorldBegin\nProcedural "DynamicLoad" ["trees" ""] [-1 1 -1 1 -1 1]\nWorldEnd\n')


def test_transform_points_between_the_scenes_spaces():
    # Worked by hand (as crates/sheen-ri/tests/c_programs.rs does for C):
    # object (1, 0, 0) scaled by 2, turned 90 degrees about z, moved by
    # (1, 2, 3): world (1, 4, 3); camera 5 back: (1, 4, 8); fov 90 on a 2:1
    # image of screen window x -2..2, y -1..1: raster (106.25, 25).
    ri = sheen.Ri()
    ri.Begin(ri.RENDER)
    ri.Format(200, 100, 1)
    ri.Projection(ri.PERSPECTIVE, {ri.FOV: 90})
    ri.Clipping(1, 100)
    ri.Translate(0, 0, 5)
    ri.WorldBegin()
    ri.Translate(1, 2, 3)
    ri.CoordinateSystem("mine")
    ri.Rotate(90, 0, 0, 1)
    ri.Scale(2, 2, 2)
    world = ri.TransformPoints("object", "world", np.array([[1, 0, 0], [0, 0, 0]]))
    assert world.shape == (2, 3) and world.dtype == np.float32
    assert np.allclose(world, [[1, 4, 3], [1, 2, 3]], atol=1e-5)
    depth = 100 / 99 * (1 - 1 / 8)
    assert np.allclose(ri.TransformPoints("object", "raster", [(1, 0, 0)]), [[106.25, 25, depth]], atol=1e-4)
    assert np.allclose(ri.TransformPoints("world", "mine", [0, 0, 0]), [[-1, -2, -3]], atol=1e-5)
    with pytest.raises(sheen.SheenError, match="there is no coordinate system called `nowhere`"):
        ri.TransformPoints("object", "nowhere", [1, 2, 3])
    with pytest.raises(TypeError):
        ri.TransformPoints("object", "world", [1, 2])
    with pytest.raises(TypeError):
        ri.TransformPoints("object", 3, [1, 2, 3])
    ri.WorldEnd()
    ri.End()
