//! `shadercheck layout`: std140 against naga's IR, WGSL and glslang, stage
//! against stage, across the corpus, and the stage interface.

use crate::common;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use common::require_tool;
use shadercheck::corpus::Manifest;
use shadercheck::jobs;
use shadercheck::layout::{LayoutReport, ProgramLayout};
use shadercheck::port::PortOptions;
use shadercheck::program::Program;
use shadercheck::report;

fn corpus_report(glslang: bool) -> LayoutReport {
    let m = Manifest::load(Path::new("glsl/programs.toml")).unwrap();
    jobs::layout_report(&Program::all(&m, None, PortOptions::default()), glslang)
}

fn program<'a>(r: &'a LayoutReport, name: &str) -> &'a ProgramLayout {
    r.programs.iter().find(|p| p.name == name).unwrap()
}

fn pair(vs: &str, fs: &str) -> LayoutReport {
    let pp = Program::build(
        "pair",
        Path::new(vs),
        Path::new(fs),
        &BTreeMap::new(),
        PortOptions::default(),
    );
    jobs::layout_report(&[pp], false)
}

#[test]
fn every_program_matches_its_snapshots() {
    if !require_tool("glslangValidator") {
        return;
    }
    let r = corpus_report(true);
    assert_eq!(r.programs.len(), 23);
    for p in &r.programs {
        let one = LayoutReport {
            programs: vec![p.clone()],
            corpus: Vec::new(),
        };
        snapshot!(format!("layout__{}", p.name), report::layout_text(&one));
        snapshot_json!(format!("layout_json__{}", p.name), p);
    }
    snapshot!("layout__corpus", report::render_diagnostics(&r.corpus));
}

/// The oracle: glslang (Khronos' reference compiler) must agree with our
/// std140 on every member offset and block size of every program it compiles.
#[test]
fn glslang_agrees_on_every_offset_and_size() {
    if !require_tool("glslangValidator") {
        return;
    }
    let r = corpus_report(true);
    let mut compared = 0;
    for p in &r.programs {
        let disagreements: Vec<_> = p
            .diagnostics
            .iter()
            .filter(|d| d.code == shadercheck::diag::Code::LayoutGlslang && d.is_error())
            .collect();
        assert!(disagreements.is_empty(), "{}: {disagreements:#?}", p.name);
        if p.name == "blinn-phong-gouraud" {
            // glslang rejects the defective listing, as naga does.
            assert!(!p.glslang);
            continue;
        }
        assert!(p.glslang, "{} was compared with glslang", p.name);
        for b in &p.blocks {
            assert_eq!(
                b.glslang_size,
                Some(b.std140_size),
                "{}: {}",
                p.name,
                b.id.name
            );
            for m in &b.members {
                assert_eq!(
                    m.glslang,
                    Some(m.std140.offset),
                    "{}: {}.{}",
                    p.name,
                    b.id.name,
                    m.name
                );
                compared += 1;
            }
        }
    }
    assert!(compared > 60, "compared {compared} members");
}

#[test]
fn corpus_agrees_with_naga_and_wgsl_everywhere() {
    let r = corpus_report(false);
    assert!(
        !r.has_errors(),
        "{:#?}",
        r.diagnostics().filter(|d| d.is_error()).collect::<Vec<_>>()
    );
    for p in &r.programs {
        for b in &p.blocks {
            assert!(
                b.members
                    .iter()
                    .all(|m| m.agrees && m.naga.is_some() && m.wgsl.is_some()),
                "{}.{}",
                p.name,
                b.id.name
            );
        }
    }
}

#[test]
fn materials_binding_size_72_against_80_is_reported() {
    let r = corpus_report(false);
    let p = program(&r, "directional-diffuse");
    let b = p.blocks.iter().find(|b| b.id.name == "Materials").unwrap();
    assert_eq!((b.std140_size, b.wgsl_size), (72, Some(80)));
    let d = p
        .diagnostics
        .iter()
        .find(|d| d.code == shadercheck::diag::Code::LayoutBindingSize)
        .unwrap();
    assert!(
        d.message.contains("72") && d.message.contains("80"),
        "{}",
        d.message
    );
    assert!(d.notes[0].contains("8 bytes of tail padding"));
}

