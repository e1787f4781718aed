//! The host structs `shadercheck layout --emit rust` writes for the corpus
//! compile (with their compile-time offset assertions), are current, and put
//! every member at the offset the layout check reflects: sentinel bytes
//! written through each field are read back at that offset.

use std::path::Path;

use shadercheck::corpus::Manifest;
use shadercheck::jobs;
use shadercheck::layout::{emit, LayoutReport};
use shadercheck::port::PortOptions;
use shadercheck::program::Program;

#[allow(dead_code)]
mod generated {
    include!("../generated/corpus_layout.rs");
}

const GENERATED: &str = "tests/generated/corpus_layout.rs";

fn report() -> LayoutReport {
    let m = Manifest::load(Path::new("glsl/programs.toml")).unwrap();
    jobs::layout_report(&Program::all(&m, None, PortOptions::default()), false)
}

#[test]
fn emitted_code_is_current() {
    let now = emit::emit_rust(&report());
    let on_disk = std::fs::read_to_string(GENERATED).unwrap();
    assert!(
        now == on_disk,
        "{GENERATED} is out of date: run `cargo run -q -- layout --emit rust > {GENERATED}`"
    );
}

#[test]
fn every_field_lands_at_its_reflected_offset() {
    let mut checked = 0;
    for p in &report().programs {
        for b in &p.blocks {
            let mut host = generated::new_block(&p.name, &b.id.name)
                .unwrap_or_else(|| panic!("{}: no struct for {}", p.name, b.id.name));
            let sentinel = |i: usize, len: usize| -> Vec<u8> {
                (0..len).map(|k| (0x40 + i * 7 + k) as u8 | 1).collect()
            };
            for (i, m) in b.members.iter().enumerate() {
                let field = host
                    .field_bytes_mut(&m.name)
                    .unwrap_or_else(|| panic!("{}.{}", b.id.name, m.name));
                assert_eq!(
                    field.len() as u32,
                    m.std140.layout.size,
                    "{}.{} size",
                    b.id.name,
                    m.name
                );
                field.copy_from_slice(&sentinel(i, field.len()));
            }
            let bytes = host.bytes();
            assert_eq!(
                bytes.len() as u32,
                b.wgsl_size.unwrap_or(b.std140_size).max(b.std140_size),
                "{} size",
                b.id.name
            );
            let mut covered = vec![false; bytes.len()];
            for (i, m) in b.members.iter().enumerate() {
                let at = m.std140.offset as usize;
                let len = m.std140.layout.size as usize;
                assert_eq!(
                    &bytes[at..at + len],
                    sentinel(i, len).as_slice(),
                    "{}: {}.{} at {at}",
                    p.name,
                    b.id.name,
                    m.name
                );
                covered[at..at + len].iter_mut().for_each(|c| *c = true);
                checked += 1;
            }
            // Everything else is padding, and stays zero.
            for (k, c) in covered.iter().enumerate() {
                assert!(
                    *c || bytes[k] == 0,
                    "{}: byte {k} of {} is not padding",
                    p.name,
                    b.id.name
                );
            }
        }
    }
    assert!(checked > 60);
}

#[test]
fn mat3_is_48_bytes_and_vec3_then_float_packs_at_12() {
    use generated::directional_diffuse::Matrices;
    use generated::spotlight::FragmentUniforms;
    assert_eq!(std::mem::size_of::<glam::Mat3A>(), 48);
    assert_eq!(std::mem::offset_of!(Matrices, normal), 192);
    // vec3 spotDir at 32 followed by float cutOffAngle at 44 (not 48).
    assert_eq!(std::mem::offset_of!(FragmentUniforms, spotDir), 32);
    assert_eq!(std::mem::offset_of!(FragmentUniforms, cutOffAngle), 44);
}

/// The emitted code of an ad-hoc pair whose program name is two paths and
/// whose block and members are named like Rust keywords (`mod`, `match`,
/// `fn`, `type`, `Self`, `loop`) and like the types and crates it names
/// (`f32`, `bytemuck`, `glam`, `Option`, `str`, `u8`): it compiles (this module), is current,
/// and packs each member at its offset.
#[allow(dead_code)]
mod awkward {
    include!("../generated/awkward_layout.rs");
}

const AWKWARD: &str = "tests/generated/awkward_layout.rs";

#[test]
fn emitted_code_of_awkward_names_compiles_and_is_current() {
    let (v, f) = (
        "tests/fixtures/layout/awkward.vert",
        "tests/fixtures/layout/awkward.frag",
    );
    let pp = Program::build(
        &format!("{v} + {f}"),
        Path::new(v),
        Path::new(f),
        &Default::default(),
        PortOptions::default(),
    );
    let report = jobs::layout_report(&[pp], false);
    let now = emit::emit_rust(&report);
    let on_disk = std::fs::read_to_string(AWKWARD).unwrap();
    assert!(
        now == on_disk,
        "{AWKWARD} is out of date: run `cargo run -q -- layout {v} {f} --emit rust \
            --no-glslang > {AWKWARD}`"
    );
    for (block, name, offset, len) in [
        ("mod", "match", 0, 16),
        ("mod", "fn", 16, 4),
        ("mod", "type", 32, 12),
        ("mod", "Self", 44, 4),
        ("mod", "loop", 48, 64),
        ("f32", "tint", 0, 16),
        ("bytemuck", "u8", 0, 4),
        ("glam", "Option", 0, 12),
        ("glam", "str", 12, 4),
    ] {
        let mut host = awkward::new_block(&format!("{v} + {f}"), block).expect(block);
        host.field_bytes_mut(name).unwrap().fill(0xAB);
        let bytes = host.bytes();
        assert!(
            bytes[offset..offset + len].iter().all(|b| *b == 0xAB),
            "{name}"
        );
    }
}
