//! The OpenGL oracle on Mesa (llvmpipe through EGL, headless): the worker
//! draws what it is given through GL's own interface. Under `CI=true` a
//! missing GL fails these tests; elsewhere they skip.

use crate::common;

use std::collections::BTreeMap;
use std::time::Duration;

use shadercheck::check::{CheckResult, Checker, Options, Oracle, Verdict, GL_TIME_LIMIT};
use shadercheck::gl::{Attribute, GlDraw, GlProfile, Worker};
use shadercheck::port::{PortFault, PortOptions};
use shadercheck::render::Faults;
use std::path::{Path, PathBuf};

fn worker() -> Worker {
    Worker::new(
        env!("CARGO_BIN_EXE_shadercheck").into(),
        Duration::from_secs(60),
    )
    .unwrap()
}

/// A triangle covering the frame's top half (clip y >= 0), in a core
/// context.
fn triangle(fragment: &str) -> GlDraw {
    let p = |x: f32, y: f32| [x, y, 0.5, 1.0];
    GlDraw {
        profile: Some(GlProfile::Core),
        vertex: "#version 330 core\nin vec4 pos;\nvoid main() { gl_Position = pos; }\n".into(),
        fragment: fragment.into(),
        attributes: vec![Attribute {
            name: "pos".into(),
            data: [p(-1.0, 0.0), p(3.0, 0.0), p(-1.0, 4.0)].concat(),
        }],
        indices: vec![0, 1, 2],
        values: BTreeMap::from([("FragmentUniforms.tint".into(), vec![0.25, 0.5, 0.75, 1.0])]),
        width: 8,
        height: 4,
        clear: [0.0, 0.0, 0.0, 1.0],
        ..GlDraw::default()
    }
}

#[test]
fn the_worker_draws_through_gl_s_own_interface() {
    if !common::require_gl() {
        return;
    }
    let mut w = worker();
    let f = w
        .draw(&triangle(
            "#version 330 core\nuniform vec4 tint;\nout vec4 c;\nvoid main() { c = tint; }\n",
        ))
        .unwrap();
    assert!(
        f.linked,
        "{} {} {}",
        f.vertex_log, f.fragment_log, f.link_log
    );
    assert!(f.version.contains("Core Profile"), "{}", f.version);
    assert_eq!(f.pixels.len(), 32);
    // Row 0 is the top row (clip y = +1, as wgpu's): the triangle's rows
    // come first, the cleared ones last.
    assert!(
        f.pixels[..16].iter().all(|p| *p == [0.25, 0.5, 0.75, 1.0]),
        "{:?}",
        f.pixels
    );
    assert!(
        f.pixels[16..].iter().all(|p| *p == [0.0, 0.0, 0.0, 1.0]),
        "{:?}",
        f.pixels
    );
    assert!(f.unset.is_empty(), "{:?}", f.unset);
    // A shader the driver refuses: its log, no pixels; the worker goes on.
    let bad = w
        .draw(&triangle(
            "#version 330 core\nout vec4 c;\nvoid main() { c = 1; }\n",
        ))
        .unwrap();
    assert!(!bad.linked && bad.pixels.is_empty());
    assert!(bad.fragment_log.contains("0:3("), "{}", bad.fragment_log);
    let again = w
        .draw(&triangle(
            "#version 330 core\nuniform vec4 tint;\nout vec4 c;\nvoid main() { c = tint; }\n",
        ))
        .unwrap();
    assert_eq!(again.pixels[0], [0.25, 0.5, 0.75, 1.0]);
}

