//! Scene files and uniform packing, without a GPU: malformed scenes give an
//! error with the file, line and field path; members are packed by name at
//! their reflected offsets.

use crate::common;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use shadercheck::corpus::{Manifest, UniformSource};
use shadercheck::diag;
use shadercheck::pack;
use shadercheck::render;
use shadercheck::scene::{MeshSpec, Scene};

#[test]
fn malformed_scenes_match_snapshots() {
    let mut files: Vec<_> = std::fs::read_dir("tests/fixtures/scenes")
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 9);
    for f in files {
        let diags = render::prepare(&f)
            .err()
            .unwrap_or_else(|| panic!("{} must fail", f.display()));
        assert!(diags.iter().all(|d| d.is_error()));
        let text = shadercheck::report::render_diagnostics(&diags);
        assert!(text.contains(&f.display().to_string()), "{text}");
        snapshot!(
            common::snap_name("scene", &f.file_name().unwrap().to_string_lossy()),
            text
        );
    }
}

#[test]
fn scene_errors_name_line_and_field() {
    let d = &render::prepare(Path::new("tests/fixtures/scenes/unknown-field.toml"))
        .err()
        .unwrap()[0];
    assert_eq!(d.location.line, 6);
    assert!(d.message.contains("gamma"), "{}", d.message);
    let d = &render::prepare(Path::new("tests/fixtures/scenes/bad-cutoff.toml"))
        .err()
        .unwrap()[0];
    assert!(d.message.starts_with("light[0].cutoff"), "{}", d.message);
    assert_eq!(d.location.line, 23);
    let d = &render::prepare(Path::new("tests/fixtures/scenes/wrong-type.toml"))
        .err()
        .unwrap()[0];
    assert!(d.message.starts_with("image.width"), "{}", d.message);
    assert_eq!(d.location.line, 4);
}

#[test]
fn missing_scene_file_is_an_io_error() {
    let d = &render::prepare(Path::new("scenes/no-such-scene.toml"))
        .err()
        .unwrap()[0];
    assert_eq!(d.code, shadercheck::diag::Code::SceneIo);
    assert!(diag::render_plain(d).contains("scenes/no-such-scene.toml"));
}

#[test]
fn members_are_packed_by_name_at_reflected_offsets() {
    let m = Manifest::load(Path::new("glsl/programs.toml")).unwrap();
    let p =
        shadercheck::program::ready_program(&m, "directional-diffuse", Default::default()).unwrap();
    let b = p
        .vertex
        .reflection
        .blocks
        .iter()
        .find(|b| b.id.name == "Materials")
        .unwrap();
    // Sentinels: a distinct value per member.
    let sources: BTreeMap<String, UniformSource> = [
        ("diffuse", UniformSource::Vector(vec![1.0, 2.0, 3.0, 4.0])),
        ("ambient", UniformSource::Vector(vec![5.0, 6.0, 7.0, 8.0])),
        (
            "specular",
            UniformSource::Vector(vec![9.0, 10.0, 11.0, 12.0]),
        ),
        (
            "emissive",
            UniformSource::Vector(vec![13.0, 14.0, 15.0, 16.0]),
        ),
        ("shininess", UniformSource::Number(17.5)),
        ("texCount", UniformSource::Number(-3.0)),
    ]
    .into_iter()
    .map(|(k, v)| (format!("Materials.{k}"), v))
    .collect();
    let bytes = pack::pack_block(b, &sources, None).unwrap();
    assert_eq!(bytes.len(), 80, "the WGSL binding size");
    let f = |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
    assert_eq!(
        [f(0), f(12), f(16), f(44), f(48), f(60)],
        [1.0, 4.0, 5.0, 12.0, 13.0, 16.0]
    );
    assert_eq!(f(64), 17.5);
    assert_eq!(i32::from_le_bytes(bytes[68..72].try_into().unwrap()), -3);
    assert!(bytes[72..].iter().all(|&x| x == 0), "tail padding");
    let mb = p
        .vertex
        .reflection
        .blocks
        .iter()
        .find(|b| b.id.name == "Matrices")
        .unwrap();
    // No sources at all: every member is named.
    let err = pack::pack_block(mb, &BTreeMap::new(), None).unwrap_err();
    assert_eq!(err.len(), 4);
    assert!(
        err[3].message.contains("`Matrices.normal` has no source"),
        "{}",
        err[3].message
    );
    assert_eq!(err[3].location.line, 7);
}

