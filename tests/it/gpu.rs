//! The GPU path on a real Vulkan device (lavapipe in CI): every scene
//! renders, analytic pixels match the lighting equations within a derived
//! tolerance, and the probes feed exact inputs to one stage at a time.
//! Under `CI=true` a missing adapter fails these tests; elsewhere they skip.

use std::path::Path;

use crate::common;

use common::gpu;
use glam::{DMat3, DVec3, DVec4};
use shadercheck::corpus::{Ambient, LightKind, Manifest, Term};
use shadercheck::gpu::Gpu;
use shadercheck::probe::{self, Case};
use shadercheck::program::{self, ReadyProgram};
use shadercheck::render;

fn scenes(prefix: &str) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir("scenes")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with(prefix))
        .collect();
    v.sort();
    v
}

#[test]
fn every_scene_renders_without_validation_errors() {
    let Some(gpu) = gpu() else { return };
    let all = scenes("");
    assert_eq!(all.len(), 32, "the corpus's scenes, counted");
    for path in all {
        let p = render::prepare(&path).unwrap_or_else(|d| panic!("{}: {d:#?}", path.display()));
        let img = render::render(gpu, &p).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            img.pixels.iter().all(|px| px.iter().all(|c| c.is_finite())),
            "{}: non-finite pixels",
            path.display()
        );
        let lit = img.pixels.iter().filter(|px| px[..3] != [0.0; 3]).count();
        assert!(lit > 1000, "{}: only {lit} lit pixels", path.display());
    }
}

/// The colour the notes' equations give for a directional light at one
/// point, in f64: `n`, `l`, `e` unit vectors in camera space.
/// Material terms in f64: diffuse, ambient, specular, shininess.
#[derive(Clone, Copy)]
struct Terms {
    kd: DVec4,
    ka: DVec4,
    ks: DVec4,
    s: f64,
}

fn directional_colour(p: &ReadyProgram, t: &Terms, n: DVec3, l: DVec3, e: DVec3) -> (DVec4, f64) {
    let Terms { kd, ka, ks, s } = *t;
    let m = p.spec.model.as_ref().unwrap();
    let i = n.dot(l).max(0.0);
    let gated = m.specular_gate == shadercheck::corpus::SpecularGate::Diffuse;
    let spec = if m.terms.contains(&Term::Specular) && (i > 0.0 || !gated) {
        let base = match m.specular {
            shadercheck::corpus::SpecularForm::BlinnPhong => (l + e).normalize().dot(n),
            // reflect(-l, n) = -l + 2 (n.l) n
            shadercheck::corpus::SpecularForm::PhongReflect => e.dot(2.0 * n.dot(l) * n - l),
        };
        base.max(0.0).powf(s)
    } else {
        0.0
    };
    let lit = kd * i + ks * spec;
    let c = match m.ambient {
        Ambient::None => lit,
        Ambient::Additive => lit + ka,
        Ambient::Floor => lit.max(ka),
        Ambient::ScaledAdditive { factor } => kd * (i + factor) + ks * spec,
        Ambient::ScaledFloor { factor } => lit.max(kd * factor),
    };
    (c, spec)
}

