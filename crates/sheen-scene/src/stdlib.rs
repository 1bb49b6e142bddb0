//! The standard shaders, compiled into the binary: what the built-in search
//! path `@` finds. One line per shader in `shaders/`.

/// (name, source) of every shader in the repository's `shaders/` folder.
pub const STANDARD_SHADERS: &[(&str, &str)] = &[
    ("ambientindirect", include_str!("../../../shaders/ambientindirect.sl")),
    ("ambientlight", include_str!("../../../shaders/ambientlight.sl")),
    ("ambientocclusion", include_str!("../../../shaders/ambientocclusion.sl")),
    ("anisotropic", include_str!("../../../shaders/anisotropic.sl")),
    ("arealight", include_str!("../../../shaders/arealight.sl")),
    ("background", include_str!("../../../shaders/background.sl")),
    ("biaseddiffuse", include_str!("../../../shaders/biaseddiffuse.sl")),
    ("bumpy", include_str!("../../../shaders/bumpy.sl")),
    ("constant", include_str!("../../../shaders/constant.sl")),
    ("depthcue", include_str!("../../../shaders/depthcue.sl")),
    ("distantlight", include_str!("../../../shaders/distantlight.sl")),
    ("fog", include_str!("../../../shaders/fog.sl")),
    ("fresnelschlick", include_str!("../../../shaders/fresnelschlick.sl")),
    ("glass", include_str!("../../../shaders/glass.sl")),
    ("glossy", include_str!("../../../shaders/glossy.sl")),
    ("hair", include_str!("../../../shaders/hair.sl")),
    ("matte", include_str!("../../../shaders/matte.sl")),
    ("metal", include_str!("../../../shaders/metal.sl")),
    ("mirror", include_str!("../../../shaders/mirror.sl")),
    ("paintedplastic", include_str!("../../../shaders/paintedplastic.sl")),
    ("plastic", include_str!("../../../shaders/plastic.sl")),
    ("pointlight", include_str!("../../../shaders/pointlight.sl")),
    ("raydistant", include_str!("../../../shaders/raydistant.sl")),
    ("raypoint", include_str!("../../../shaders/raypoint.sl")),
    ("shadowdistant", include_str!("../../../shaders/shadowdistant.sl")),
    ("shadowpoint", include_str!("../../../shaders/shadowpoint.sl")),
    ("shadowspot", include_str!("../../../shaders/shadowspot.sl")),
    ("shinymetal", include_str!("../../../shaders/shinymetal.sl")),
    ("spotlight", include_str!("../../../shaders/spotlight.sl")),
    ("wrapdiffuse", include_str!("../../../shaders/wrapdiffuse.sl")),
];

/// The source of the standard shader `name`.
pub fn standard_shader(name: &str) -> Option<&'static str> {
    STANDARD_SHADERS.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_lists_every_shader_in_the_folder() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shaders");
        let mut on_disk: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| e.ok()?.file_name().into_string().ok()?.strip_suffix(".sl").map(String::from))
            .collect();
        on_disk.sort();
        let mut listed: Vec<String> = STANDARD_SHADERS.iter().map(|(n, _)| n.to_string()).collect();
        listed.sort();
        assert_eq!(listed, on_disk);
        for (name, source) in STANDARD_SHADERS {
            let file = std::fs::read_to_string(format!("{dir}/{name}.sl")).unwrap();
            assert_eq!(*source, file, "{name}");
        }
        assert!(standard_shader("plastic").unwrap().contains("surface plastic("));
        assert!(standard_shader("wood").is_none());
    }
}