#[test]
fn matrices_are_computed_in_f64_with_the_normal_matrix() {
    let s =
        shadercheck::scene::Scene::load(Path::new("scenes/fig-2.1-nonuniform-scale.toml")).unwrap();
    let m = s.matrices();
    let upper = glam::DMat3::from_mat4(m.view_model);
    // The normal matrix is the inverse transpose: N^T * M = I.
    let id = m.normal.transpose() * upper;
    assert!((id - glam::DMat3::IDENTITY)
        .abs()
        .to_cols_array()
        .iter()
        .all(|x| *x < 1e-12));
    assert!((m.pvm - m.projection * m.view * m.model)
        .abs()
        .to_cols_array()
        .iter()
        .all(|x| *x < 1e-12));
}

fn run(args: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_shadercheck"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

#[test]
fn render_cli_exit_codes() {
    let o = run(
        &[
            "render",
            "--scene",
            "tests/fixtures/scenes/negative-shininess.toml",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("material.shininess"));
    // No Vulkan driver at all: a clear message and exit 3 (never a panic).
    let o = run(
        &["render", "--scene", "scenes/sphere-phong-directional.toml"],
        &[
            ("VK_ICD_FILENAMES", "/nonexistent.json"),
            ("VK_DRIVER_FILES", "/nonexistent.json"),
        ],
    );
    assert_eq!(
        o.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("no Vulkan adapter"));
}

#[test]
fn render_cli_writes_png_and_pfm() {
    if common::gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let o = common::render_to(
        "scenes/sphere-phong-directional.toml",
        dir.path(),
        "s.png",
        "s.pfm",
    );
    let (png, pfm) = (dir.path().join("s.png"), dir.path().join("s.pfm"));
    let adapter = &common::gpu().unwrap().adapter.name;
    assert!(
        String::from_utf8_lossy(&o.stdout).contains(adapter.as_str()),
        "render names the adapter it drew on ({adapter})"
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    // Opaque as a GL window shows it: no alpha channel, an unlit corner
    // pixel black (the background), and the alpha kept beside the PFM.
    let img = image::load_from_memory(&bytes).unwrap();
    assert_eq!(img.color(), image::ColorType::Rgb8);
    assert_eq!(img.to_rgb8().get_pixel(0, 0).0, [0, 0, 0]);
    let alpha = std::fs::read(dir.path().join("s.alpha.pfm")).unwrap();
    assert!(alpha.starts_with(b"Pf\n257 257\n-1.0\n"));
    assert_eq!(alpha.len(), "Pf\n257 257\n-1.0\n".len() + 257 * 257 * 4);
    let raw = std::fs::read(&pfm).unwrap();
    assert!(raw.starts_with(b"PF\n257 257\n-1.0\n"));
    assert_eq!(raw.len(), "PF\n257 257\n-1.0\n".len() + 257 * 257 * 12);
    let o = run(
        &[
            "render",
            "--scene",
            "scenes/sphere-phong-directional.toml",
            "--adapter",
            "no-such-gpu",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no adapter matches `no-such-gpu`"));
}

#[test]
fn an_unlit_pixel_is_opaque_black_in_the_png() {
    if common::gpu().is_none() {
        return;
    }
    // Section 3's shader writes alpha = intensity * diffuse.a: 0 where unlit.
    let dir = tempfile::tempdir().unwrap();
    common::render_to(
        "scenes/sphere-directional-diffuse.toml",
        dir.path(),
        "d.png",
        "d.pfm",
    );
    let png = dir.path().join("d.png");
    let alpha = std::fs::read(dir.path().join("d.alpha.pfm")).unwrap();
    let header = "Pf\n257 257\n-1.0\n".len();
    let a: Vec<f32> = alpha[header..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    // PFM rows run bottom to top; the background's alpha is 1.
    let unlit = a
        .iter()
        .position(|&x| x == 0.0)
        .expect("an unlit pixel of the sphere");
    let (x, y) = ((unlit % 257) as u32, 256 - (unlit / 257) as u32);
    let img = image::open(&png).unwrap();
    assert_eq!(img.color(), image::ColorType::Rgb8, "the PNG is opaque");
    assert_eq!(img.to_rgb8().get_pixel(x, y).0, [0, 0, 0]);
}

#[test]
fn a_frame_over_the_devices_limits_is_refused_naming_the_limit() {
    if common::gpu().is_none() {
        return;
    }
    // 8192 x 8192 is a valid scene, but its 1 GiB Rgba32Float readback is
    // over wgpu's default max_buffer_size: an error before any allocation.
    let (_dir, scene) = common::scene_variant(
        "scenes/sphere-phong-directional.toml",
        &[
            ("width = 257", "width = 8192"),
            ("height = 257", "height = 8192"),
        ],
    );
    let o = run(&["render", "--scene", scene.to_str().unwrap()], &[]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("max_buffer_size"), "{err}");
}

#[test]
fn a_typo_in_a_uniform_source_is_an_error_at_its_manifest_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("programs.toml");
    std::fs::write(
        &path,
        "[uniforms]\n\"Matrices.pvm\" = \"pvm\"\n\"Materials.diffuse\" = \"material.difuse\"\n",
    )
    .unwrap();
    let d = Manifest::load(&path).unwrap_err();
    assert_eq!(d.location.line, 3, "{d:#?}");
    assert!(
        d.message.contains("unknown material quantity `difuse`"),
        "{}",
        d.message
    );
    assert!(d.message.contains("diffuse, ambient"), "{}", d.message);
}

/// Every number of a scene is finite and in its range, and every degenerate
/// camera or transform is refused: at the file, the line of its table and
/// the field (each of these rendered an empty or black image with exit 0).
#[test]
fn degenerate_scenes_are_errors_at_their_table() {
    // (A value that is not a finite f32 is refused at the value itself:
    // `every_number_of_a_scene_must_be_an_f32_at_its_line`.)
    let base = "scenes/sphere-phong-directional.toml";
    let model = |m: &str| format!("shininess = 100.0\n\n[model]\n{m}");
    // (edits, the table the error points at, the field it names)
    type Case<'a> = (Vec<(&'a str, String)>, &'a str, &'a str);
    let cases: Vec<Case> = vec![
        (
            vec![(
                "shininess = 100.0",
                model("rotation = { axis = [0.0, 0.0, 0.0], degrees = 0.0 }"),
            )],
            "[model]",
            "model.rotation.axis",
        ),
        (
            vec![("shininess = 100.0", model("scale = [1.0, 0.0, 1.0]"))],
            "[model]",
            "model.scale",
        ),
        (
            vec![("near = 0.5", "near = 0.0".into())],
            "[camera]",
            "camera.projection",
        ),
        (
            vec![("near = 0.5", "near = 20.0".into())],
            "[camera]",
            "camera.projection",
        ),
        (
            vec![("fov_y = 40.0", "fov_y = 1e-300".into())],
            "[camera]",
            "camera.projection.fov_y",
        ),
        (
            vec![("eye = [0.0, 0.0, 4.0]", "eye = [0.0, 0.0, 0.0]".into())],
            "[camera]",
            "camera",
        ),
        (
            vec![(
                "target = [0.0, 0.0, 0.0]",
                "target = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, 1.0]".into(),
            )],
            "[camera]",
            "camera",
        ),
        (
            vec![("segments = 96", "segments = 4294967295".into())],
            "[mesh]",
            "mesh",
        ),
    ];
    for (edits, table, field) in cases {
        let edits: Vec<(&str, &str)> = edits.iter().map(|(a, b)| (*a, b.as_str())).collect();
        let (_dir, path) = common::scene_variant(base, &edits);
        let text = std::fs::read_to_string(&path).unwrap();
        // The projection is an inline table with a span of its own.
        let at = |l: &str| {
            if field.starts_with("camera.projection") {
                l.starts_with("projection =")
            } else {
                l.trim() == table
            }
        };
        let line = text.lines().position(at).unwrap() + 1;
        let d = Scene::load(&path).unwrap_err();
        assert_eq!(
            d.code,
            shadercheck::diag::Code::SceneRange,
            "{edits:?}: {d:#?}"
        );
        assert_eq!(d.location.line, line, "{edits:?}: {}", d.message);
        assert!(d.message.starts_with(field), "{edits:?}: {}", d.message);
    }
    // No light at all.
    let (_dir, path) = common::scene_variant(
        base,
        &[(
            "[[light]]\nkind = \"directional\"\nspace = \"world\"\ndirection = [1.0, 1.0, 1.0]\n",
            "",
        )],
    );
    let d = Scene::load(&path).unwrap_err();
    assert!(d.message.contains("no `[[light]]`"), "{}", d.message);
}

#[test]
fn an_obj_mesh_must_be_a_regular_file() {
    let spec = MeshSpec::Obj {
        path: "/dev/zero".into(),
    };
    let e = spec.build(Path::new(".")).unwrap_err();
    assert!(e.contains("/dev/zero: not a regular file"), "{e}");
    let e = MeshSpec::Obj {
        path: "tests/fixtures".into(),
    }
    .build(Path::new("."))
    .unwrap_err();
    assert!(e.contains("not a regular file"), "{e}");
}

#[test]
fn field_paths_are_as_written_and_every_parse_error_says_something() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "program = \"x\"\n[image]\nwidth = 10\nheight = \"a\"\n",
    )
    .unwrap();
    let d = Scene::load(&bad).unwrap_err();
    assert!(
        d.message.starts_with("image.height: invalid type"),
        "{}",
        d.message
    );
    assert!(!d.message.contains("serde"), "{}", d.message);
    std::fs::write(&bad, "program = \"x\"\n[mesh]\nkind = \"sphere\"\nrings = ").unwrap();
    let d = Scene::load(&bad).unwrap_err();
    assert_eq!(d.location.line, 4);
    assert!(d.message.contains("expected a value"), "{}", d.message);
}

/// A scene's textures must match the program's samplers, one to one, and
/// each say where its texels come from.
#[test]
fn textures_are_checked_against_the_samplers_of_the_program() {
    let base = std::fs::read_to_string("scenes/sphere-phong-textured.toml").unwrap();
    let manifest = std::fs::canonicalize("glsl/programs.toml").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "sampler = \"texUnit\"",
            "sampler = \"other\"",
            "does not sample",
        ),
        (
            "checkerboard = {",
            "file = \"t.png\"\ncheckerboard = {",
            "not both",
        ),
        ("squares = 8", "squares = 0", "squares 0 is outside"),
        (
            "[0.25, 0.5, 1.0, 1.0]",
            "[0.25, 0.5, 2.0, 1.0]",
            "outside [0, 1]",
        ),
    ];
    for (from, to, message) in cases {
        let path = dir.path().join("scene.toml");
        let text = format!(
            "manifest = {:?}\n{}",
            manifest.display().to_string(),
            base.replacen(from, to, 1)
        );
        std::fs::write(&path, text).unwrap();
        let d = match shadercheck::render::prepare(&path) {
            Ok(_) => panic!("{to}: prepared"),
            Err(d) => d,
        };
        assert!(
            d.iter().any(|d| d.message.contains(message)),
            "{to}: {d:#?}"
        );
    }
    // No texture at all for a program that samples one.
    let path = dir.path().join("scene.toml");
    let cut = base.find("[[texture]]").unwrap();
    let text = format!(
        "manifest = {:?}\n{}",
        manifest.display().to_string(),
        &base[..cut]
    );
    std::fs::write(&path, text).unwrap();
    let d = shadercheck::render::prepare(&path).err().expect("refused");
    assert!(
        d.iter()
            .any(|d| d.message.contains("binds no `[[texture]]` to it")),
        "{d:#?}"
    );
}