#[test]
fn sphere_centre_pixel_matches_the_lighting_equation() {
    let Some(gpu) = gpu() else { return };
    let mut checked = 0;
    for path in scenes("sphere-") {
        let p = render::prepare(&path).unwrap();
        // (A textured program is checked whole, by `check`.)
        if p.program.spec.model.as_ref().unwrap().light != LightKind::Directional
            || p.program.spec.model.as_ref().unwrap().texture.is_some()
        {
            continue;
        }
        let img = render::render(gpu, &p).unwrap();
        // 257 px: the centre pixel's centre is on the axis, where the sphere
        // has a vertex at (0, 0, 1); its normal points at the camera.
        let got = img.at(img.width / 2, img.height / 2);
        let mat = &p.scene.material;
        let m = p.values.matrices;
        let n = (m.normal * DVec3::Z).normalize();
        let l = m
            .view
            .transform_vector3(p.values.lights[0].direction)
            .normalize();
        let pos = m.view_model.transform_point3(DVec3::Z);
        let e = (-pos).normalize();
        let s = *mat.shininess.get_ref();
        let terms = Terms {
            kd: DVec4::from(mat.diffuse),
            ka: DVec4::from(mat.ambient),
            ks: DVec4::from(mat.specular),
            s,
        };
        let (want, spec) = directional_colour(&p.program, &terms, n, l, e);
        // Tolerance (precision.md): every f32 operation is correctly rounded
        // except inversesqrt (2 ULP) and pow. The dot products and
        // normalisations on f32-rounded inputs stay within 10 ULP of the
        // f64 value (an ULP at most 2^-23 of it), so each term is off by
        // at most 10 * 2^-23 of its magnitude; pow(x, s) adds lavapipe's
        // own relative error (its `Profile`: base + per_exponent * s) and
        // carries x's relative error times s. The centre sample sits on a
        // vertex (barycentric weight 1, one rounding in the divide).
        let ulps = 10.0 * f64::from(f32::EPSILON);
        let pow = shadercheck::reference::Profile::LAVAPIPE;
        let pow_rel = pow.pow_rel_base + (pow.pow_rel_per_exponent + ulps) * s;
        for c in 0..4 {
            let terms = want[c].abs() + mat.ambient[c].abs() + mat.specular[c].abs() * spec;
            let tol = ulps * terms + pow_rel * mat.specular[c].abs() * spec;
            let err = (f64::from(got[c]) - want[c]).abs();
            assert!(
                err <= tol,
                "{}: channel {c}: gpu {} f64 {} (err {err:e} > tol {tol:e})",
                path.display(),
                got[c],
                want[c]
            );
        }
        checked += 1;
    }
    // (The flat program passes too: the triangle covering the centre
    // pixel has the centre vertex as its provoking vertex.)
    assert_eq!(checked, 9, "every directional program");
}

#[test]
fn background_pixels_are_the_clear_colour_exactly() {
    let Some(gpu) = gpu() else { return };
    let p = render::prepare(Path::new("scenes/sphere-phong-directional.toml")).unwrap();
    let img = render::render(gpu, &p).unwrap();
    let bg = p.scene.image.background.map(|c| c as f32);
    for (x, y) in [
        (0, 0),
        (img.width - 1, 0),
        (0, img.height - 1),
        (img.width - 1, img.height - 1),
        (3, img.height / 2),
    ] {
        assert_eq!(img.at(x, y), bg, "pixel ({x}, {y})");
    }
}

/// A deterministic stream of unit vectors (xorshift).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn unit(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(self.next(), self.next(), self.next()) * 2.0 - 1.0;
            if (0.1..=1.0).contains(&v.length()) {
                return v.normalize();
            }
        }
    }
}

fn f32s(v: DVec3) -> Vec<f32> {
    v.to_array().map(|x| x as f32).to_vec()
}

fn program(name: &str) -> ReadyProgram {
    let m = Manifest::load(Path::new("glsl/programs.toml")).unwrap();
    program::ready_program(&m, name, Default::default()).unwrap()
}