/// GL 2.1's fixed-function state reaches a compatibility context's shader
/// (`gl_LightSource`, `gl_FrontMaterial`, `gl_Vertex`), and one worker
/// moves between that context and a core one.
#[test]
fn fixed_function_state_and_both_profiles_in_one_worker() {
    use shadercheck::gl::{FixedState, GlLight, GlMaterial};
    if !common::require_gl() {
        return;
    }
    let light = GlLight {
        diffuse: [0.5, 0.25, 1.0, 1.0],
        ..GlLight::default()
    };
    let mut legacy = GlDraw {
        profile: Some(GlProfile::Compatibility),
        vertex: "#version 120\nvoid main() { gl_Position = gl_ModelViewProjectionMatrix * gl_Vertex; }\n"
            .into(),
        fragment: "#version 120\nvoid main() {\n  gl_FragColor = gl_LightSource[1].diffuse * gl_FrontMaterial.diffuse;\n}\n"
            .into(),
        fixed: Some(FixedState {
            lights: vec![GlLight::default(), light],
            material: GlMaterial {
                diffuse: [1.0, 1.0, 0.5, 1.0],
                ..GlMaterial::default()
            },
            ..FixedState::default()
        }),
        ..triangle("")
    };
    legacy.attributes[0].name = "gl_Vertex".into();
    let mut w = worker();
    for _ in 0..2 {
        let f = w.draw(&legacy).unwrap();
        assert!(f.linked, "{} {}", f.vertex_log, f.fragment_log);
        assert!(f.version.contains("Compatibility"), "{}", f.version);
        assert_eq!(f.pixels[0], [0.5, 0.25, 0.5, 1.0], "{:?}", f.unset);
        let core = w
            .draw(&triangle(
                "#version 330 core\nuniform vec4 tint;\nout vec4 c;\nvoid main() { c = tint; }\n",
            ))
            .unwrap();
        assert_eq!(core.pixels[0], [0.25, 0.5, 0.75, 1.0]);
    }
}

// `check` with OpenGL as an oracle: the original shaders drawn as written
// judge the port. Each fault below is the port's or the packer's alone,
// so OpenGL, which compiles the GLSL and packs the blocks itself, sees it.

fn checker(exe: PathBuf, limit: Duration) -> Option<Checker<'static>> {
    if !common::require_gl() {
        return None;
    }
    let gpu = common::gpu()?;
    Some(Checker::with_gl(gpu, exe, limit))
}

fn gl_checker() -> Option<Checker<'static>> {
    let c = checker(env!("CARGO_BIN_EXE_shadercheck").into(), GL_TIME_LIMIT)?;
    assert_eq!(c.gl_unavailable(), None);
    Some(c)
}

fn check(c: &mut Checker, scene: &str, faults: Faults, oracle: Oracle) -> CheckResult {
    let o = Options {
        worst: 5,
        // With the per-pixel table, so that a fault can be located.
        images: true,
        faults,
        program: None,
        oracle,
    };
    c.check(Path::new(scene), &o)
        .unwrap_or_else(|d| panic!("{scene}: {d:#?}"))
}

/// The scene judged by OpenGL alone, with and without the fault: passes
/// without it; with it, fails at more than `share` of the compared pixels.
fn gl_alone_catches(scene: &str, faults: Faults, share: f64) -> CheckResult {
    let mut c = gl_checker().expect("checked by the caller");
    let good = check(&mut c, scene, Faults::default(), Oracle::Gl);
    assert_eq!(good.oracles, [Oracle::Gl]);
    assert_eq!(good.verdict, Verdict::Pass, "{scene}: {:#?}", good.worst);
    assert!(good.pixels.compared > 20_000, "{:?}", good.pixels);
    let bad = check(&mut c, scene, faults, Oracle::Gl);
    assert_eq!(bad.oracles, [Oracle::Gl]);
    assert_eq!(bad.verdict, Verdict::Fail, "{scene}: {:?}", bad.pixels);
    assert!(
        bad.pixels.mismatched as f64 > share * good.pixels.compared as f64,
        "{scene}: {:?}",
        bad.pixels
    );
    let versus = bad
        .gl
        .as_ref()
        .and_then(|g| g.versus_port.as_ref())
        .unwrap();
    assert!(versus.differing > 0, "{versus:?}");
    bad
}

#[test]
fn opengl_alone_fails_naga_s_io_block_miscompile() {
    if gl_checker().is_none() {
        return;
    }
    let faults = Faults {
        port: PortOptions {
            flatten_io_blocks: false,
            ..PortOptions::default()
        },
        ..Faults::default()
    };
    // The whole sphere is shaded from the block's member instead of the
    // vertex input `normal`.
    gl_alone_catches("scenes/sphere-phong-directional.toml", faults, 0.5);
}