#[test]
fn mat3_view_outlier_is_named() {
    let r = corpus_report(false);
    let d = r
        .corpus
        .iter()
        .find(|d| d.message.contains("Matrices.view"))
        .expect("reported");
    assert!(
        d.message.contains("3.2-blinn-phong-gouraud.vert")
            && d.message.contains("all 18 other shaders"),
        "{}",
        d.message
    );
    assert_eq!(d.location.line, 6);
    assert!(d
        .notes
        .iter()
        .any(|n| n.contains("`normal` at offset 192 in 18 shaders, 176")));
    let m = r
        .corpus
        .iter()
        .find(|d| d.message.contains("Materials.shininess"))
        .expect("reported");
    assert!(m.notes[0].contains("different members"));
}

#[test]
fn spotlight_interface_needs_the_manifest_mapping() {
    let r = corpus_report(false);
    let spot = program(&r, "spotlight");
    assert!(spot.interface.iter().all(|i| i.ok), "{:#?}", spot.interface);
    assert!(spot.unused_outputs.is_empty());
    let bare = pair("glsl/4-point-light.vert", "glsl/5-spotlight.frag");
    let errs: Vec<_> = bare.programs[0]
        .diagnostics
        .iter()
        .filter(|d| d.code == shadercheck::diag::Code::InterfaceUnmatched)
        .collect();
    assert_eq!(errs.len(), 3);
    assert_eq!(errs[0].location.file, "glsl/5-spotlight.frag");
    assert_eq!(errs[0].location.line, 8);
    assert_eq!(errs[0].related[0].location.file, "glsl/4-point-light.vert");
    assert!(errs[0].notes[0].contains("varyings = { normalV = \"Data.normal\" }"));
    let unused = bare.programs[0]
        .diagnostics
        .iter()
        .filter(|d| d.code == shadercheck::diag::Code::InterfaceUnused)
        .count();
    assert_eq!(unused, 3);
}

#[test]
fn naga_does_not_round_a_struct_member_to_16() {
    let r = pair(
        "tests/fixtures/layout/passthrough.vert",
        "tests/fixtures/layout/struct-block.frag",
    );
    let p = &r.programs[0];
    let b = p.blocks.iter().find(|b| b.id.name == "Params").unwrap();
    let m = &b.members[1];
    assert_eq!(m.name, "b");
    assert_eq!(m.std140.offset, 16);
    assert_eq!(m.naga.unwrap().offset, 4);
    assert!(!m.agrees);
    let d = p
        .diagnostics
        .iter()
        .find(|d| d.code == shadercheck::diag::Code::LayoutMismatch)
        .unwrap();
    assert!(
        d.message.contains("`Params.b`")
            && d.message.contains("offset 16")
            && d.message.contains("offset 4"),
        "{}",
        d.message
    );
    assert_eq!(d.location.line, 9);
}

#[test]
fn same_block_differing_between_stages_is_an_error_with_both_locations() {
    let r = pair(
        "tests/fixtures/layout/mismatch.vert",
        "tests/fixtures/layout/mismatch.frag",
    );
    let d = r.programs[0]
        .diagnostics
        .iter()
        .find(|d| d.code == shadercheck::diag::Code::LayoutStageMismatch)
        .expect("reported");
    assert_eq!(d.location.file, "tests/fixtures/layout/mismatch.frag");
    assert_eq!(
        d.related[0].location.file,
        "tests/fixtures/layout/mismatch.vert"
    );
    assert!(
        d.message.contains("`float shininess` at offset 16")
            && d.message.contains("`vec4 specular` at offset 16"),
        "{}",
        d.message
    );
}