#[test]
fn fragment_probe_of_the_per_pixel_shader_matches_f64() {
    let Some(gpu) = gpu() else { return };
    let p = program("phong-directional");
    let scene =
        shadercheck::scene::Scene::load(Path::new("scenes/sphere-phong-directional.toml")).unwrap();
    let mut material = scene.material.clone();
    material.shininess = toml::Spanned::new(0..0, 20.0);
    let values = shadercheck::scene::values::SceneValues {
        matrices: scene.matrices(),
        lights: scene.world_lights(),
        material: material.clone(),
        light_model_ambient: scene.light_model.ambient,
    };
    let uniforms = p.uniforms(Some(&values), &Default::default()).unwrap();
    let fs = &p.fragment;
    let inputs = &fs.reflection.inputs;
    let names: Vec<&str> = inputs.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["DataIn.normal", "DataIn.eye", "DataIn.lightDir"]);
    let mut rng = Rng(0x5eed_1234_abcd_ef01);
    let mut cases: Vec<Case> = Vec::new();
    let mut vectors = Vec::new();
    while cases.len() < 400 {
        // Unnormalised inputs, as interpolation delivers them.
        let (n, e, l) = (
            rng.unit() * (0.5 + rng.next()),
            rng.unit() * (1.0 + 4.0 * rng.next()),
            rng.unit() * (0.5 + rng.next()),
        );
        let (nn, ln, en) = (n.normalize(), l.normalize(), e.normalize());
        // Hard cases are flagged, not compared: the shader branches on
        // n.l > 0, and the half vector of l = -e has no direction.
        if nn.dot(ln).abs() < 1e-4 || (ln + en).length() < 1e-3 {
            continue;
        }
        cases.push(vec![f32s(n), f32s(e), f32s(l)]);
        vectors.push((nn, ln, en));
    }
    let got = probe::probe_fragment(gpu, &fs.translation.module, inputs, &uniforms, &cases, None)
        .unwrap();
    let (kd, ka, ks) = (
        DVec4::from(material.diffuse),
        DVec4::from(material.ambient),
        DVec4::from(material.specular),
    );
    let mut lit = 0;
    for (i, ((n, l, e), g)) in vectors.iter().zip(&got).enumerate() {
        let (want, spec) = directional_colour(
            &p,
            &Terms {
                kd,
                ka,
                ks,
                s: 20.0,
            },
            *n,
            *l,
            *e,
        );
        lit += usize::from(n.dot(*l) > 0.0);
        for c in 0..4 {
            // Same derivation as the centre-pixel test; the inputs are exact here.
            let tol = 1e-5 * (want[c].abs() + ka[c].abs() + ks[c] * spec) + 5e-6 * 20.0 * spec;
            let err = (f64::from(g[c]) - want[c]).abs();
            assert!(
                err <= tol,
                "case {i}: channel {c}: gpu {} f64 {} err {err:e} tol {tol:e}",
                g[c],
                want[c]
            );
        }
    }
    assert!(
        lit > 100,
        "both branches are exercised ({lit} lit of {})",
        cases.len()
    );
}

