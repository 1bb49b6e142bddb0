//! `ShaderLayer` and `ConnectShaderLayers`: the layers a primitive gets,
//! and every mistake in them as one located message.

mod common;

use common::{program, run_with, TestLoader, C, F};
use sheen_rsl::ast::ShaderKind;
use sheen_rsl::{ParamOverride, ParamValue, ShaderProgram};
use sheen_scene::ShaderInstance;
use std::sync::Arc;

/// The standard test shaders, and `texmap` with an output `varying color
/// Cout` and a varying input `Cin`.
fn loader() -> TestLoader {
    let mut l = TestLoader::default();
    let mut texmap: ShaderProgram =
        (*program(ShaderKind::Surface, "texmap", &[("Kd", F), ("Cout", C), ("Cin", C)])).clone();
    texmap.params[1].output = true;
    texmap.params[1].varying = true;
    texmap.params[2].varying = true;
    l.programs.push(Arc::new(texmap));
    l
}

fn run(text: &str) -> (Vec<sheen_scene::Frame>, String) {
    run_with(text, &mut loader())
}

/// Each `ShaderLayer` links its group again: a primitive gets the layers
/// declared before it, parameters one layer after another (the RIB values
/// of each layer moved with them), names found last layer first; a
/// `Surface` replaces the group, and attribute blocks save and restore it.
#[test]
fn layers_link_into_one_shader_with_each_layers_parameters() {
    let (frames, diags) = run(
        "WorldBegin\nShaderLayer \"surface\" \"texmap\" \"a\" \"Kd\" [0.5]\nSphere 1 -1 1 360\n\
         ShaderLayer \"surface\" \"matte\" \"b\" \"Kd\" [0.25]\nConnectShaderLayers \"surface\" \"a\" \"Cout\" \"b\" \"Cs\"\n\
         Sphere 1 -1 1 360\nAttributeBegin\nShaderLayer \"surface\" \"plastic\" \"c\"\nSphere 1 -1 1 360\n\
         Surface \"matte\"\nShaderLayer \"surface\" \"plastic\" \"a\"\nSphere 1 -1 1 360\nAttributeEnd\n\
         ShaderLayer \"Displacement\" \"bumpy\" \"d\"\nSphere 1 -1 1 360\nWorldEnd",
    );
    assert_eq!(diags, "");
    let surface =
        |k: usize| -> Arc<ShaderInstance> { frames[0].primitives[k].attributes.surface.clone().unwrap() };
    let names = |s: &ShaderInstance| s.program.params.iter().map(|p| p.name.clone()).collect::<Vec<_>>();
    assert_eq!(surface(0).program.name, "texmap");
    let two = surface(1);
    assert_eq!(two.program.name, "texmap+matte");
    assert_eq!(names(&two), ["Kd", "Cout", "Cin", "Ka", "Kd"]);
    let f = |v: f32| ParamValue::Floats(vec![v]);
    assert_eq!(
        two.overrides,
        [ParamOverride { index: 0, value: f(0.5) }, ParamOverride { index: 4, value: f(0.25) }]
    );
    assert_eq!(two.program.param("Kd").map(|(i, _)| i), Some(4));
    assert_eq!(surface(2).program.name, "texmap+matte+plastic");
    assert_eq!(surface(3).program.name, "plastic");
    assert!(Arc::ptr_eq(&surface(4), &two));
    assert!(frames[0].primitives[3].attributes.displacement.is_none());
    let displacement = frames[0].primitives[4].attributes.displacement.clone().unwrap();
    assert_eq!(displacement.program.name, "bumpy");
}