/// The WGSL column is naga's Layouter over the IR; it must be what the
/// emitted WGSL, parsed again, actually declares.
#[test]
fn wgsl_column_matches_the_reparsed_wgsl() {
    let r = corpus_report(false);
    for o in common::translate_dir("glsl") {
        let Some(t) = &o.translation else { continue };
        let module = naga::front::wgsl::parse_str(&t.wgsl).unwrap();
        let p = r
            .programs
            .iter()
            .find(|p| {
                p.vertex == o.job.path.display().to_string()
                    || p.fragment == o.job.path.display().to_string()
            })
            .unwrap();
        for (_, gv) in module
            .global_variables
            .iter()
            .filter(|(_, g)| g.space == naga::AddressSpace::Uniform)
        {
            let naga::TypeInner::Struct { members, span } = &module.types[gv.ty].inner else {
                panic!()
            };
            let name = module.types[gv.ty].name.clone().unwrap();
            let b = p.blocks.iter().find(|b| b.id.name == name).unwrap();
            assert_eq!(b.wgsl_size, Some(*span), "{name}");
            for (sm, row) in members.iter().zip(&b.members) {
                assert_eq!(
                    Some(sm.offset),
                    row.wgsl.map(|w| w.offset),
                    "{name}.{}",
                    row.name
                );
            }
        }
    }
}