#[test]
fn vertex_probe_returns_the_transformed_vectors() {
    let Some(gpu) = gpu() else { return };
    let p = program("phong-directional");
    // Rotation and non-uniform scale: the normal matrix is not the model matrix.
    let scene =
        shadercheck::scene::Scene::load(Path::new("scenes/fig-2.1-nonuniform-scale.toml")).unwrap();
    let values = shadercheck::scene::values::SceneValues::of(&scene);
    let uniforms = p.uniforms(Some(&values), &Default::default()).unwrap();
    let vs = &p.vertex;
    let mut rng = Rng(0x0dd_ba11_cafe_f00d);
    let mut cases: Vec<Case> = Vec::new();
    let mut inputs = Vec::new();
    for _ in 0..300 {
        let pos = DVec3::new(rng.next(), rng.next(), rng.next()) * 2.0 - 1.0;
        let n = rng.unit();
        cases.push(vec![
            vec![pos.x as f32, pos.y as f32, pos.z as f32, 1.0],
            f32s(n),
        ]);
        inputs.push((pos, n));
    }
    let out = probe::probe_vertex(
        gpu,
        &vs.translation.module,
        &vs.reflection.inputs,
        &vs.reflection.outputs,
        &uniforms,
        &cases,
        None,
    )
    .unwrap();
    let keys: Vec<&str> = vs
        .reflection
        .outputs
        .iter()
        .map(|o| o.key.as_str())
        .collect();
    assert_eq!(keys, ["Data.normal", "Data.eye", "Data.lightDir"]);
    let m = values.matrices;
    let light = values.lights[0].direction;
    let eps = f64::from(f32::EPSILON) / 2.0;
    for (i, (pos, n)) in inputs.iter().enumerate() {
        let expected = [
            ((m.normal * *n).normalize(), 8.0 * eps * 4.0),
            (-m.view_model.transform_point3(*pos), 0.0),
            (m.view.transform_vector3(light), 0.0),
        ];
        for (k, (want, unit_tol)) in expected.iter().enumerate() {
            let got = out[k][i].unwrap_or_else(|| panic!("case {i} was clipped"));
            // A matrix-vector product on f32-rounded inputs: each component
            // is within (n + 2) * eps of the sum of the magnitudes of its
            // products (n = 4), doubled for the rounding of the matrix.
            let mags: DVec3 = match k {
                0 => DVec3::ONE,
                1 => {
                    DMat3::from_mat4(m.view_model).abs() * pos.abs()
                        + m.view_model.w_axis.truncate().abs()
                }
                _ => DMat3::from_mat4(m.view).abs() * light.abs(),
            };
            for c in 0..3 {
                let tol = if k == 0 {
                    *unit_tol
                } else {
                    12.0 * eps * mags[c]
                };
                let err = (f64::from(got[c]) - want[c]).abs();
                assert!(
                    err <= tol,
                    "case {i}: output {k} comp {c}: gpu {} f64 {} err {err:e} tol {tol:e}",
                    got[c],
                    want[c]
                );
            }
        }
    }
}

/// Every stage of every program that translates can be probed: inputs from
/// reflection, a generated partner stage, finite results.
#[test]
fn every_shader_of_the_corpus_can_be_probed() {
    let Some(gpu) = gpu() else { return };
    let m = Manifest::load(Path::new("glsl/programs.toml")).unwrap();
    let mut probed = std::collections::BTreeSet::new();
    for spec in m.programs.iter().filter(|p| p.expect.is_none()) {
        let p = program::ready_program(&m, &spec.name, Default::default()).unwrap();
        // A stable variant runs with its original's scene.
        let scene = shadercheck::scene::Scene::load(Path::new(&format!(
            "scenes/sphere-{}.toml",
            spec.name.trim_end_matches("-stable")
        )))
        .unwrap();
        let values = shadercheck::scene::values::SceneValues::of(&scene);
        let uniforms = p.uniforms(Some(&values), &Default::default()).unwrap();
        let mut rng = Rng(0x1234_5678);
        let case = |vars: &[shadercheck::port::PortedVar], rng: &mut Rng| -> Case {
            vars.iter()
                .map(|v| match (v.name.as_str(), &v.ty) {
                    ("position", _) => vec![0.3, -0.2, 0.5, 1.0],
                    (_, shadercheck::types::GlslType::Vector { size: 4, .. }) => {
                        [f32s(rng.unit()), vec![1.0]].concat()
                    }
                    (_, shadercheck::types::GlslType::Vector { size: 2, .. }) => {
                        f32s(rng.unit())[..2].to_vec()
                    }
                    _ => f32s(rng.unit()),
                })
                .collect()
        };
        let vs_cases: Vec<Case> = (0..16)
            .map(|_| case(&p.vertex.reflection.inputs, &mut rng))
            .collect();
        let out = probe::probe_vertex(
            gpu,
            &p.vertex.translation.module,
            &p.vertex.reflection.inputs,
            &p.vertex.reflection.outputs,
            &uniforms,
            &vs_cases,
            None,
        )
        .unwrap();
        assert_eq!(out.len(), p.vertex.reflection.outputs.len());
        for values in &out {
            for v in values {
                let v = v.expect("not clipped");
                assert!(v.iter().all(|c| c.is_finite()), "{}: {v:?}", spec.vertex);
            }
        }
        let fs_cases: Vec<Case> = (0..16)
            .map(|_| case(&p.fragment.reflection.inputs, &mut rng))
            .collect();
        let got = probe::probe_fragment(
            gpu,
            &p.fragment.translation.module,
            &p.fragment.reflection.inputs,
            &uniforms,
            &fs_cases,
            None,
        )
        .unwrap();
        assert!(
            got.iter().flatten().all(|c| c.is_finite()),
            "{}",
            spec.fragment
        );
        probed.insert(spec.vertex.clone());
        probed.insert(spec.fragment.clone());
    }
    assert_eq!(
        probed.len(),
        27,
        "every shader but the defective 3.2 listing (11), the 10 stable variants and the 6 \
        variants (3 trade-off, 2 textured, 1 reflection-vector): {probed:?}"
    );
}