/// Every float literal of a scene's text: its byte range.
fn float_literals(text: &str) -> Vec<std::ops::Range<usize>> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = (b[i].is_ascii_digit() || b[i] == b'-')
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts && !text[..i].ends_with('#') {
            let end = (i + 1..b.len())
                .find(|&k| !(b[k].is_ascii_digit() || b[k] == b'.' || b[k] == b'e'))
                .unwrap_or(b.len());
            let lit = &text[i..end];
            if lit.contains('.') {
                out.push(i..end);
            }
            i = end;
        } else {
            i += 1;
        }
    }
    out
}

#[test]
fn every_number_of_a_scene_must_be_an_f32_at_its_line() {
    // Each float field in turn: NaN, infinities, and values an f32 cannot
    // hold are refused at the value, naming its field (scenes written for
    // the corpus, every kind of table: camera, model, lights, GL state).
    let scratch = tempfile::tempdir().unwrap();
    let legacy = std::fs::canonicalize("glsl/legacy/programs.toml").unwrap();
    for base in [
        "scenes/legacy-phong-spot.toml",
        "scenes/sphere-phong-textured.toml",
    ] {
        let text = std::fs::read_to_string(base)
            .unwrap()
            .replace("../glsl/legacy/programs.toml", legacy.to_str().unwrap());
        let text = if text.contains("manifest =") {
            text
        } else {
            let m = std::fs::canonicalize("glsl/programs.toml").unwrap();
            format!("manifest = {:?}\n{text}", m.display().to_string())
        };
        let body = text.find("\n[").unwrap();
        let literals: Vec<_> = float_literals(&text)
            .into_iter()
            .filter(|r| r.start > body)
            .collect();
        assert!(literals.len() > 20, "{base}: {}", literals.len());
        for (n, r) in literals.iter().enumerate() {
            let bad = ["nan", "inf", "-inf", "1e39", "-3.5e38"][n % 5];
            let edited = format!("{}{bad}{}", &text[..r.start], &text[r.end..]);
            let path = scratch.path().join("s.toml");
            std::fs::write(&path, &edited).unwrap();
            let e = shadercheck::scene::Scene::load(&path)
                .expect_err(&format!("{base}: {bad} at {r:?}"));
            let line = edited[..r.start].matches('\n').count() + 1;
            assert_eq!(e.location.line, line, "{base}: {}", e.message);
            assert!(e.message.contains("f32"), "{}", e.message);
        }
    }
}

