//! The data `ri.h` declares: the standard tokens (`RI_FILE`, `RI_P`, …)
//! and the standard basis matrices (`RiBezierBasis`, …), exported under
//! their C names.
#![allow(non_upper_case_globals)]

use std::ffi::c_char;

/// An `RtToken` the library owns: a pointer to a constant C string.
#[repr(transparent)]
pub struct Token(*const c_char);

// SAFETY: the pointers are to string literals, never written.
unsafe impl Sync for Token {}

#[no_mangle]
pub static RI_FRAMEBUFFER: Token = Token(c"framebuffer".as_ptr());
#[no_mangle]
pub static RI_FILE: Token = Token(c"file".as_ptr());
#[no_mangle]
pub static RI_RGB: Token = Token(c"rgb".as_ptr());
#[no_mangle]
pub static RI_RGBA: Token = Token(c"rgba".as_ptr());
#[no_mangle]
pub static RI_RGBZ: Token = Token(c"rgbz".as_ptr());
#[no_mangle]
pub static RI_RGBAZ: Token = Token(c"rgbaz".as_ptr());
#[no_mangle]
pub static RI_A: Token = Token(c"a".as_ptr());
#[no_mangle]
pub static RI_Z: Token = Token(c"z".as_ptr());
#[no_mangle]
pub static RI_AZ: Token = Token(c"az".as_ptr());
#[no_mangle]
pub static RI_PERSPECTIVE: Token = Token(c"perspective".as_ptr());
#[no_mangle]
pub static RI_ORTHOGRAPHIC: Token = Token(c"orthographic".as_ptr());
#[no_mangle]
pub static RI_HIDDEN: Token = Token(c"hidden".as_ptr());
#[no_mangle]
pub static RI_PAINT: Token = Token(c"paint".as_ptr());
#[no_mangle]
pub static RI_CONSTANT: Token = Token(c"constant".as_ptr());
#[no_mangle]
pub static RI_SMOOTH: Token = Token(c"smooth".as_ptr());
#[no_mangle]
pub static RI_FLATNESS: Token = Token(c"flatness".as_ptr());
#[no_mangle]
pub static RI_FOV: Token = Token(c"fov".as_ptr());
#[no_mangle]
pub static RI_AMBIENTLIGHT: Token = Token(c"ambientlight".as_ptr());
#[no_mangle]
pub static RI_POINTLIGHT: Token = Token(c"pointlight".as_ptr());
#[no_mangle]
pub static RI_DISTANTLIGHT: Token = Token(c"distantlight".as_ptr());
#[no_mangle]
pub static RI_SPOTLIGHT: Token = Token(c"spotlight".as_ptr());
#[no_mangle]
pub static RI_INTENSITY: Token = Token(c"intensity".as_ptr());
#[no_mangle]
pub static RI_LIGHTCOLOR: Token = Token(c"lightcolor".as_ptr());
#[no_mangle]
pub static RI_FROM: Token = Token(c"from".as_ptr());
#[no_mangle]
pub static RI_TO: Token = Token(c"to".as_ptr());
#[no_mangle]
pub static RI_CONEANGLE: Token = Token(c"coneangle".as_ptr());
#[no_mangle]
pub static RI_CONEDELTAANGLE: Token = Token(c"conedeltaangle".as_ptr());
#[no_mangle]
pub static RI_BEAMDISTRIBUTION: Token = Token(c"beamdistribution".as_ptr());
#[no_mangle]
pub static RI_MATTE: Token = Token(c"matte".as_ptr());
#[no_mangle]
pub static RI_METAL: Token = Token(c"metal".as_ptr());
#[no_mangle]
pub static RI_SHINYMETAL: Token = Token(c"shinymetal".as_ptr());
#[no_mangle]
pub static RI_PLASTIC: Token = Token(c"plastic".as_ptr());
#[no_mangle]
pub static RI_PAINTEDPLASTIC: Token = Token(c"paintedplastic".as_ptr());
#[no_mangle]
pub static RI_KA: Token = Token(c"Ka".as_ptr());
#[no_mangle]
pub static RI_KD: Token = Token(c"Kd".as_ptr());
#[no_mangle]
pub static RI_KS: Token = Token(c"Ks".as_ptr());
#[no_mangle]
pub static RI_ROUGHNESS: Token = Token(c"roughness".as_ptr());
#[no_mangle]
pub static RI_KR: Token = Token(c"Kr".as_ptr());
#[no_mangle]
pub static RI_TEXTURENAME: Token = Token(c"texturename".as_ptr());
#[no_mangle]
pub static RI_SPECULARCOLOR: Token = Token(c"specularcolor".as_ptr());
#[no_mangle]
pub static RI_DEPTHCUE: Token = Token(c"depthcue".as_ptr());
#[no_mangle]
pub static RI_FOG: Token = Token(c"fog".as_ptr());
#[no_mangle]
pub static RI_BUMPY: Token = Token(c"bumpy".as_ptr());
#[no_mangle]
pub static RI_MINDISTANCE: Token = Token(c"mindistance".as_ptr());
#[no_mangle]
pub static RI_MAXDISTANCE: Token = Token(c"maxdistance".as_ptr());
#[no_mangle]
pub static RI_BACKGROUND: Token = Token(c"background".as_ptr());
#[no_mangle]
pub static RI_DISTANCE: Token = Token(c"distance".as_ptr());
#[no_mangle]
pub static RI_AMPLITUDE: Token = Token(c"amplitude".as_ptr());
#[no_mangle]
pub static RI_RASTER: Token = Token(c"raster".as_ptr());
#[no_mangle]
pub static RI_SCREEN: Token = Token(c"screen".as_ptr());
#[no_mangle]
pub static RI_CAMERA: Token = Token(c"camera".as_ptr());
#[no_mangle]
pub static RI_WORLD: Token = Token(c"world".as_ptr());
#[no_mangle]
pub static RI_OBJECT: Token = Token(c"object".as_ptr());
#[no_mangle]
pub static RI_INSIDE: Token = Token(c"inside".as_ptr());
#[no_mangle]
pub static RI_OUTSIDE: Token = Token(c"outside".as_ptr());
#[no_mangle]
pub static RI_LH: Token = Token(c"lh".as_ptr());
#[no_mangle]
pub static RI_RH: Token = Token(c"rh".as_ptr());
#[no_mangle]
pub static RI_P: Token = Token(c"P".as_ptr());
#[no_mangle]
pub static RI_PZ: Token = Token(c"Pz".as_ptr());
#[no_mangle]
pub static RI_PW: Token = Token(c"Pw".as_ptr());
#[no_mangle]
pub static RI_N: Token = Token(c"N".as_ptr());
#[no_mangle]
pub static RI_NP: Token = Token(c"Np".as_ptr());
#[no_mangle]
pub static RI_CS: Token = Token(c"Cs".as_ptr());
#[no_mangle]
pub static RI_OS: Token = Token(c"Os".as_ptr());
#[no_mangle]
pub static RI_S: Token = Token(c"s".as_ptr());
#[no_mangle]
pub static RI_T: Token = Token(c"t".as_ptr());
#[no_mangle]
pub static RI_ST: Token = Token(c"st".as_ptr());
#[no_mangle]
pub static RI_BILINEAR: Token = Token(c"bilinear".as_ptr());
#[no_mangle]
pub static RI_BICUBIC: Token = Token(c"bicubic".as_ptr());
#[no_mangle]
pub static RI_LINEAR: Token = Token(c"linear".as_ptr());
#[no_mangle]
pub static RI_CUBIC: Token = Token(c"cubic".as_ptr());
#[no_mangle]
pub static RI_PRIMITIVE: Token = Token(c"primitive".as_ptr());
#[no_mangle]
pub static RI_INTERSECTION: Token = Token(c"intersection".as_ptr());
#[no_mangle]
pub static RI_UNION: Token = Token(c"union".as_ptr());
#[no_mangle]
pub static RI_DIFFERENCE: Token = Token(c"difference".as_ptr());
#[no_mangle]
pub static RI_WRAP: Token = Token(c"wrap".as_ptr());
#[no_mangle]
pub static RI_NOWRAP: Token = Token(c"nowrap".as_ptr());
#[no_mangle]
pub static RI_PERIODIC: Token = Token(c"periodic".as_ptr());
#[no_mangle]
pub static RI_NONPERIODIC: Token = Token(c"nonperiodic".as_ptr());
#[no_mangle]
pub static RI_CLAMP: Token = Token(c"clamp".as_ptr());
#[no_mangle]
pub static RI_BLACK: Token = Token(c"black".as_ptr());
#[no_mangle]
pub static RI_IGNORE: Token = Token(c"ignore".as_ptr());
#[no_mangle]
pub static RI_PRINT: Token = Token(c"print".as_ptr());
#[no_mangle]
pub static RI_ABORT: Token = Token(c"abort".as_ptr());
#[no_mangle]
pub static RI_HANDLER: Token = Token(c"handler".as_ptr());
#[no_mangle]
pub static RI_ORIGIN: Token = Token(c"origin".as_ptr());
#[no_mangle]
pub static RI_IDENTIFIER: Token = Token(c"identifier".as_ptr());
#[no_mangle]
pub static RI_NAME: Token = Token(c"name".as_ptr());
#[no_mangle]
pub static RI_COMMENT: Token = Token(c"comment".as_ptr());
#[no_mangle]
pub static RI_STRUCTURE: Token = Token(c"structure".as_ptr());
#[no_mangle]
pub static RI_VERBATIM: Token = Token(c"verbatim".as_ptr());
#[no_mangle]
pub static RI_WIDTH: Token = Token(c"width".as_ptr());
#[no_mangle]
pub static RI_CONSTANTWIDTH: Token = Token(c"constantwidth".as_ptr());
#[no_mangle]
pub static RI_CURRENT: Token = Token(c"current".as_ptr());
#[no_mangle]
pub static RI_SHADER: Token = Token(c"shader".as_ptr());
#[no_mangle]
pub static RI_EYE: Token = Token(c"eye".as_ptr());
#[no_mangle]
pub static RI_NDC: Token = Token(c"NDC".as_ptr());

/// Rows; row 0 multiplies t³.
#[no_mangle]
pub static RiBezierBasis: [[f32; 4]; 4] =
    [[-1.0, 3.0, -3.0, 1.0], [3.0, -6.0, 3.0, 0.0], [-3.0, 3.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]];
#[no_mangle]
pub static RiBSplineBasis: [[f32; 4]; 4] = [
    [-1.0 / 6.0, 0.5, -0.5, 1.0 / 6.0],
    [0.5, -1.0, 0.5, 0.0],
    [-0.5, 0.0, 0.5, 0.0],
    [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0, 0.0],
];
#[no_mangle]
pub static RiCatmullRomBasis: [[f32; 4]; 4] =
    [[-0.5, 1.5, -1.5, 0.5], [1.0, -2.5, 2.0, -0.5], [-0.5, 0.0, 0.5, 0.0], [0.0, 1.0, 0.0, 0.0]];
#[no_mangle]
pub static RiHermiteBasis: [[f32; 4]; 4] =
    [[2.0, 1.0, -2.0, 1.0], [-3.0, -2.0, 3.0, -1.0], [0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]];
#[no_mangle]
pub static RiPowerBasis: [[f32; 4]; 4] =
    [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]];
