//! `SHEEN_SHADERS` is read from the environment. This file holds one test
//! so that it has its process, and setting the variable races with nothing.

use sheen_scene::FileShaderLoader;

#[test]
fn sheen_shaders_directories_come_before_the_standard_shaders() {
    std::env::set_var("SHEEN_SHADERS", "/opt/sl:/home/me/sl;rel");
    let loader = FileShaderLoader::from_env();
    // `@` is the SHEEN_SHADERS directories, then the standard shaders.
    assert_eq!(loader.search_order("shaders:@"), ["shaders", "/opt/sl", "/home/me/sl", "rel", "@"]);
    assert_eq!(
        loader.search_order(sheen_scene::DEFAULT_SHADER_PATH),
        [".", "/opt/sl", "/home/me/sl", "rel", "@"]
    );
    assert_eq!(loader.search_order("shaders"), ["shaders", "/opt/sl", "/home/me/sl", "rel", "@"]);
}