#[test]
fn opengl_alone_fails_a_member_packed_4_bytes_off() {
    if gl_checker().is_none() {
        return;
    }
    let faults = Faults {
        misplace: Some(("Materials.diffuse".into(), 4)),
        ..Faults::default()
    };
    // OpenGL packs `Materials` at its own offsets and draws I Kd, with
    // Kd = (0.6, 0.8, 0.6, 1); the port reads Kd 4 bytes on, (0, 0.6, 0.8,
    // 0.6), and draws that times the same interpolated I, OpenGL's alpha.
    // Over every pixel judged: where the two are more than twice the
    // bound apart the pixel mismatches, within half of it (the dark side,
    // I = 0) it passes.
    let r = gl_alone_catches("scenes/sphere-directional-diffuse.toml", faults, 0.4);
    let (must_fail, must_hold) = common::assert_fault_located(&r, |gl| {
        let i = gl[3];
        let port = [0.0, 0.6 * i, 0.8 * i, 0.6 * i];
        let e = [0, 1, 2, 3].map(|c| (port[c] - gl[c]).abs());
        (e, e)
    });
    assert!(
        must_fail > 10_000 && must_hold > 1_000,
        "{must_fail} {must_hold}"
    );
}

#[test]
fn opengl_alone_fails_a_split_array_element_read_one_component_over() {
    if gl_checker().is_none() {
        return;
    }
    let faults = Faults {
        port: PortOptions {
            fault: Some(PortFault::ShiftSplitElement),
            ..PortOptions::default()
        },
        ..Faults::default()
    };
    // `gl_LightSource[i].spotExponent` (and the cut-off, the attenuations)
    // read from the padding of their `vec4`s: the spot's shape is lost
    // wherever its light falls, against Mesa's own fixed-function state.
    let r = gl_alone_catches("scenes/legacy-phong-spot.toml", faults, 0.05);
    let g = r.gl.as_ref().unwrap();
    assert!(g.version.contains("Compatibility"), "{}", g.version);
}

#[test]
fn every_corpus_scene_passes_both_oracles() {
    let Some(mut c) = gl_checker() else { return };
    let scenes = shadercheck::check::scene_files(&[], Path::new("scenes")).unwrap();
    assert!(scenes.len() >= 30);
    for s in scenes {
        let r = check(&mut c, s.to_str().unwrap(), Faults::default(), Oracle::Both);
        assert_eq!(
            r.verdict,
            Verdict::Pass,
            "{}: {:#?}",
            r.scene,
            r.diagnostics
        );
        assert_eq!(r.oracles, [Oracle::Reference, Oracle::Gl], "{}", r.scene);
        let g = r.gl.as_ref().unwrap();
        assert!(g.drew, "{}: {:#?}", r.scene, g.logs);
        let p = g.pixels.as_ref().unwrap();
        // GL's frame is judged as the port's is, value by value: not
        // vacuous.
        assert_eq!(p.mismatched, 0, "{}: {:#?}", r.scene, g.worst);
        assert!(p.compared > 20_000, "{}: {p:?}", r.scene);
        // The notes' programs need a core context, the legacy ones GL 2.1's
        // built-ins.
        let legacy = r.scene.contains("legacy-");
        assert_eq!(
            g.version.contains("Compatibility"),
            legacy,
            "{}: {}",
            r.scene,
            g.version
        );
    }
}

/// A stand-in for the worker: it answers the first request through the
/// real worker (the probe), then runs `then` on the next (a crash, a
/// hang). Each worker it is started as does the same.
fn faulty_worker(dir: &Path, then: &str) -> PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let script = dir.join("worker.sh");
    let real = env!("CARGO_BIN_EXE_shadercheck");
    std::fs::write(
        &script,
        format!(
            "#!/bin/sh\nread -r line\necho \"$line\" | '{real}' __gl-worker\nread -r line\n{then}\n"
        ),
    )
    .unwrap();
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
    script
}

#[test]
fn a_crashing_or_hanging_driver_fails_only_its_result_naming_the_shaders() {
    if !common::require_gl() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for (then, says) in [
        ("kill -SEGV $$", "signal: 11"),
        ("sleep 60", "ran past its 2-second limit"),
    ] {
        let exe = faulty_worker(dir.path(), then);
        let Some(mut c) = checker(exe, Duration::from_secs(2)) else {
            return;
        };
        assert_eq!(c.gl_unavailable(), None);
        let scene = "scenes/sphere-point-light.toml";
        let r = check(&mut c, scene, Faults::default(), Oracle::Both);
        assert_eq!(r.verdict, Verdict::Fail, "{then}");
        let d = r
            .diagnostics
            .iter()
            .find(|d| d.code == shadercheck::diag::Code::GlCrash)
            .unwrap_or_else(|| panic!("{then}: {:#?}", r.diagnostics));
        assert!(d.message.contains(says), "{}", d.message);
        assert!(
            d.message.contains("glsl/4-point-light.vert")
                && d.message.contains("glsl/3.3-phong.frag"),
            "{}",
            d.message
        );
        // The port was still judged by the reference, and the next scene
        // gets a new worker (which answers its first request).
        assert_eq!(r.pixels.mismatched, 0);
        let next = check(&mut c, scene, Faults::default(), Oracle::Both);
        assert_eq!(
            next.verdict,
            Verdict::Pass,
            "{then}: {:#?}",
            next.diagnostics
        );
        assert_eq!(next.oracles, [Oracle::Reference, Oracle::Gl]);
    }
}