/// A PNG whose header says `w` x `h`, with one row of data only.
fn png_header_only(w: u32, h: u32) -> Vec<u8> {
    let chunk = |kind: &[u8], data: &[u8]| {
        let mut c = (data.len() as u32).to_be_bytes().to_vec();
        c.extend(kind);
        c.extend(data);
        let mut crc = 0xffff_ffffu32;
        for b in kind.iter().chain(data) {
            crc ^= u32::from(*b);
            for _ in 0..8 {
                crc = if crc & 1 == 1 {
                    (crc >> 1) ^ 0xedb8_8320
                } else {
                    crc >> 1
                };
            }
        }
        c.extend((!crc).to_be_bytes());
        c
    };
    let mut ihdr = w.to_be_bytes().to_vec();
    ihdr.extend(h.to_be_bytes());
    ihdr.extend([8, 6, 0, 0, 0]);
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend(chunk(b"IHDR", &ihdr));
    // An empty zlib stream: far too little data for the size it claims.
    png.extend(chunk(
        b"IDAT",
        &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01],
    ));
    png.extend(chunk(b"IEND", &[]));
    png
}

#[test]
fn huge_and_hostile_scene_inputs_are_refused_before_they_are_built() {
    let base = "scenes/sphere-phong-textured.toml";
    let scratch = tempfile::tempdir().unwrap();
    std::fs::write(
        scratch.path().join("huge.png"),
        png_header_only(23000, 23000),
    )
    .unwrap();
    let fifo = scratch.path().join("pipe");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let lights =
        "[[light]]\nkind = \"directional\"\nspace = \"world\"\ndirection = [1.0, 1.0, 1.0]\n";
    let plane = "kind = \"plane\"\nsize = 2.0\nsubdivisions = 4294967295\n";
    let cases: Vec<(Vec<(&str, String)>, &str)> = vec![
        (
            vec![("kind = \"sphere\"\nradius = 1.0\nsegments = 96\nrings = 48\n", plane.into())],
            "max_buffer_size",
        ),
        // 16 million vertices, but 32 million triangles: a 384 MB index
        // buffer, over the 256 MiB a WebGPU buffer may hold.
        (
            vec![("segments = 96\nrings = 48", "segments = 3999\nrings = 3999".into())],
            "max_buffer_size",
        ),
        (vec![(lights, lights.repeat(3000))], "at most 64"),
        (
            vec![("checkerboard = { size = [64, 32], squares = 8, colours = [[1.0, 1.0, 1.0, 1.0], [0.25, 0.5, 1.0, 1.0]] }", format!("file = {:?}", scratch.path().join("huge.png").display().to_string()))],
            "23000x23000 is larger than 4096",
        ),
        (
            vec![("checkerboard = { size = [64, 32], squares = 8, colours = [[1.0, 1.0, 1.0, 1.0], [0.25, 0.5, 1.0, 1.0]] }", format!("file = {:?}", fifo.display().to_string()))],
            "not a regular file",
        ),
    ];
    for (edits, want) in cases {
        let edits: Vec<(&str, &str)> = edits.iter().map(|(a, b)| (*a, b.as_str())).collect();
        let (_dir, path) = common::scene_variant(base, &edits);
        let err = match Scene::load(&path) {
            Err(d) => vec![d],
            Ok(_) => shadercheck::render::prepare(&path).err().expect(want),
        };
        assert!(
            err.iter().any(|d| d.message.contains(want)),
            "{want}: {err:#?}"
        );
    }
    // A scene or a manifest that is a FIFO or a device.
    for name in [fifo.display().to_string(), "/dev/zero".to_string()] {
        let d = Scene::load(Path::new(&name)).unwrap_err();
        assert!(d.message.contains("not a regular file"), "{}", d.message);
        let (_dir, path) = common::scene_variant(base, &[]);
        let text = std::fs::read_to_string(&path).unwrap();
        let manifest = text.lines().next().unwrap();
        std::fs::write(
            &path,
            text.replace(manifest, &format!("manifest = {name:?}")),
        )
        .unwrap();
        let err = shadercheck::render::prepare(&path).err().unwrap();
        assert!(err[0].message.contains("not a regular file"), "{err:#?}");
    }
}

