//! The host structs `shadercheck layout --emit rust` writes for the corpus
//! compile (with their compile-time offset assertions), are current, and put
//! every member at the offset the layout check reflects: sentinel bytes
//! written through each field are read back at that offset.

use std::path::Path;

use shadercheck::corpus::Manifest;
use shadercheck::jobs;
use shadercheck::layout::{emit, LayoutReport};
use shadercheck::port::PortOptions;

#[allow(dead_code)]
mod generated {
    include!("generated/corpus_layout.rs");
}

const GENERATED: &str = "tests/generated/corpus_layout.rs";

fn report() -> LayoutReport {
    let m = Manifest::load(Path::new("glsl/programs.toml")).unwrap();
    jobs::layout_report(
        &jobs::port_manifest(&m, None, PortOptions::default()),
        false,
    )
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
            let mut host = generated::new_block(&p.name, &b.name)
                .unwrap_or_else(|| panic!("{}: no struct for {}", p.name, b.name));
            let sentinel = |i: usize, len: usize| -> Vec<u8> {
                (0..len).map(|k| (0x40 + i * 7 + k) as u8 | 1).collect()
            };
            for (i, m) in b.members.iter().enumerate() {
                let field = host
                    .field_bytes_mut(&m.name)
                    .unwrap_or_else(|| panic!("{}.{}", b.name, m.name));
                assert_eq!(
                    field.len() as u32,
                    m.std140.layout.size,
                    "{}.{} size",
                    b.name,
                    m.name
                );
                field.copy_from_slice(&sentinel(i, field.len()));
            }
            let bytes = host.bytes();
            assert_eq!(
                bytes.len() as u32,
                b.wgsl_size.unwrap_or(b.std140_size).max(b.std140_size),
                "{} size",
                b.name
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
                    b.name,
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
                    b.name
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