/// A worker on a machine whose EGL has no driver (libglvnd finds no
/// vendor): what a machine without Mesa's EGL gives.
fn driverless_worker(dir: &Path) -> PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let script = dir.join("no-egl.sh");
    let real = env!("CARGO_BIN_EXE_shadercheck");
    std::fs::write(
        &script,
        format!("#!/bin/sh\n__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent exec '{real}' \"$@\"\n"),
    )
    .unwrap();
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
    script
}

#[test]
fn without_opengl_the_reference_judges_alone_and_says_why() {
    let Some(gpu) = common::gpu() else { return };
    let dir = tempfile::tempdir().unwrap();
    let mut c = Checker::with_gl(gpu, driverless_worker(dir.path()), GL_TIME_LIMIT);
    let why = c.gl_unavailable().expect("no EGL display").to_string();
    assert!(why.contains("EGL"), "{why}");
    let r = check(
        &mut c,
        "scenes/sphere-point-light.toml",
        Faults::default(),
        Oracle::Both,
    );
    assert_eq!(r.verdict, Verdict::Pass);
    assert_eq!(r.oracles, [Oracle::Reference]);
    assert!(r.gl.is_none());
    // OpenGL as the only oracle: that result has no judge.
    let r = check(
        &mut c,
        "scenes/sphere-point-light.toml",
        Faults::default(),
        Oracle::Gl,
    );
    assert_eq!(r.verdict, Verdict::Fail);
    assert!(r
        .diagnostics
        .iter()
        .any(|d| d.is_error() && d.code == shadercheck::diag::Code::GlUnavailable));
}

#[test]
fn the_cli_says_in_one_line_why_opengl_did_not_run() {
    if common::gpu().is_none() {
        return;
    }
    let run = |oracle: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_shadercheck"))
            .args(["check", "scenes/sphere-point-light.toml", "--no-images"])
            .args(["--oracle", oracle])
            .env("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent")
            .output()
            .unwrap()
    };
    let only = run("gl");
    let err = String::from_utf8_lossy(&only.stderr);
    assert_eq!(only.status.code(), Some(3), "{err}");
    assert!(
        err.starts_with("error[gl]: the OpenGL oracle cannot run"),
        "{err}"
    );
    assert!(err.contains("libegl-mesa0"), "{err}");
    let both = run("both");
    let err = String::from_utf8_lossy(&both.stderr);
    assert_eq!(both.status.code(), Some(0), "{err}");
    assert_eq!(
        err.lines().filter(|l| l.contains("[gl]")).count(),
        1,
        "{err}"
    );
    let out = String::from_utf8_lossy(&both.stdout);
    assert!(out.contains("OpenGL did not run"), "{out}");
}

#[test]
fn opengl_alone_lets_the_two_rasterizers_differ_only_where_the_rules_allow() {
    // Flat shading and nearest texels: on a horizontal edge through pixel
    // centres GL (origin flipped to the top left) and Vulkan give the
    // pixel to different triangles, and texel boundaries split likewise;
    // each is a choice the reference allows, and the port is judged by
    // OpenGL's value moved to its own choice.
    let Some(mut c) = gl_checker() else { return };
    for scene in [
        "scenes/sphere-blinn-phong-flat.toml",
        "scenes/sphere-phong-textured.toml",
    ] {
        let r = check(&mut c, scene, Faults::default(), Oracle::Gl);
        assert_eq!(r.verdict, Verdict::Pass, "{scene}: {:#?}", r.worst);
        assert!(r.pixels.other_choice > 0, "{scene}: {:?}", r.pixels);
        assert!(
            r.pixels.other_choice < r.pixels.edge + r.pixels.ambiguous,
            "{scene}: {:?}",
            r.pixels
        );
    }
}

