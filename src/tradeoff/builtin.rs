//! The sweep's programs, built into the binary: the manifest and the
//! shaders of the programs the built-in sweep draws, written to a
//! temporary folder when `tradeoff` runs without `--manifest`, so that it
//! runs the same from any folder.

use std::path::{Path, PathBuf};

/// The files, by their path relative to the manifest.
const FILES: &[(&str, &str)] = &[
    ("programs.toml", include_str!("../../glsl/programs.toml")),
    ("3.3-phong.vert", include_str!("../../glsl/3.3-phong.vert")),
    ("3.3-phong.frag", include_str!("../../glsl/3.3-phong.frag")),
    (
        "3.2-blinn-phong-gouraud-fixed.vert",
        include_str!("../../glsl/3.2-blinn-phong-gouraud-fixed.vert"),
    ),
    (
        "3-color-passthrough.frag",
        include_str!("../../glsl/3-color-passthrough.frag"),
    ),
    (
        "variants/3.2-blinn-phong-flat.vert",
        include_str!("../../glsl/variants/3.2-blinn-phong-flat.vert"),
    ),
    (
        "variants/3-color-flat.frag",
        include_str!("../../glsl/variants/3-color-flat.frag"),
    ),
    (
        "4-point-light.vert",
        include_str!("../../glsl/4-point-light.vert"),
    ),
    (
        "5-spotlight.frag",
        include_str!("../../glsl/5-spotlight.frag"),
    ),
    (
        "variants/5-spotlight-cosine.frag",
        include_str!("../../glsl/variants/5-spotlight-cosine.frag"),
    ),
];

/// Writes the built-in corpus under `dir`: the shaders, and the manifest
/// with the programs they make (the corpus manifest's other programs
/// name shaders that are not built in). The manifest's path.
pub fn write(dir: &Path) -> std::io::Result<PathBuf> {
    let built_in = |f: &str| FILES.iter().any(|(n, _)| *n == f);
    for (name, text) in &FILES[1..] {
        let path = dir.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)?;
        }
        std::fs::write(path, text)?;
    }
    let mut manifest: toml::Table = FILES[0].1.parse().expect("the corpus manifest parses");
    if let Some(toml::Value::Array(programs)) = manifest.get_mut("program") {
        programs.retain(|p| {
            ["vertex", "fragment"]
                .iter()
                .all(|k| p.get(k).and_then(|f| f.as_str()).is_some_and(built_in))
        });
    }
    let text = toml::to_string(&manifest).map_err(std::io::Error::other)?;
    let path = dir.join(FILES[0].0);
    std::fs::write(&path, text)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_program_of_the_sweep_is_built_in() {
        let dir = tempfile::tempdir().unwrap();
        let m = crate::corpus::Manifest::load(&super::write(dir.path()).unwrap()).unwrap();
        for p in crate::tradeoff::default_sweep() {
            if let super::super::sweep::Subject::Gpu { program } = &p.subject {
                let spec = m.program(program).expect("in the manifest");
                for f in [&spec.vertex, &spec.fragment] {
                    assert!(m.path(f).is_file(), "{program}: {f}");
                }
            }
        }
    }
}
