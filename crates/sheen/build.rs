//! Exports the RenderMan Interface's C symbols (`Ri…` procedures, `RI_…`
//! tokens, `sheen_ri_…` helpers ri.h calls) from the `sheen` executable, so that a `Procedural
//! "DynamicLoad"` plug-in it loads finds them in the process, exactly as it
//! would in a program linked with `-lsheen_ri`. Only those symbols: the
//! rest of the binary stays out of the dynamic symbol table.

fn main() {
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let family = std::env::var("CARGO_CFG_TARGET_FAMILY").unwrap_or_default();
    if os == "macos" || os == "ios" {
        for pattern in ["_Ri*", "_RI_*", "_sheen_ri_*"] {
            println!("cargo:rustc-link-arg-bin=sheen=-Wl,-exported_symbol,{pattern}");
        }
    } else if family == "unix" {
        for pattern in ["Ri*", "RI_*", "sheen_ri_*"] {
            println!("cargo:rustc-link-arg-bin=sheen=-Wl,--export-dynamic-symbol={pattern}");
        }
    }
}