/// A built-in function newer than the shader's version, and an int where
/// a float is needed in a language without implicit conversions: the port
/// refuses each exactly where OpenGL does, one version below the first
/// that has the feature, and translates it from that version on.
#[test]
fn the_port_refuses_what_opengl_rejects_for_the_version_and_nothing_more() {
    if !common::require_gl() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // (a float expression, the first version that has it)
    let features = [
        ("transpose(m)[0][0]", 120),
        ("textureLod(t, vec2(0.5), 0.0).x", 130),
        ("round(m[0][0])", 130),
        ("inverse(m)[0][0]", 140),
        ("determinant(m)", 120),
        ("float(floatBitsToInt(m[0][0]))", 330),
        ("fma(m[0][0], 2.0, 1.0)", 400),
        ("float(packSnorm2x16(m[0]))", 420),
        ("float(textureQueryLevels(t))", 430),
        ("max(m[0][0], 0)", 120),
        ("m[0][0] * 2", 120),
    ];
    let below = |v: u16| match v {
        120 => 110,
        130 => 120,
        140 => 130,
        330 => 150,
        400 => 330,
        420 => 410,
        430 => 420,
        _ => unreachable!(),
    };
    let mut rejected = std::collections::BTreeSet::new();
    for (i, (expr, min)) in features.iter().enumerate() {
        for v in [below(*min), *min] {
            let name = format!("f{i}-{v}.vert");
            let text = format!(
                "#version {v}\nuniform sampler2D t;\nuniform mat2 m;\nvoid main() {{\n    \
                 float x = {expr};\n    gl_Position = vec4(x);\n}}\n"
            );
            std::fs::write(dir.path().join(&name), text).unwrap();
            if v < *min {
                rejected.insert(name);
            }
        }
    }
    let es = "#version 300 es\nvoid main() {\n    float x = 1;\n    gl_Position = vec4(x);\n}\n";
    std::fs::write(dir.path().join("es.vert"), es).unwrap();
    rejected.insert("es.vert".to_string());
    let exe = Path::new(env!("CARGO_BIN_EXE_shadercheck"));
    let out = translate_with_gl(dir.path(), exe, "json");
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let shaders = doc["opengl"]["shaders"].as_array().unwrap();
    assert_eq!(shaders.len(), 2 * features.len() + 1);
    for s in shaders {
        let file = s["file"].as_str().unwrap().trim_start_matches("./");
        let gl_rejects = rejected.contains(file);
        assert_eq!(s["gl"] == "compiled", !gl_rejects, "OpenGL on {file}: {s}");
        assert!(s["disagreement"].is_null(), "{file}: {s}");
    }
    // Each refusal names the feature at its line.
    let text = String::from_utf8_lossy(
        &std::process::Command::new(exe)
            .args(["translate", "f1-120.vert", "f9-110.vert"])
            .current_dir(dir.path())
            .output()
            .unwrap()
            .stdout,
    )
    .to_string();
    assert!(
        text.contains("`textureLod` is a built-in function from GLSL 1.30")
            && text.contains("f1-120.vert:5:"),
        "{text}"
    );
    assert!(
        text.contains("`0` is an int where a float is needed") && text.contains("f9-110.vert:5:"),
        "{text}"
    );
}