/// A camera whose depth range a 32-bit depth buffer cannot hold, a scene
/// uniform that names no member, and a constant longer than its member
/// are each bad input (exit 2) at their line, never a run that reports
/// mismatches or packs a default in silence.
#[test]
fn a_depth_range_past_f32_a_misspelt_uniform_and_an_overlong_constant_are_bad_input() {
    let base = "scenes/sphere-phong-directional.toml";
    let (_d, path) = common::scene_variant(base, &[("near = 0.5", "near = 1e-308")]);
    let e = Scene::load(&path).unwrap_err();
    assert!(e.message.contains("far / near"), "{e:#?}");
    assert_eq!(diag::exit_status(&[e]), 2);
    // 2^24 itself is the last ratio the depth buffer resolves.
    let edge = format!("near = {:e}", 10.0 / 16_777_216.0);
    let (_d, path) = common::scene_variant(base, &[("near = 0.5", edge.as_str())]);
    Scene::load(&path).unwrap();
    let program = "program = \"phong-directional\"\n";
    let uniforms = |table: &str| format!("{program}[uniforms]\n{table}\n");
    for (table, want, line) in [
        (
            "\"Materials.shinines\" = 5.0",
            "scene uniform `Materials.shinines` names no member",
            7,
        ),
        (
            "\"Materials.diffuse\" = [0.5, 0.5, 0.5, 1.0, 0.0]",
            "5 values for a `vec4` (4 needed)",
            0,
        ),
    ] {
        let text = uniforms(table);
        let (_d, path) = common::scene_variant(base, &[(program, text.as_str())]);
        let err = render::prepare(&path).err().expect(want);
        assert!(
            err.iter().any(|d| d.message.contains(want)),
            "{want}: {err:#?}"
        );
        assert_eq!(diag::exit_status(&err), 2, "{err:#?}");
        if line > 0 {
            assert_eq!(err[0].location.line, line, "{err:#?}");
        }
    }
}