#[test]
fn probe_cli_runs_case_tables() {
    if gpu().is_none() {
        return;
    }
    for (file, outputs) in [
        ("tests/fixtures/probes/phong-fragment.toml", 1),
        ("tests/fixtures/probes/phong-vertex.toml", 3),
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_shadercheck"))
            .args(["probe", "--cases", file, "--format", "json"])
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["rows"][0]["outputs"].as_object().unwrap().len(), outputs);
        assert!(v["adapter"]["name"].is_string());
    }
    // Light along the normal and the eye: Kd + Ks exactly (every value is exact in f32).
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args([
            "probe",
            "--cases",
            "tests/fixtures/probes/phong-fragment.toml",
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // JSON carries the shortest decimal that round-trips the f32.
    let c: Vec<f32> = v["rows"][0]["outputs"]["colorOut"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect();
    assert_eq!(c, [1.6f32, 1.8, 1.6, 2.0]);
}

#[test]
fn a_program_pipeline_is_compiled_once_per_device() {
    // A device of its own, so that other tests' pipelines do not count.
    let Ok(gpu) = Gpu::new(None) else {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "CI=true needs a Vulkan adapter"
        );
        return;
    };
    let p = render::prepare(Path::new("scenes/sphere-phong-directional.toml")).unwrap();
    let first = render::render(&gpu, &p).unwrap();
    let second = render::render(&gpu, &p).unwrap();
    assert_eq!(gpu.cached_pipelines(), 1);
    assert_eq!(first, second, "the same draw twice gives the same image");
}

/// A shader ported and translated on its own, with its reflection (the
/// stage's inputs and outputs as the probes feed them).
fn alone(
    name: &str,
    text: &str,
    stage: shadercheck::Stage,
) -> (
    shadercheck::translate::Translation,
    shadercheck::reflect::ShaderReflection,
) {
    use shadercheck::port::{self, PortOptions};
    let src = shadercheck::source::SourceFile::new(name, text);
    let p = port::port_standalone(&src, stage, PortOptions::default()).unwrap();
    let t = shadercheck::translate::translate(&p).unwrap();
    let r = shadercheck::reflect::reflect(&p, Some(&t.module));
    (t, r)
}

/// Case `i`'s vertex outputs (`out[output][case]`), each against the
/// components it should start with.
fn expect_outputs(out: &[Vec<Option<[f32; 4]>>], i: usize, names: &[&str], want: &[Vec<f32>]) {
    for (k, w) in want.iter().enumerate() {
        let got = out[k][i].unwrap();
        assert_eq!(&got[..w.len()], &w[..], "case {i}, output {}", names[k]);
    }
}

/// Matrix varyings, split into a varying a column by the port: on the GPU
/// the vertex stage writes each column (also when its `main` returns
/// early) and the fragment stage rebuilds the matrix from them.
#[test]
fn matrix_varyings_carry_their_columns_on_the_gpu() {
    use shadercheck::Stage;
    let Some(gpu) = gpu() else { return };
    let (vt, vr) = alone(
        "m.vert",
        "#version 330 core\nlayout(location = 0) in vec3 a;\nlayout(location = 1) in vec3 b;\n\
         out Block { mat3 m; } o;\nout mat2 k;\nvoid main() {\n    o.m = mat3(a, b, a + b);\n\
         \x20   k = mat2(a.xy, b.yz);\n    gl_Position = vec4(0.0, 0.0, 0.5, 1.0);\n\
         \x20   if (a.x > 0.5) return;\n    k[0] = vec2(7.0);\n}\n",
        Stage::Vertex,
    );
    let names: Vec<&str> = vr.outputs.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["o.m[0]", "o.m[1]", "o.m[2]", "k[0]", "k[1]"]);
    let mut rng = Rng(0x7b9_3a11_05e1_c0de);
    let cases: Vec<Case> = (0..64)
        .map(|_| {
            let v = |r: &mut Rng| vec![r.next() as f32, r.next() as f32, r.next() as f32];
            vec![v(&mut rng), v(&mut rng)]
        })
        .collect();
    let out =
        probe::probe_vertex(gpu, &vt.module, &vr.inputs, &vr.outputs, &[], &cases, None).unwrap();
    for (i, c) in cases.iter().enumerate() {
        let (a, b) = (&c[0], &c[1]);
        let sum: Vec<f32> = (0..3).map(|j| a[j] + b[j]).collect();
        // The early return skips the last statement, not the columns.
        let k0 = if a[0] > 0.5 {
            vec![a[0], a[1]]
        } else {
            vec![7.0, 7.0]
        };
        let want = [a.clone(), b.clone(), sum, k0, vec![b[1], b[2]]];
        expect_outputs(&out, i, &names, &want);
    }
    let (ft, fr) = alone(
        "m.frag",
        "#version 330 core\nin Block { mat3 m; } i;\nin mat2 k;\nout vec4 c;\n\
         void main() { c = vec4(i.m * vec3(1.0, 2.0, 4.0), k[1].y); }\n",
        Stage::Fragment,
    );
    // Each column's value at its location; the matrix times (1, 2, 4) is
    // exact in f32 for these small dyadic values.
    let col = |j: f32| vec![j, 2.0 * j, 0.5 * j];
    let cases: Vec<Case> = (1..=16)
        .map(|n| {
            let n = n as f32 / 8.0;
            fr.inputs
                .iter()
                .map(|v| match v.name.as_str() {
                    "i.m[0]" => col(n),
                    "i.m[1]" => col(2.0 * n),
                    "i.m[2]" => col(4.0 * n),
                    "k[0]" => vec![0.0, 1.0],
                    _ => vec![3.0, n],
                })
                .collect()
        })
        .collect();
    let got = probe::probe_fragment(gpu, &ft.module, &fr.inputs, &[], &cases, None).unwrap();
    for (i, g) in got.iter().enumerate() {
        let n = (i + 1) as f32 / 8.0;
        // m * (1, 2, 4) = col(n) + 2 col(2n) + 4 col(4n) = 21 col(n).
        assert_eq!(*g, [21.0 * n, 42.0 * n, 10.5 * n, n], "case {i}");
    }
}