/// What a version or profile lacks, names GLSL reserves, misplaced
/// qualifiers and malformed directives: each shader is refused by the port
/// exactly where OpenGL rejects it, and the controls beside them (the same
/// construct in a version or profile that has it) translate.
#[test]
fn the_port_refuses_what_the_version_profile_and_directives_forbid_as_opengl_does() {
    if !common::require_gl() {
        return;
    }
    // (file, text, OpenGL rejects it)
    let cases: &[(&str, &str, bool)] = &[
        ("mv-330.vert", "#version 330\nin vec4 p;\nvoid main() { gl_Position = gl_ModelViewMatrix * p; }\n", true),
        ("mv-330c.vert", "#version 330 compatibility\nin vec4 p;\nvoid main() { gl_Position = gl_ModelViewMatrix * p; }\n", false),
        ("mv-140.vert", "#version 140\nin vec4 p;\nvoid main() { gl_Position = gl_ModelViewMatrix * p; }\n", false),
        ("mv-es.vert", "#version 300 es\nin vec4 p;\nvoid main() { gl_Position = gl_ModelViewMatrix * p; }\n", true),
        ("ftransform-330.vert", "#version 330 core\nvoid main() { gl_Position = ftransform(); }\n", true),
        ("texcoord-150.vert", "#version 150\nin vec4 p;\nvoid main() { gl_TexCoord[0] = p; gl_Position = p; }\n", true),
        ("fragcolor-420.frag", "#version 420\nvoid main() { gl_FragColor = vec4(1.0); }\n", true),
        ("fragcolor-410.frag", "#version 410\nvoid main() { gl_FragColor = vec4(1.0); }\n", false),
        ("fragcolor-es.frag", "#version 300 es\nprecision mediump float;\nvoid main() { gl_FragColor = vec4(1.0); }\n", true),
        ("es100.frag", "#version 100\nprecision mediump float;\nuniform sampler2D t;\nvarying vec2 uv;\nvoid main() { gl_FragColor = texture2D(t, uv); }\n", false),
        ("varying-420.vert", "#version 420\nvarying vec3 n;\nin vec4 p;\nvoid main() { n = p.xyz; gl_Position = p; }\n", true),
        ("varying-410.vert", "#version 410\nvarying vec3 n;\nin vec4 p;\nvoid main() { n = p.xyz; gl_Position = p; }\n", false),
        ("texture2D-420.frag", "#version 420\nuniform sampler2D t;\nout vec4 c;\nvoid main() { c = texture2D(t, vec2(0.5)); }\n", true),
        ("glname.frag", "#version 330\nout vec4 c;\nfloat gl_foo = 1.0;\nvoid main() { c = vec4(gl_foo); }\n", true),
        ("glvertex.vert", "#version 120\nattribute vec4 gl_Vertex;\nvoid main() { gl_Position = gl_Vertex; }\n", true),
        ("clipdistance.vert", "#version 130\nout float gl_ClipDistance[2];\nin vec4 p;\nvoid main() { gl_ClipDistance[0] = 1.0; gl_Position = p; }\n", false),
        ("nested-330.frag", "#version 330\nstruct S { struct T { float a; } t; };\nuniform S s;\nout vec4 c;\nvoid main() { c = vec4(s.t.a); }\n", true),
        ("nested-110.frag", "#version 110\nstruct S { struct T { float a; } t; };\nuniform S s;\nvoid main() { gl_FragColor = vec4(s.t.a); }\n", false),
        ("flat-120.vert", "#version 120\nflat varying vec3 n;\nvoid main() { n = vec3(1.0); gl_Position = vec4(0.0); }\n", true),
        ("uint-120.vert", "#version 120\nuniform uint k;\nvoid main() { gl_Position = vec4(float(k)); }\n", true),
        ("flat-out.frag", "#version 330\nflat out vec4 c;\nvoid main() { c = vec4(1.0); }\n", true),
        ("noperspective-out.frag", "#version 330\nnoperspective out vec4 c;\nvoid main() { c = vec4(1.0); }\n", true),
        ("flat-in.vert", "#version 330\nflat in vec4 p;\nvoid main() { gl_Position = p; }\n", true),
        ("invariant-local.vert", "#version 330\nin vec4 p;\nvoid main() { invariant gl_Position; gl_Position = p; }\n", true),
        ("invariant-global.vert", "#version 330\nin vec4 p;\ninvariant gl_Position;\nvoid main() { gl_Position = p; }\n", false),
        ("fragdata.frag", "#version 120\nvoid main() { gl_FragData[100000] = vec4(1.0); }\n", true),
        ("macro-params.frag", "#version 330\n#define F(x, x) x\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n", true),
        ("extension.frag", "#version 330\n#extension GL_FOO : require\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n", true),
        ("version-late.frag", "#define X 1\n#version 330\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n", true),
        ("version-999.frag", "#version 999\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n", true),
        ("version-0.frag", "#version 0\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n", true),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (name, text, _) in cases {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let exe = Path::new(env!("CARGO_BIN_EXE_shadercheck"));
    let out = translate_with_gl(dir.path(), exe, "json");
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let shaders = doc["opengl"]["shaders"].as_array().unwrap();
    assert_eq!(shaders.len(), cases.len());
    for s in shaders {
        let file = s["file"].as_str().unwrap().trim_start_matches("./");
        let (_, _, rejects) = cases.iter().find(|c| c.0 == file).unwrap();
        assert_eq!(s["gl"] == "rejected", *rejects, "OpenGL on {file}: {s}");
        assert!(s["disagreement"].is_null(), "{file}: {s}");
    }
    // Each refusal is at the construct, in the user's terms.
    let text = |name: &str| {
        let out = std::process::Command::new(exe)
            .args(["translate", name])
            .current_dir(dir.path())
            .output()
            .unwrap();
        String::from_utf8_lossy(&out.stdout).to_string()
    };
    for (name, at, says) in [
        ("mv-330.vert", ":3:", "is not in GLSL 3.30's core profile"),
        ("fragcolor-es.frag", ":3:", "is not in GLSL ES 3.00"),
        ("glname.frag", ":3:", "reserves for its built-ins"),
        (
            "nested-330.frag",
            ":2:",
            "a struct defined inside another struct",
        ),
        ("flat-out.frag", ":2:", "on a fragment stage's output"),
        ("invariant-local.vert", ":3:", "not inside a function"),
        ("fragdata.frag", ":2:", "has 8 elements"),
        ("macro-params.frag", ":2:", "named twice"),
        ("extension.frag", ":2:", "cannot honour it"),
        ("version-late.frag", ":2:", "must come first"),
        ("version-999.frag", ":1:", "is not a version of GLSL"),
    ] {
        let t = text(name);
        assert!(
            t.contains(&format!("{name}{at}")) && t.contains(says),
            "{name}: {t}"
        );
    }
}

/// `translate --oracle gl` on a folder: each shader compiled as written on
/// OpenGL, and the two verdicts compared.
fn translate_with_gl(dir: &Path, exe: &Path, format: &str) -> std::process::Output {
    std::process::Command::new(exe)
        .args(["translate", ".", "--oracle", "gl", "--format", format])
        .current_dir(dir)
        .output()
        .unwrap()
}

#[test]
fn translate_names_each_shader_opengl_and_shadercheck_disagree_on() {
    if !common::require_gl() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| std::fs::write(dir.path().join(name), text).unwrap();
    // A `const` initialized from a uniform: GL refuses it, the port does
    // not check constness yet (a known silent acceptance).
    write(
        "const-init.vert",
        "#version 330 core\nuniform float u;\nvoid main() {\n    const float k = sin(u);\n    \
         gl_Position = vec4(k);\n}\n",
    );
    // A case falling through to the next: GLSL allows it, naga's WGSL
    // writer refuses it.
    write(
        "fallthrough.frag",
        "#version 330 core\nout vec4 c;\nvoid main() {\n    int i = 1;\n    switch (i) {\n    \
         case 0: c = vec4(0.0);\n    case 1: c = vec4(1.0); break;\n    default: c = vec4(2.0);\n    \
         }\n}\n",
    );
    write(
        "good.frag",
        "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n",
    );
    let exe = Path::new(env!("CARGO_BIN_EXE_shadercheck"));
    let out = translate_with_gl(dir.path(), exe, "text");
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(
        text.contains("OpenGL rejects, translated  ./const-init.vert"),
        "{text}"
    );
    // GL's own message, at the line the user wrote.
    assert!(text.contains("./const-init.vert:4:"), "{text}");
    assert!(
        text.contains("OpenGL compiles, refused    ./fallthrough.frag"),
        "{text}"
    );
    assert!(
        text.contains("OpenGL compiled 2 of 3 shaders, rejected 1, did not run 0; 1 rejected"),
        "{text}"
    );
    let out = translate_with_gl(dir.path(), exe, "json");
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let shaders = doc["opengl"]["shaders"].as_array().unwrap();
    let of = |name: &str| {
        shaders
            .iter()
            .find(|s| s["file"].as_str().unwrap().ends_with(name))
            .unwrap()
    };
    assert_eq!(of("const-init.vert")["disagreement"], "gl-rejects");
    assert_eq!(of("fallthrough.frag")["disagreement"], "gl-accepts");
    assert_eq!(of("good.frag")["gl"], "compiled");
    assert!(of("good.frag")["disagreement"].is_null());
    // Without OpenGL, the one oracle asked for: one line, exit 3.
    let none = driverless_worker(dir.path());
    let out = translate_with_gl(dir.path(), &none, "text");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(
        err.starts_with("error[gl]: the OpenGL oracle cannot run"),
        "{err}"
    );
}