/// Layers run in the order they are declared, so a connection can only
/// feed a later layer: one that closes a cycle, feeds its own layer or an
/// earlier one is an error that says so.
#[test]
fn a_layer_cycle_or_a_backward_connection_is_one_error_each() {
    let (_, diags) = run("WorldBegin\nShaderLayer \"surface\" \"texmap\" \"a\"\nShaderLayer \"surface\" \"texmap\" \"b\"\nConnectShaderLayers \"surface\" \"a\" \"Cout\" \"b\" \"Cin\"\nConnectShaderLayers \"surface\" \"b\" \"Cout\" \"a\" \"Cin\"\nConnectShaderLayers \"surface\" \"a\" \"Cout\" \"a\" \"Cin\"\nShaderLayer \"surface\" \"matte\" \"c\"\nConnectShaderLayers \"surface\" \"c\" \"Kd\" \"b\" \"Kd\"\nSphere 1 -1 1 360\nWorldEnd");
    assert_eq!(
        diags,
        "error: this connection closes a cycle of layers (`a` → `b` → `a`): layers run in the order they are declared, so `a` has run before `b` and cannot take its output; ignoring it\n  --> t.rib:5:42\n  |\n2 | ShaderLayer \"surface\" \"texmap\" \"a\"\n  |                                --- declared here\n  .\n5 | ConnectShaderLayers \"surface\" \"b\" \"Cout\" \"a\" \"Cin\"\n  |                                          ^^^\n\nerror: layer `a` cannot feed itself: its `Cout` is known only once it has run; ignoring this connection\n  --> t.rib:6:42\n  |\n2 | ShaderLayer \"surface\" \"texmap\" \"a\"\n  |                                --- declared here\n  .\n6 | ConnectShaderLayers \"surface\" \"a\" \"Cout\" \"a\" \"Cin\"\n  |                                          ^^^\n\nerror: layer `b` runs before layer `c` (layers run in the order they are declared), so it cannot take its output; ignoring this connection\n  --> t.rib:8:40\n  |\n3 | ShaderLayer \"surface\" \"texmap\" \"b\"\n  |                                --- declared here\n  .\n8 | ConnectShaderLayers \"surface\" \"c\" \"Kd\" \"b\" \"Kd\"\n  |                                        ^^^\n\n"
    );
}

/// A name that is no layer, or neither a parameter of the layer nor a
/// global, is one error with a suggestion; a global the layer has no
/// parameter for (`Cs`) is a fine input.
#[test]
fn unknown_layers_outputs_and_inputs_are_one_error_each() {
    let (_, diags) = run("WorldBegin\nShaderLayer \"surface\" \"texmap\" \"a\"\nShaderLayer \"surface\" \"matte\" \"b\"\nConnectShaderLayers \"surface\" \"a\" \"Cout\" \"bb\" \"Kd\"\nConnectShaderLayers \"surface\" \"a\" \"Cot\" \"b\" \"Kd\"\nConnectShaderLayers \"surface\" \"a\" \"Cout\" \"b\" \"Kx\"\nConnectShaderLayers \"surface\" \"a\" \"Cout\" \"b\" \"Cs\"\nSphere 1 -1 1 360\nWorldEnd");
    assert_eq!(
        diags,
        "error: there is no surface layer called `bb` here; ignoring this connection\n  --> t.rib:4:42\n  |\n4 | ConnectShaderLayers \"surface\" \"a\" \"Cout\" \"bb\" \"Kd\"\n  |                                          ^^^^\n  |\n  = did you mean `b`?\n\nerror: layer `a` (shader `texmap`) has no parameter `Cot`, and no global variable has that name; ignoring this connection\n  --> t.rib:5:35\n  |\n5 | ConnectShaderLayers \"surface\" \"a\" \"Cot\" \"b\" \"Kd\"\n  |                                   ^^^^^\n  |\n  = did you mean `Cout`?\n\nerror: layer `b` (shader `matte`) has no parameter `Kx`, and no global variable has that name; ignoring this connection\n  --> t.rib:6:46\n  |\n6 | ConnectShaderLayers \"surface\" \"a\" \"Cout\" \"b\" \"Kx\"\n  |                                              ^^^^\n  |\n  = did you mean `Ka`?\n\n"
    );
}