/// Arrays as varyings (GLSL 1.x per-light vectors, `varying vec3
/// lightDir[2];`), split into a varying an element: written by the vertex
/// stage, rebuilt and indexed by a loop variable in the fragment stage.
#[test]
fn array_varyings_carry_their_elements_on_the_gpu() {
    use shadercheck::Stage;
    let Some(gpu) = gpu() else { return };
    let (vt, vr) = alone(
        "a.vert",
        "#version 120\nattribute vec3 p;\nvarying vec3 lightDir[2];\nvarying float w[3];\n\
         void main() {\n    lightDir[0] = p;\n    lightDir[1] = -p;\n\
         \x20   for (int i = 0; i < 3; i++) w[i] = float(i) * p.x;\n\
         \x20   gl_Position = vec4(0.0, 0.0, 0.5, 1.0);\n}\n",
        Stage::Vertex,
    );
    let names: Vec<&str> = vr.outputs.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(
        names,
        ["lightDir[0]", "lightDir[1]", "w[0]", "w[1]", "w[2]"]
    );
    let cases: Vec<Case> = (1..=8)
        .map(|n| vec![vec![n as f32 / 4.0, 0.5, -1.0]])
        .collect();
    let out =
        probe::probe_vertex(gpu, &vt.module, &vr.inputs, &vr.outputs, &[], &cases, None).unwrap();
    for (i, c) in cases.iter().enumerate() {
        let p = &c[0];
        let want: [Vec<f32>; 5] = [
            p.clone(),
            p.iter().map(|x| -x).collect(),
            vec![0.0],
            vec![p[0]],
            vec![2.0 * p[0]],
        ];
        expect_outputs(&out, i, &names, &want);
    }
    let (ft, fr) = alone(
        "a.frag",
        "#version 120\nvarying vec3 lightDir[2];\nvarying float w[3];\nvoid main() {\n\
         \x20   vec3 s = vec3(0.0);\n    for (int i = 0; i < 2; i++) s += lightDir[i];\n\
         \x20   gl_FragColor = vec4(s, w[2]);\n}\n",
        Stage::Fragment,
    );
    let cases: Vec<Case> = (1..=8)
        .map(|n| {
            let n = n as f32 / 8.0;
            fr.inputs
                .iter()
                .map(|v| match v.name.as_str() {
                    "lightDir[0]" => vec![n, 1.0, 0.25],
                    "lightDir[1]" => vec![n, 2.0, 0.5],
                    "w[2]" => vec![3.0 * n],
                    _ => vec![99.0],
                })
                .collect()
        })
        .collect();
    let got = probe::probe_fragment(gpu, &ft.module, &fr.inputs, &[], &cases, None).unwrap();
    for (i, g) in got.iter().enumerate() {
        let n = (i + 1) as f32 / 8.0;
        assert_eq!(*g, [2.0 * n, 3.0, 0.75, 3.0 * n], "case {i}");
    }
}