#[test]
fn unrepresentable_block_is_an_error_naming_the_member() {
    let out = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args([
            "layout",
            "tests/fixtures/bad/mat2-block.vert",
            "tests/fixtures/layout/struct-block.frag",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("member `uvRotation` of type `mat2[2]`"),
        "{text}"
    );
    assert!(
        text.contains("tests/fixtures/bad/mat2-block.vert:4:5"),
        "{text}"
    );
}

#[test]
fn layout_cli_exit_codes_and_json() {
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_shadercheck"))
            .args(args)
            .output()
            .unwrap()
    };
    let o = run(&["layout", "--no-glslang", "--format", "json"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["programs"].as_array().unwrap().len(), 23);
    assert_eq!(
        v["programs"][0]["blocks"][1]["members"][5]["std140"]["offset"],
        68
    );
    let o = run(&["layout", "spotlight", "--no-glslang"]);
    assert_eq!(o.status.code(), Some(0));
    let o = run(&["layout", "no-such-program"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("programs: directional-diffuse"));
    let o = run(&[
        "layout",
        "glsl/4-point-light.vert",
        "glsl/5-spotlight.frag",
        "--no-glslang",
    ]);
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn layout_with_glslang_leaves_the_working_directory_untouched() {
    if !common::require_tool("glslangValidator") {
        return;
    }
    // glslang writes vert.spv / frag.spv where it runs: it must run elsewhere.
    let cwd = tempfile::tempdir().unwrap();
    let manifest = std::fs::canonicalize("glsl/programs.toml").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args(["layout", "--manifest"])
        .arg(&manifest)
        .current_dir(cwd.path())
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("glslang"));
    let left: Vec<_> = std::fs::read_dir(cwd.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(left.is_empty(), "layout wrote {left:?}");
}

/// `bool` / `bvecN` members are stored as `uint` / `uvecN`: std140 and
/// glslang agree on every offset, naga's IR holds them as u32, the report
/// shows the type the user wrote.
#[test]
fn bool_members_keep_their_std140_offsets() {
    if !require_tool("glslangValidator") {
        return;
    }
    let pp = Program::build(
        "bools",
        Path::new("glsl/3-directional-diffuse.vert"),
        Path::new("tests/fixtures/port/bool-members.frag"),
        &BTreeMap::new(),
        PortOptions::default(),
    );
    let r = jobs::layout_report(&[pp], true);
    let p = &r.programs[0];
    let flags = p.blocks.iter().find(|b| b.id.name == "Flags").unwrap();
    let at: Vec<(&str, u32, String, Option<u32>)> = flags
        .members
        .iter()
        .map(|m| (m.name.as_str(), m.std140.offset, m.ty.clone(), m.glslang))
        .collect();
    assert_eq!(
        at.iter()
            .map(|m| (m.0, m.1, m.2.as_str()))
            .collect::<Vec<_>>(),
        vec![
            ("tint", 0, "vec4"),
            ("lit", 16, "bool"),
            ("mask", 32, "bvec3"),
            ("gain", 44, "float")
        ]
    );
    assert!(at.iter().all(|m| m.3 == Some(m.1)), "{at:?}");
    assert!(flags.members.iter().all(|m| m.agrees));
    assert!(
        p.diagnostics.iter().all(|d| !d.is_error()),
        "{:#?}",
        p.diagnostics
    );
}

/// `layout FILE`: one shader alone, its blocks against std140, naga, WGSL
/// and glslang's reflection of that shader, no interface check.
#[test]
fn one_shader_alone_is_laid_out_without_an_interface() {
    let o = run(&["layout", "glsl/3.3-phong.frag", "--format", "json"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let p = &v["programs"][0];
    assert_eq!(p["fragment"], "glsl/3.3-phong.frag");
    assert_eq!(p["vertex"], "");
    assert!(p["interface"].as_array().unwrap().is_empty());
    let m = &p["blocks"][0];
    assert_eq!(m["name"], "Materials");
    let shininess = m["members"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["name"] == "shininess")
        .unwrap();
    assert_eq!(shininess["std140"]["offset"], 48);
    assert_eq!(shininess["agrees"], true);
    if require_tool("glslangValidator") {
        assert_eq!(p["glslang"], true);
        assert_eq!(shininess["glslang"], 48);
    }
    let text = run(&["layout", "glsl/3.3-phong.vert"]);
    assert!(String::from_utf8_lossy(&text.stdout)
        .starts_with("shader glsl/3.3-phong.vert (vertex, alone: no interface check)"));
    // Two shaders of one stage are still not a program.
    let two = run(&["layout", "glsl/3.3-phong.vert", "glsl/4-point-light.vert"]);
    assert_eq!(two.status.code(), Some(2));
    let missing = run(&["layout", "no/such.frag"]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("no/such.frag"));
}

/// `shadercheck layout FILE --format json`, which must exit 0.
fn layout_json(file: &str) -> serde_json::Value {
    let o = run(&["layout", file, "--format", "json"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args(args)
        .output()
        .unwrap()
}

/// Array members sized by constant expressions (`vec4 pos[N]`, `M + 1`)
/// are sized by their value, as glslang sizes them.
#[test]
fn arrays_sized_by_constant_expressions() {
    let v = layout_json("tests/fixtures/port/const-array.frag");
    let b = &v["programs"][0]["blocks"][0];
    assert_eq!(b["members"][0]["type"], "vec4[4]");
    assert_eq!(b["members"][1]["type"], "vec4[6]");
    assert_eq!(b["members"][1]["std140"]["offset"], 64);
    assert_eq!(b["std140_size"], 160);
    if require_tool("glslangValidator") {
        assert_eq!(b["glslang_size"], 160);
    }
    // A size that is not a constant expression is an error at its line.
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("bad.frag");
    std::fs::write(
        &f,
        "#version 330\nuniform int n;\nlayout(std140) uniform B { vec4 v[n]; } b;\nout vec4 c;\nvoid main() { c = b.v[0]; }\n",
    )
    .unwrap();
    let o = run(&["layout", f.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("bad.frag:3:") && text.contains("constant expression"),
        "{text}"
    );
}

/// `float[N]`, `vec2[N]`, `int[N]` members (and a loose `float[N]`) are
/// stored as 16-byte elements: std140, naga, WGSL and glslang agree.
#[test]
fn padded_arrays_keep_their_std140_offsets() {
    let v = layout_json("tests/fixtures/port/padded-arrays.frag");
    let b = &v["programs"][0]["blocks"][0];
    let rows: Vec<(String, u64, u64, bool)> = b["members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            (
                m["type"].as_str().unwrap().to_string(),
                m["std140"]["offset"].as_u64().unwrap(),
                m["std140"]["array_stride"].as_u64().unwrap_or(0),
                m["agrees"].as_bool().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        rows,
        vec![
            ("float[3]".into(), 0, 16, true),
            ("vec2[2]".into(), 48, 16, true),
            ("int[2]".into(), 80, 16, true),
            ("float".into(), 112, 0, true),
        ]
    );
    if require_tool("glslangValidator") {
        assert_eq!(v["programs"][0]["glslang"], true);
        for m in b["members"].as_array().unwrap() {
            assert_eq!(m["glslang"], m["std140"]["offset"], "{m}");
        }
    }
}

/// The packer writes a padded array element by element at std140's
/// 16-byte stride, where the ported `vec4[N]` reads them.
#[test]
fn the_packer_writes_padded_arrays_at_their_stride() {
    use shadercheck::corpus::UniformSource;
    let p = Program::single(
        Path::new("tests/fixtures/port/padded-arrays.frag"),
        shadercheck::Stage::Fragment,
        PortOptions::default(),
    );
    let r = p.fragment.reflection.as_ref().expect("reflected");
    let block = r.blocks.iter().find(|b| b.id.name == "Weights").unwrap();
    let sources: BTreeMap<String, UniformSource> = [
        ("Weights.w", UniformSource::Vector(vec![1.0, 2.0, 3.0])),
        (
            "Weights.offsets",
            UniformSource::Vector(vec![4.0, 5.0, 6.0, 7.0]),
        ),
        ("Weights.ids", UniformSource::Vector(vec![8.0, 9.0])),
        ("Weights.tail", UniformSource::Number(10.0)),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    let bytes = shadercheck::pack::pack_block(block, &sources, None).unwrap();
    let f = |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
    let i = |at: usize| i32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
    assert_eq!((f(0), f(16), f(32)), (1.0, 2.0, 3.0));
    assert_eq!((f(48), f(52), f(64), f(68)), (4.0, 5.0, 6.0, 7.0));
    assert_eq!((i(80), i(96)), (8, 9));
    assert_eq!(f(112), 10.0);
    // A wrong count is an error naming the member, not a short write.
    let mut short = sources.clone();
    short.insert("Weights.w".into(), UniformSource::Vector(vec![1.0, 2.0]));
    let e = shadercheck::pack::pack_block(block, &short, None).unwrap_err();
    assert!(e[0].message.contains("Weights.w"), "{e:?}");
}

/// `mat2` / `mat3x2` members (and a loose `mat2`) are stored as `vec4`
/// columns: std140, naga, WGSL and glslang agree, and the packer writes
/// the columns 16 bytes apart.
#[test]
fn two_row_matrices_keep_their_std140_offsets() {
    use shadercheck::corpus::UniformSource;
    let v = layout_json("tests/fixtures/port/two-row-matrices.frag");
    let b = &v["programs"][0]["blocks"][0];
    let offsets: Vec<(String, u64, bool)> = b["members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            (
                m["type"].as_str().unwrap().to_string(),
                m["std140"]["offset"].as_u64().unwrap(),
                m["agrees"].as_bool().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        offsets,
        vec![
            ("mat2".into(), 0, true),
            ("mat3x2".into(), 32, true),
            ("vec2".into(), 80, true)
        ]
    );
    if require_tool("glslangValidator") {
        for m in b["members"].as_array().unwrap() {
            assert_eq!(m["glslang"], m["std140"]["offset"], "{m}");
        }
    }
    let p = Program::single(
        Path::new("tests/fixtures/port/two-row-matrices.frag"),
        shadercheck::Stage::Fragment,
        PortOptions::default(),
    );
    let r = p.fragment.reflection.as_ref().expect("reflected");
    let block = r.blocks.iter().find(|b| b.id.name == "Transforms").unwrap();
    let sources: BTreeMap<String, UniformSource> = [
        (
            "Transforms.rot",
            UniformSource::Vector(vec![1.0, 2.0, 3.0, 4.0]),
        ),
        ("Transforms.affine", UniformSource::Vector(vec![0.0; 6])),
        ("Transforms.bias", UniformSource::Vector(vec![5.0, 6.0])),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    // A matrix given as a flat list is its components column by column:
    // `rot`'s columns 16 bytes apart (std140), `bias` after `affine`.
    let bytes = shadercheck::pack::pack_block(block, &sources, None).unwrap();
    let f = |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
    assert_eq!([f(0), f(4), f(16), f(20)], [1.0, 2.0, 3.0, 4.0]);
    assert_eq!([f(80), f(84)], [5.0, 6.0]);
    // A list of another length is refused by name.
    let mut wrong = sources.clone();
    wrong.insert("Transforms.rot".into(), UniformSource::Vector(vec![1.0; 3]));
    let e = shadercheck::pack::pack_block(block, &wrong, None).unwrap_err();
    assert!(
        e.iter().all(|d| d.message.contains("Transforms.rot")),
        "{e:?}"
    );
}

/// `bool[N]` and `bvec2[N]` (in a block and loose) keep std140's offsets:
/// 16 bytes an element; naga, WGSL and glslang agree.
#[test]
fn boolean_arrays_keep_their_std140_offsets() {
    let v = layout_json("tests/fixtures/port/bool-arrays.frag");
    let b = &v["programs"][0]["blocks"][0];
    let offsets: Vec<(String, u64)> = b["members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            (
                m["name"].as_str().unwrap().to_string(),
                m["std140"]["offset"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        offsets,
        [
            ("on".to_string(), 0),
            ("pairs".into(), 48),
            ("gain".into(), 80)
        ]
    );
    for m in b["members"].as_array().unwrap() {
        assert_eq!(m["naga"]["offset"], m["std140"]["offset"], "{m}");
        assert_eq!(m["wgsl"]["offset"], m["std140"]["offset"], "{m}");
        if require_tool("glslangValidator") {
            assert_eq!(m["glslang"], m["std140"]["offset"], "{m}");
        }
    }
}

/// The bindings and locations of an emitted WGSL, read back by naga.
fn written(wgsl: &str) -> (Vec<u32>, BTreeMap<String, u32>) {
    let m = naga::front::wgsl::parse_str(wgsl).expect("emitted WGSL parses");
    let bindings = m
        .global_variables
        .iter()
        .filter_map(|(_, g)| g.binding.as_ref().map(|b| b.binding))
        .collect();
    let mut locations = BTreeMap::new();
    let ep = &m.entry_points[0].function;
    let members = |ty: naga::Handle<naga::Type>| match &m.types[ty].inner {
        naga::TypeInner::Struct { members, .. } => members.clone(),
        _ => Vec::new(),
    };
    let mut named: Vec<(Option<String>, Option<naga::Binding>)> = ep
        .arguments
        .iter()
        .map(|a| (a.name.clone(), a.binding.clone()))
        .collect();
    if let Some(r) = &ep.result {
        named.extend(members(r.ty).into_iter().map(|sm| (sm.name, sm.binding)));
    }
    for (name, binding) in named {
        if let (Some(n), Some(naga::Binding::Location { location, .. })) = (name, binding) {
            locations.insert(n, location);
        }
    }
    (bindings, locations)
}

#[test]
fn a_pair_without_a_manifest_gets_distinct_bindings_and_matched_locations() {
    // As a folder (paired by file name) and as two files on the command line.
    let dir = Path::new("tests/fixtures/pair");
    let all = jobs::collect(&[dir.to_path_buf()]).unwrap();
    let named = jobs::collect(&[dir.join("lit.vert"), dir.join("lit.frag")]).unwrap();
    for js in [all, named] {
        let outcomes = jobs::translate_jobs(&js, PortOptions::default());
        let wgsl = |file: &str| {
            let o = outcomes
                .iter()
                .find(|o| o.job.path.ends_with(file))
                .unwrap();
            o.translation.as_ref().expect("translates").wgsl.clone()
        };
        let (vb, vl) = written(&wgsl("lit.vert"));
        let (fb, fl) = written(&wgsl("lit.frag"));
        assert!(
            vb.iter().all(|b| !fb.contains(b)),
            "the stages' blocks share a binding: {vb:?} {fb:?}"
        );
        for v in ["worldPos", "worldNormal"] {
            assert_eq!(vl.get(v), fl.get(v), "`{v}`: {vl:?} {fl:?}");
        }
    }
}

#[test]
fn the_two_shaders_named_are_a_pair_whatever_their_names() {
    let scratch = tempfile::tempdir().unwrap();
    let (v, f) = (scratch.path().join("a.vs"), scratch.path().join("b.fs"));
    std::fs::copy("tests/fixtures/pair/lit.vert", &v).unwrap();
    std::fs::copy("tests/fixtures/pair/lit.frag", &f).unwrap();
    let pairs = jobs::pairs(&jobs::collect(&[v.clone(), f.clone()]).unwrap());
    let p = pairs[0].as_ref().expect("paired");
    assert_eq!((&p.vertex, &p.fragment), (&v, &f));
    assert_eq!(pairs[1].as_ref(), Some(p));
    // In a folder, shaders of different stems stay apart.
    let alone = jobs::pairs(&jobs::collect(&[scratch.path().to_path_buf()]).unwrap());
    assert!(alone.iter().all(Option::is_none), "{alone:?}");
}

#[test]
fn two_blocks_at_one_binding_of_the_wgsl_are_an_error_at_both() {
    let r = pair(
        "tests/fixtures/pair/clash.vert",
        "tests/fixtures/pair/clash.frag",
    );
    let d: Vec<_> = r
        .diagnostics()
        .filter(|d| d.code == shadercheck::diag::Code::LayoutBinding)
        .collect();
    assert_eq!(d.len(), 1, "{d:#?}");
    assert!(d[0].message.contains("uniform Surface") && d[0].message.contains("uniform Transform"));
    assert!(d[0].location.file.ends_with("clash.frag"));
    assert!(d[0].related[0].location.file.ends_with("clash.vert"));
    // The pair made without the collision has none.
    let ok = pair(
        "tests/fixtures/pair/lit.vert",
        "tests/fixtures/pair/lit.frag",
    );
    assert!(!ok.has_errors(), "{:#?}", ok.programs[0].diagnostics);
}

#[test]
fn the_interface_check_reads_the_locations_the_wgsl_declares() {
    let prog = Program::build(
        "lit",
        Path::new("tests/fixtures/pair/lit.vert"),
        Path::new("tests/fixtures/pair/lit.frag"),
        &BTreeMap::new(),
        PortOptions::default(),
    );
    let (vs, fs) = (&prog.vertex, &prog.fragment);
    let (p, mut t) = (fs.ported.clone().unwrap(), fs.translation.clone().unwrap());
    // Move one input in the written module only: the plan still agrees.
    let ep = &mut t.wgsl_module.entry_points[0].function;
    for a in &mut ep.arguments {
        if let Some(naga::Binding::Location { location, .. }) = &mut a.binding {
            *location += 7;
        }
    }
    let moved = shadercheck::reflect::reflect_translated(&p, &t.module, &t.wgsl_module);
    let l = shadercheck::layout::check_program(
        "lit",
        vs.reflection.as_ref().unwrap(),
        &moved,
        &BTreeMap::new(),
    );
    let codes: Vec<&str> = l.diagnostics.iter().map(|d| d.code.as_str()).collect();
    assert_eq!(
        codes
            .iter()
            .filter(|c| **c == shadercheck::diag::Code::InterfaceLocation.as_str())
            .count(),
        2,
        "{codes:?}"
    );
}

#[test]
fn loose_uniforms_of_both_stages_agree_with_glslang_stage_by_stage() {
    if !require_tool("glslangValidator") {
        return;
    }
    // Linked, glslang merges both stages' loose uniforms into one block;
    // the port gathers one block per stage: each is compared with glslang's
    // reflection of its own stage.
    let pp = Program::build(
        "lit",
        Path::new("tests/fixtures/pair/lit.vert"),
        Path::new("tests/fixtures/pair/lit.frag"),
        &BTreeMap::new(),
        PortOptions::default(),
    );
    let r = jobs::layout_report(&[pp], true);
    let p = &r.programs[0];
    assert!(p.glslang, "glslang was compared");
    assert!(!r.has_errors(), "{:#?}", p.diagnostics);
    for b in &p.blocks {
        assert_eq!(b.glslang_size, Some(b.std140_size), "{}", b.id.name);
        assert!(
            b.members.iter().all(|m| m.glslang == Some(m.std140.offset)),
            "{}",
            b.id.name
        );
    }
    assert_eq!(p.blocks.len(), 2);
}
