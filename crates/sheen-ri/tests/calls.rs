//! The `V` procedures called from Rust as a C program would call them: how
//! many values each parameter takes (declarations × class counts), what
//! RIB they write, and that a scene made of objects, motion and meshes
//! renders the same through the interface as through RIB. Each test runs
//! on its own thread, and the interface's state is per thread.

use sheen_ri::*;
use std::ffi::{c_char, c_void, CString};
use std::path::PathBuf;

/// Owns the C strings and values of one parameter list.
#[derive(Default)]
struct List {
    tokens: Vec<CString>,
    values: Vec<Box<dyn std::any::Any>>,
    ptrs: Vec<*const c_void>,
}

impl List {
    fn floats(mut self, token: &str, v: &[f32]) -> List {
        let b: Box<Vec<f32>> = Box::new(v.to_vec());
        self.ptrs.push(b.as_ptr() as *const c_void);
        self.values.push(b);
        self.tokens.push(CString::new(token).unwrap());
        self
    }

    fn ints(mut self, token: &str, v: &[i32]) -> List {
        let b: Box<Vec<i32>> = Box::new(v.to_vec());
        self.ptrs.push(b.as_ptr() as *const c_void);
        self.values.push(b);
        self.tokens.push(CString::new(token).unwrap());
        self
    }

    fn strings(mut self, token: &str, v: &[&str]) -> List {
        let owned: Vec<CString> = v.iter().map(|s| CString::new(*s).unwrap()).collect();
        let ptrs: Box<Vec<*const c_char>> = Box::new(owned.iter().map(|s| s.as_ptr()).collect());
        self.ptrs.push(ptrs.as_ptr() as *const c_void);
        self.values.push(Box::new(owned));
        self.values.push(ptrs);
        self.tokens.push(CString::new(token).unwrap());
        self
    }

    /// n, tokens, parms for a `V` call.
    fn args(&self) -> (i32, Vec<*const c_char>, Vec<*const c_void>) {
        (self.tokens.len() as i32, self.tokens.iter().map(|t| t.as_ptr()).collect(), self.ptrs.clone())
    }
}