#[test]
fn every_mesh_attribute_and_the_camera_position_reach_the_shader() {
    let Some(gpu) = gpu() else { return };
    let p = render::prepare(Path::new("tests/fixtures/attributes/attributes.toml"))
        .unwrap_or_else(|d| panic!("{d:#?}"));
    let img = render::render(gpu, &p).unwrap();
    // The centre pixel's centre lies on the vertex facing the camera: the
    // GPU reads that vertex's values (interpolation weight 1).
    let mesh = &p.mesh;
    let v = (0..mesh.normals.len())
        .max_by(|&a, &b| mesh.normals[a].z.total_cmp(&mesh.normals[b].z))
        .unwrap();
    let at = |name: &str| shadercheck::scene::attributes::values(mesh, name).unwrap()[v];
    let want = [at("tangent")[0], at("color")[1], at("texcoord1")[0], 0.4];
    let got = img.at(128, 128);
    for c in 0..4 {
        // f32 storage and interpolation: a few ULP of values near 1.
        assert!(
            (f64::from(got[c]) - want[c]).abs() < 1e-5,
            "component {c}: {got:?} against {want:?}"
        );
    }
    // Not vacuous: the components differ from what the other names give.
    assert_ne!(at("texcoord1")[0], at("texcoord")[0]);
}