/// Types must agree (a float may feed a triple), and a varying value
/// cannot feed a uniform input.
#[test]
fn a_connection_between_types_that_do_not_convert_is_an_error() {
    let (_, diags) = run("WorldBegin\nShaderLayer \"surface\" \"texmap\" \"a\"\nShaderLayer \"surface\" \"plastic\" \"b\"\nConnectShaderLayers \"surface\" \"a\" \"Cout\" \"b\" \"Kd\"\nConnectShaderLayers \"surface\" \"a\" \"Cout\" \"b\" \"specularcolor\"\nConnectShaderLayers \"surface\" \"a\" \"Kd\" \"b\" \"specularcolor\"\nSphere 1 -1 1 360\nWorldEnd");
    assert_eq!(
        diags,
        "error: `Cout` of layer `a` is a varying color, but `Kd` of layer `b` is a uniform float: a connection needs the same type (or a float into a triple); ignoring it\n  --> t.rib:4:46\n  |\n4 | ConnectShaderLayers \"surface\" \"a\" \"Cout\" \"b\" \"Kd\"\n  |                                   ------     ^^^^\n  |                                   |           \n  |                                   varying color\n\nerror: `Cout` of layer `a` is varying, but `specularcolor` of layer `b` is uniform and holds one value for the whole grid; ignoring this connection\n  --> t.rib:5:46\n  |\n5 | ConnectShaderLayers \"surface\" \"a\" \"Cout\" \"b\" \"specularcolor\"\n  |                                              ^^^^^^^^^^^^^^^\n  |\n  = declare `specularcolor` varying in shader `plastic` to take a value per point\n\n"
    );
}

/// A layer whose shader is missing or of the wrong kind is one error, and
/// connections naming it say nothing more; a kind that cannot be layered
/// is a warning once, a misspelt one an error; a connection with no
/// layers, or a second layer of one name, one error each.
#[test]
fn layers_that_cannot_be_had_are_one_error_each() {
    let (_, diags) = run("WorldBegin\nShaderLayer \"surface\" \"texmapp\" \"a\"\nShaderLayer \"surface\" \"texmap\" \"b\"\nConnectShaderLayers \"surface\" \"a\" \"Cout\" \"b\" \"Cin\"\nShaderLayer \"surface\" \"pointlight\" \"c\"\nConnectShaderLayers \"surface\" \"b\" \"Cout\" \"c\" \"Cin\"\nShaderLayer \"imager\" \"background\" \"d\"\nShaderLayer \"imager\" \"background\" \"e\"\nShaderLayer \"surfce\" \"matte\" \"d\"\nConnectShaderLayers \"displacement\" \"a\" \"Cout\" \"b\" \"Cin\"\nShaderLayer \"surface\" \"matte\" \"b\"\nSphere 1 -1 1 360\nWorldEnd");
    assert_eq!(
        diags,
        "error: no shader called `texmapp` on the shader search path (searched: . (the current directory), @ (built in)); the layer is left out\n  --> t.rib:2:13\n  |\n2 | ShaderLayer \"surface\" \"texmapp\" \"a\"\n  |             ^^^^^^^^^\n  |\n  = did you mean `texmap`?\n\nerror: `pointlight` is a light shader, but `ShaderLayer` needs a surface shader; the layer is left out\n  --> t.rib:5:13\n  |\n5 | ShaderLayer \"surface\" \"pointlight\" \"c\"\n  |             ^^^^^^^^^\n\nwarning: Sheen layers surface, displacement and light shaders, not imager shaders; ignoring this `ShaderLayer`\n  --> t.rib:7:13\n  |\n7 | ShaderLayer \"imager\" \"background\" \"d\"\n  |             ^^^^^^^^\n  |\n  = later imager layers are ignored without a warning\n\nerror: `ShaderLayer` layers \"surface\", \"displacement\" or \"light\" shaders, not \"surfce\"; ignoring it\n  --> t.rib:9:13\n  |\n9 | ShaderLayer \"surfce\" \"matte\" \"d\"\n  |             ^^^^^^^^\n  |\n  = did you mean \"surface\"?\n\nerror: there are no displacement layers here to connect: `ShaderLayer \"displacement\" …` declares them first; ignoring this connection\n   --> t.rib:10:1\n   |\n10 | ConnectShaderLayers \"displacement\" \"a\" \"Cout\" \"b\" \"Cin\"\n   | ^^^^^^^^^^^^^^^^^^^\n\nerror: there is already a surface layer called `b` here; ignoring this one\n   --> t.rib:11:31\n   |\n 3 | ShaderLayer \"surface\" \"texmap\" \"b\"\n   |                                --- declared here\n   .\n11 | ShaderLayer \"surface\" \"matte\" \"b\"\n   |                               ^^^\n\n"
    );
}