fn c(s: &str) -> CString {
    CString::new(s).unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sheen-ri-calls-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The RIB that `calls` write between `RiBegin(file)` and `RiEnd`.
fn rib_of(name: &str, calls: impl FnOnce()) -> String {
    let dir = scratch(name);
    let file = dir.join("out.rib");
    let path = c(file.to_str().unwrap());
    unsafe { RiBegin(path.as_ptr()) };
    calls();
    RiEnd();
    let text = std::fs::read_to_string(&file).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    text
}

macro_rules! v {
    ($f:ident($($a:expr),*), $list:expr) => {{
        let list = $list;
        let (n, t, p) = list.args();
        unsafe { $f($($a,)* n, t.as_ptr() as _, p.as_ptr() as _) }
    }};
}

#[test]
fn mesh_values_are_counted_by_class() {
    let rib = rib_of("mesh", || {
        // Two quads sharing an edge: 6 points, 2 faces, 8 corners.
        let nverts = [4, 4];
        let verts = [0, 1, 4, 3, 1, 2, 5, 4];
        let p: Vec<f32> = (0..18).map(|i| i as f32).collect();
        let list = List::default()
            .floats("P", &p)
            .floats("Cs", &[0.5; 18])
            .floats("uniform float id", &[1.0, 2.0])
            .floats("facevarying float[2] st", &[0.25; 16])
            .ints("constant integer flag", &[7]);
        v!(RiPointsPolygonsV(2, nverts.as_ptr(), verts.as_ptr()), list);
    });
    let p = (0..18).map(|i| i.to_string()).collect::<Vec<_>>().join(" ");
    let st = ["0.25"; 16].join(" ");
    assert_eq!(
        rib,
        format!(
            "PointsPolygons [4 4] [0 1 4 3 1 2 5 4] \"P\" [{p}] \"Cs\" [{}] \"uniform float id\" [1 2] \
             \"facevarying float[2] st\" [{st}] \"constant integer flag\" [7]\n",
            ["0.5"; 18].join(" ")
        )
    );
}

#[test]
fn patch_meshes_and_curves_follow_the_basis_steps() {
    let rib = rib_of("patches", || {
        unsafe {
            RiBasis(RiBSplineBasis.as_ptr() as _, 1, RiCatmullRomBasis.as_ptr() as _, 1);
        }
        // Bicubic 5×4, b-spline step 1, nonperiodic: 2×1 patches, 3×2 varying.
        let kind = c("bicubic");
        let wrap = c("nonperiodic");
        let list = List::default()
            .floats("P", &[0.0; 60])
            .floats("varying float w", &[1.0; 6])
            .floats("uniform float u", &[2.0; 2]);
        v!(RiPatchMeshV(kind.as_ptr(), 5, wrap.as_ptr(), 4, wrap.as_ptr()), list);
        // Cubic curves of 4 and 6 vertices, v step 1: 1 + 3 segments, 4 + 2 varying.
        let cubic = c("cubic");
        let nv = [4, 6];
        let list = List::default().floats("P", &[0.0; 30]).floats("width", &[0.1; 6]);
        v!(RiCurvesV(cubic.as_ptr(), 2, nv.as_ptr(), wrap.as_ptr()), list);
        // An attribute block keeps its basis to itself.
        RiAttributeBegin();
        unsafe { RiBasis(RiBezierBasis.as_ptr() as _, 3, RiBezierBasis.as_ptr() as _, 3) };
        RiAttributeEnd();
        let list = List::default().floats("P", &[0.0; 12]).floats("width", &[0.1; 3]);
        v!(RiCurvesV(cubic.as_ptr(), 1, [4].as_ptr(), wrap.as_ptr()), list);
    });
    let lines: Vec<&str> = rib.lines().collect();
    assert_eq!(lines[0], "Basis \"b-spline\" 1 \"catmull-rom\" 1");
    assert!(
        lines[1].starts_with("PatchMesh \"bicubic\" 5 \"nonperiodic\" 4 \"nonperiodic\" \"P\" ["),
        "{}",
        lines[1]
    );
    assert!(
        lines[1].ends_with("\"varying float w\" [1 1 1 1 1 1] \"uniform float u\" [2 2]"),
        "{}",
        lines[1]
    );
    assert!(lines[2].ends_with("\"width\" [0.1 0.1 0.1 0.1 0.1 0.1]"), "{}", lines[2]);
    assert_eq!(lines[3..6], ["AttributeBegin", "Basis \"bezier\" 3 \"bezier\" 3", "AttributeEnd"]);
    // Back to catmull-rom step 1: 4 vertices are 1 segment, 2 varying.
    assert!(lines[6].ends_with("\"width\" [0.1 0.1]"), "{}", lines[6]);
}

#[test]
fn undeclared_shader_parameters_take_the_shaders_types() {
    let rib = rib_of("shader", || {
        let name = c("anisotropic");
        let list = List::default()
            .floats("xdir", &[1.0, 0.0, 0.0])
            .floats("xroughness", &[0.2])
            .floats("Kd", &[0.7]);
        v!(RiSurfaceV(name.as_ptr()), list);
    });
    assert_eq!(rib, "Surface \"anisotropic\" \"xdir\" [1 0 0] \"xroughness\" [0.2] \"Kd\" [0.7]\n");
}

#[test]
fn declared_tokens_subdivision_meshes_and_quadrics() {
    let rib = rib_of("declared", || {
        let (name, decl) = (c("tint"), c("varying color"));
        let token = unsafe { RiDeclare(name.as_ptr() as _, decl.as_ptr() as _) };
        assert!(!token.is_null());
        let scheme = c("catmull-clark");
        let crease = c("crease");
        let tags = [crease.as_ptr()];
        let nv = [4];
        let verts = [0, 1, 2, 3];
        let nargs = [2, 1];
        let ints = [0, 1];
        let floats = [2.5f32];
        let list = List::default().floats("P", &[0.0; 12]).floats("tint", &[1.0; 12]);
        v!(
            RiSubdivisionMeshV(
                scheme.as_ptr() as _,
                1,
                nv.as_ptr(),
                verts.as_ptr(),
                1,
                tags.as_ptr() as _,
                nargs.as_ptr(),
                ints.as_ptr(),
                floats.as_ptr()
            ),
            list
        );
        let list = List::default().floats("tint", &[0.5; 12]).strings("constant string label", &["a b"]);
        v!(RiTorusV(1.0, 0.25, 0.0, 360.0, 360.0), list);
        let p1 = [1.0f32, 0.0, -1.0];
        let p2 = [0.5f32, 0.5, 1.0];
        v!(RiHyperboloidV(p1.as_ptr(), p2.as_ptr(), 270.0), List::default());
    });
    let lines: Vec<&str> = rib.lines().collect();
    assert_eq!(lines[0], "Declare \"tint\" \"varying color\"");
    assert_eq!(
        lines[1],
        "SubdivisionMesh \"catmull-clark\" [4] [0 1 2 3] [\"crease\"] [2 1] [0 1] [2.5] \"P\" [0 0 0 0 0 0 0 0 0 0 0 0] \
         \"varying color tint\" [1 1 1 1 1 1 1 1 1 1 1 1]"
    );
    assert_eq!(
        lines[2],
        "Torus 1 0.25 0 360 360 \"varying color tint\" [0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5] \
         \"constant string label\" [\"a b\"]"
    );
    assert_eq!(lines[3], "Hyperboloid 1 0 -1 0.5 0.5 1 270");
}

/// Renders `calls` at 24×24 into `dir/name`, then the same scene as RIB
/// text through the reader: the two files' bytes.
fn both_ways(name: &str, calls: impl Fn(), rib: &str) -> (Vec<u8>, Vec<u8>) {
    let dir = scratch(name);
    let image = dir.join("c.tif");
    let display = c(image.to_str().unwrap());
    let (file, rgba) = (c("file"), c("rgba"));
    unsafe {
        RiBegin(std::ptr::null());
        RiFormat(24, 24, 1.0);
        RiDisplayV(display.as_ptr(), file.as_ptr(), rgba.as_ptr(), 0, std::ptr::null(), std::ptr::null());
    }
    calls();
    RiEnd();
    let from_c = std::fs::read(&image).expect("the program's image");
    let text =
        format!("Format 24 24 1\nDisplay \"{}\" \"file\" \"rgba\"\n{rib}", dir.join("rib.tif").display());
    let rib_file = dir.join("scene.rib");
    std::fs::write(&rib_file, text).unwrap();
    // The same calls through the interface's RIB reader path.
    let map = sheen_diag::SourceMap::new();
    let reporter = sheen_diag::CollectingReporter::default();
    let mut loader = sheen_scene::FileShaderLoader::from_env();
    let settings = sheen_front::progress::settings(None, true);
    let mut sink = sheen_front::RenderSink { reporter: &reporter, settings: &settings, stats: false };
    {
        let mut scene = sheen_scene::Scene::new(&map, &reporter, &mut loader, &mut sink);
        sheen_rib::read_file(&rib_file, &map, &mut scene, &reporter).unwrap();
        scene.finish();
    }
    let errors: Vec<_> = reporter.take().into_iter().filter(|d| d.is_error()).collect();
    assert!(errors.is_empty(), "{errors:?}");
    let from_rib = std::fs::read(dir.join("rib.tif")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    (from_c, from_rib)
}

#[test]
fn objects_motion_and_procedurals_render_as_their_rib() {
    let calls = || unsafe {
        let none = std::ptr::null();
        RiTranslate(0.0, 0.0, 5.0);
        RiWorldBegin();
        let object = RiObjectBegin();
        RiSphereV(0.5, -0.5, 0.5, 360.0, 0, none, std::ptr::null());
        RiObjectEnd();
        RiTranslate(-0.6, 0.0, 0.0);
        RiObjectInstance(object);
        RiTranslate(1.2, 0.0, 0.0);
        RiObjectInstance(object);
        RiMotionBeginV(2, [0.0f32, 1.0].as_ptr());
        RiTranslate(0.0, 0.6, 0.0);
        RiTranslate(0.0, 0.7, 0.0);
        RiMotionEnd();
        // A program's own procedural runs at once, in an attribute block.
        extern "C" fn disk(_: *mut c_void, _: f32) {
            unsafe {
                RiColor([0.0f32, 1.0, 0.0].as_ptr());
                RiDiskV(0.0, 0.3, 360.0, 0, std::ptr::null(), std::ptr::null());
            }
        }
        let bound = [-1.0f32, 1.0, -1.0, 1.0, -1.0, 1.0];
        RiProcedural(std::ptr::null_mut(), bound.as_ptr(), Some(disk), None);
        RiSphereV(0.2, -0.2, 0.2, 360.0, 0, none, std::ptr::null());
        RiWorldEnd();
    };
    let rib = "Translate 0 0 5\nWorldBegin\nObjectBegin 1\nSphere 0.5 -0.5 0.5 360\nObjectEnd\nTranslate -0.6 0 0\n\
               ObjectInstance 1\nTranslate 1.2 0 0\nObjectInstance 1\nMotionBegin [0 1]\nTranslate 0 0.6 0\n\
               Translate 0 0.7 0\nMotionEnd\nAttributeBegin\nColor [0 1 0]\nDisk 0 0.3 360\nAttributeEnd\n\
               Sphere 0.2 -0.2 0.2 360\nWorldEnd\n";
    let (from_c, from_rib) = both_ways("objects", calls, rib);
    assert!(from_c == from_rib, "the interface's image differs from the RIB's");
    // Something was drawn: the spheres (white) and the procedural's disk
    // (green) both cover pixels.
    let mut decoder = tiff::decoder::Decoder::new(std::io::Cursor::new(from_c)).unwrap();
    let tiff::decoder::DecodingResult::U8(pixels) = decoder.read_image().unwrap() else {
        panic!("8-bit RGBA")
    };
    let px: Vec<&[u8]> = pixels.chunks(4).collect();
    let green = px.iter().filter(|p| p[1] > 60 && p[0] < 30 && p[2] < 30).count();
    let white = px.iter().filter(|p| p[0] > 200 && p[1] > 200).count();
    assert!(green > 10 && white > 10, "green {green}, white {white}");
}