/// `isnan` and `isinf`, ported to tests of the float's bits, give GLSL's
/// answers on the device for NaN, both infinities, the largest finite
/// value, a denormal, zero and an ordinary value (made in the shader, as a
/// case table holds only finite numbers).
#[test]
fn isnan_and_isinf_classify_every_kind_of_float_on_the_gpu() {
    use shadercheck::Stage;
    let Some(gpu) = gpu() else { return };
    let (ft, fr) = alone(
        "classes.frag",
        "#version 330\nin vec2 ab;\nout vec4 c;\nvoid main() {\n\
         \x20   float x = ab.x / ab.y;\n\
         \x20   c = vec4(float(isnan(x)), float(isinf(x)), float(isnan(vec2(x, 1.0)).x),\n\
         \x20            float(isinf(vec3(1.0, x, 2.0)).y));\n}\n",
        Stage::Fragment,
    );
    // (a, b) and whether a / b is NaN, infinite.
    let kinds: [(f32, f32, bool, bool); 7] = [
        (0.0, 0.0, true, false),
        (1.0, 0.0, false, true),
        (-1.0, 0.0, false, true),
        (f32::MAX, 1.0, false, false),
        (1e-40, 1.0, false, false),
        (0.0, 1.0, false, false),
        (3.0, 4.0, false, false),
    ];
    let cases: Vec<Case> = kinds.iter().map(|(a, b, ..)| vec![vec![*a, *b]]).collect();
    let got = probe::probe_fragment(gpu, &ft.module, &fr.inputs, &[], &cases, None).unwrap();
    for (g, (a, b, nan, inf)) in got.iter().zip(kinds) {
        let want = [nan, inf, nan, inf].map(|x| if x { 1.0 } else { 0.0 });
        assert_eq!(*g, want, "{a} / {b}");
    }
}

/// The device's own error for the functions whose bounds are the widest
/// terms of every bound (`pow`, `acos`, `exp2`, `log2`, `inversesqrt`,
/// `normalize`, `length`), measured on a grid over their hard ranges (bases
/// near 0 and 1, large exponents, `acos` at +-1, `exp2` to +-100, `log2`
/// near 1 and of tiny and huge values, vectors from 1e-10 to 1e10 long):
/// each value the device gives lies within the bound the evaluation
/// derives from the device's `Profile`, and each function is judged on
/// every point. This is `shadercheck profile`'s measurement, printed as it
/// prints it: where a new device's profile starts from.
#[test]
fn the_device_s_function_errors_stay_within_its_profile() {
    let Some(gpu) = gpu() else { return };
    let r = shadercheck::calibrate::measure(gpu, None).unwrap();
    eprint!("{}", shadercheck::report::profile_text(&r));
    let names: Vec<&str> = r.functions.iter().map(|f| f.function).collect();
    assert_eq!(
        names,
        [
            "pow",
            "acos",
            "exp2",
            "log2",
            "inversesqrt",
            "normalize",
            "length"
        ]
    );
    for f in &r.functions {
        assert!(
            f.values >= 50,
            "{} judged on {} values",
            f.function,
            f.values
        );
        assert!(
            f.worst_ratio <= 1.0,
            "{} of {:?}: device {:e}, f64 {:e}, error over the bound {:e}",
            f.function,
            f.worst_input,
            f.device,
            f.exact,
            f.bound
        );
    }
    assert!(r.ok());
}

/// The measurement can fail: against a profile that claims lavapipe's
/// `pow` and `acos` are exact, both are past their bound, and the others,
/// whose bounds the profile does not set, are not.
#[test]
fn a_profile_tighter_than_the_device_is_found_wrong() {
    let Some(gpu) = gpu() else { return };
    let exact = shadercheck::interp::Profile {
        name: "exact",
        pow_rel_base: 0.0,
        pow_rel_per_exponent: 0.0,
        acos_abs: 0.0,
        window_snap: 0.0,
    };
    let r = shadercheck::calibrate::measure(gpu, Some(exact)).unwrap();
    assert!(!r.ok());
    let over: Vec<&str> = r
        .functions
        .iter()
        .filter(|f| f.worst_ratio > 1.0)
        .map(|f| f.function)
        .collect();
    assert_eq!(
        over,
        ["pow", "acos"],
        "{}",
        shadercheck::report::profile_text(&r)
    );
}
