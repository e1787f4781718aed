//! Metamorphic GPU tests in the spirit of GraphicsFuzz: semantics-preserving
//! rewrites of corpus shaders must pass `check` like the originals; a
//! rewrite that changes the meaning must fail it. Each rewrite is applied
//! to a copy of `glsl/` in a temporary folder, and the original's scene is
//! checked against that copy's manifest.

use crate::common;

use std::path::{Path, PathBuf};

use shadercheck::check::{self, Options, Verdict};

/// A copy of `glsl/` with `file` rewritten by `edits` (each must apply),
/// and `scene` pointed at the copy's manifest.
fn variant(file: &str, edits: &[(&str, &str)], scene: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let glsl = dir.path().join("glsl");
    common::copy_dir(Path::new("glsl"), &glsl);
    let path = glsl.join(file);
    let mut text = std::fs::read_to_string(&path).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{file} has no `{from}`");
        text = text.replacen(from, to, 1);
    }
    std::fs::write(&path, text).unwrap();
    // The scene's manifest in the copy: the one it names under `glsl/`
    // (the legacy corpus's), else the corpus's.
    let scene_text = std::fs::read_to_string(scene).unwrap();
    let named = scene_text
        .lines()
        .find_map(|l| l.strip_prefix("manifest = \"../glsl/"))
        .map(|m| m.trim_end_matches('"').to_string());
    let manifest = glsl.join(named.as_deref().unwrap_or("programs.toml"));
    let manifest_line = format!("manifest = {:?}", manifest.display().to_string());
    let text = match &named {
        Some(m) => scene_text.replace(&format!("manifest = \"../glsl/{m}\""), &manifest_line),
        None => format!("{manifest_line}\n{scene_text}"),
    };
    let out = dir.path().join("scene.toml");
    std::fs::write(&out, text).unwrap();
    (dir, out)
}

fn verdict(file: &str, edits: &[(&str, &str)], scene: &str) -> Option<(Verdict, u64)> {
    let gpu = common::gpu()?;
    let (_dir, scene) = variant(file, edits, scene);
    let o = Options {
        worst: 1,
        images: false,
        faults: Default::default(),
        program: None,
        oracle: shadercheck::check::Oracle::Reference,
    };
    let r = check::check_scene(gpu, &scene, &o).unwrap_or_else(|d| panic!("{d:#?}"));
    Some((r.verdict, r.pixels.mismatched))
}

/// The verdict and the device's value of every covered pixel, in the
/// per-pixel table's order.
fn drawn(file: &str, edits: &[(&str, &str)], scene: &str) -> Option<(Verdict, u64, Vec<f32>)> {
    let gpu = common::gpu()?;
    let (_dir, scene) = variant(file, edits, scene);
    let o = Options {
        worst: 1,
        images: true,
        faults: Default::default(),
        program: None,
        oracle: shadercheck::check::Oracle::Reference,
    };
    let r = check::check_scene(gpu, &scene, &o).unwrap_or_else(|d| panic!("{d:#?}"));
    let t = r
        .artifacts
        .and_then(|a| a.comparison)
        .and_then(|c| c.table)
        .expect("a per-pixel table");
    let s = shadercheck::compare::TABLE_STRIDE;
    let values = t.values.chunks(s).flat_map(|v| v[0..4].to_vec()).collect();
    Some((r.verdict, r.pixels.mismatched, values))
}

/// How many pixels two drawings of one scene differ at (any channel,
/// any bit).
fn changed(a: &[f32], b: &[f32]) -> usize {
    assert_eq!(a.len(), b.len(), "the same pixels are covered");
    a.chunks(4)
        .zip(b.chunks(4))
        .filter(|(x, y)| x.iter().zip(*y).any(|(p, q)| p.to_bits() != q.to_bits()))
        .count()
}

const PHONG: &str = "3.3-phong.frag";
const PHONG_SCENE: &str = "scenes/sphere-phong-directional.toml";
const GOURAUD: &str = "3.2-blinn-phong-gouraud-fixed.vert";
const GOURAUD_SCENE: &str = "scenes/sphere-blinn-phong-gouraud-fixed.toml";

/// A rewrite: its name, the file, its edits and the scene to check.
type Rewrite = (
    &'static str,
    &'static str,
    Vec<(&'static str, &'static str)>,
    &'static str,
);

/// The rewrites that keep the meaning.
fn preserving() -> Vec<Rewrite> {
    vec![
        (
            "operand swaps",
            PHONG,
            vec![
                ("max(dot(n,l), 0.0)", "max(0.0, dot(l,n))"),
                ("intensity * Material.diffuse + spec", "spec + Material.diffuse * intensity"),
            ],
            PHONG_SCENE,
        ),
        (
            "x * 1.0",
            PHONG,
            vec![("normalize(DataIn.normal)", "normalize(DataIn.normal * 1.0)")],
            PHONG_SCENE,
        ),
        (
            "+ 0.0",
            PHONG,
            vec![("float intSpec = max(dot(h,n), 0.0);", "float intSpec = max(dot(h,n), 0.0) + 0.0;")],
            PHONG_SCENE,
        ),
        (
            "if/else with the negated condition",
            PHONG,
            vec![
                ("if (intensity > 0.0) {", "if (!(intensity > 0.0)) {\n    } else {"),
            ],
            PHONG_SCENE,
        ),
        (
            "a redundant normalize",
            PHONG,
            vec![("vec3 l = normalize(DataIn.lightDir);", "vec3 l = normalize(normalize(DataIn.lightDir));")],
            PHONG_SCENE,
        ),
        (
            "a dead loop",
            GOURAUD,
            vec![(
                "    DataOut.color = max(",
                "    for (int i = 0; i < 0; i++) {\n        spec = vec4(1.0);\n    }\n    DataOut.color = max(",
            )],
            GOURAUD_SCENE,
        ),
        (
            "operand swap in the vertex stage",
            GOURAUD,
            vec![("float intensity = max(dot(n, l), 0.0);", "float intensity = max(dot(l, n), 0.0);")],
            GOURAUD_SCENE,
        ),
    ]
}

#[test]
fn semantics_preserving_rewrites_pass_check_like_the_original() {
    for (name, file, edits, scene) in preserving() {
        let Some((v, mismatched)) = verdict(file, &edits, scene) else {
            return;
        };
        assert_eq!(v, Verdict::Pass, "{name}: {mismatched} mismatched pixels");
    }
}

/// Rewrites that are equal in real arithmetic but round differently in
/// f32: the device draws other values, and each must still pass, since the
/// bound is of the lighting equations, not of one way to evaluate them.
/// The drawn image is compared bit for bit with the original's, so a
/// rewrite the compiler folds back into the original proves nothing and
/// fails here.
fn rounding() -> Vec<Rewrite> {
    vec![
        (
            "inversesqrt for normalize",
            PHONG,
            vec![(
                "vec3 n = normalize(DataIn.normal);",
                "vec3 n = DataIn.normal * inversesqrt(dot(DataIn.normal, DataIn.normal));",
            )],
            PHONG_SCENE,
        ),
        // (`v / sqrt(dot(v, v))` is how lavapipe evaluates `normalize`
        // itself: it draws the original bit for bit. The reciprocal taken
        // first rounds twice.)
        (
            "1 / sqrt for normalize",
            PHONG,
            vec![(
                "vec3 e = normalize(DataIn.eye);",
                "vec3 e = DataIn.eye * (1.0 / sqrt(dot(DataIn.eye, DataIn.eye)));",
            )],
            PHONG_SCENE,
        ),
        (
            "a dot product summed in reverse",
            PHONG,
            vec![(
                "float intensity = max(dot(n,l), 0.0);",
                "float intensity = max(n.z * l.z + n.y * l.y + n.x * l.x, 0.0);",
            )],
            PHONG_SCENE,
        ),
        (
            "distributivity: dot(l + e, n) as dot(l, n) + dot(e, n)",
            PHONG,
            vec![(
                "float intSpec = max(dot(h,n), 0.0);",
                "float intSpec = max((dot(l, n) + dot(e, n)) / length(l + e), 0.0);",
            )],
            PHONG_SCENE,
        ),
        // (`exp2(y * log2(x))` is lavapipe's own `pow`: see below.)
        (
            "pow as exp(log)",
            PHONG,
            vec![(
                "pow(intSpec,Material.shininess)",
                "exp(Material.shininess * log(intSpec))",
            )],
            PHONG_SCENE,
        ),
        // (Not the normal matrix's product: this scene's is the identity,
        // whose products and sums are exact in any order.)
        (
            "a dot product summed in reverse, in the vertex stage",
            GOURAUD,
            vec![(
                "float intSpec = max(dot(h,n), 0.0);",
                "float intSpec = max(h.z * n.z + h.y * n.y + h.x * n.x, 0.0);",
            )],
            GOURAUD_SCENE,
        ),
    ]
}

#[test]
fn rewrites_that_change_the_rounding_change_the_image_and_still_pass() {
    let mut originals = std::collections::BTreeMap::new();
    for (name, file, edits, scene) in rounding() {
        let Some((v, mismatched, after)) = drawn(file, &edits, scene) else {
            return;
        };
        let before = originals
            .entry(scene)
            .or_insert_with(|| drawn(file, &[], scene).unwrap().2);
        let n = changed(before, &after);
        eprintln!("{name}: {n} of {} pixels drawn otherwise", after.len() / 4);
        assert!(n > 0, "{name}: the device drew the original's image");
        assert_eq!(v, Verdict::Pass, "{name}: {mismatched} mismatched pixels");
    }
}

#[test]
fn a_rewrite_that_changes_the_meaning_fails_check() {
    for (name, file, edits, scene) in [
        (
            "a flipped sign",
            PHONG,
            vec![("max(dot(n,l), 0.0)", "max(dot(n,-l), 0.0)")],
            PHONG_SCENE,
        ),
        (
            "a flipped sign in the vertex stage",
            GOURAUD,
            vec![("vec3 eye = normalize(-pos);", "vec3 eye = normalize(pos);")],
            GOURAUD_SCENE,
        ),
    ] {
        let Some((v, mismatched)) = verdict(file, &edits, scene) else {
            return;
        };
        assert_eq!(v, Verdict::Fail, "{name}");
        assert!(mismatched > 100, "{name}: only {mismatched} pixels");
    }
}

/// The host normalises a light direction unless the scene says
/// `normalize = false`: only then is a shader that forgets to seen.
#[test]
fn a_shader_that_forgets_to_normalise_the_light_fails_where_the_scene_passes_it_as_written() {
    let forget = [(
        "vec3 l = normalize(vec3(Matrix.view * Light.dir));",
        "vec3 l = vec3(Matrix.view * Light.dir);",
    )];
    let file = "3-directional-diffuse.vert";
    let as_written = "tests/fixtures/bounds/directional-unnormalised.toml";
    let normalised = "scenes/sphere-directional-diffuse.toml";
    let Some((v, _)) = verdict(file, &[], as_written) else {
        return;
    };
    assert_eq!(v, Verdict::Pass, "the original, the direction as written");
    assert_eq!(verdict(file, &forget, normalised).unwrap().0, Verdict::Pass);
    let (v, mismatched) = verdict(file, &forget, as_written).unwrap();
    assert_eq!(v, Verdict::Fail);
    assert!(mismatched > 10_000, "{mismatched}");
}

const TEXTURED: &str = "variants/3.3-phong-textured.frag";
const NEAREST: &str = "scenes/sphere-phong-textured.toml";
const LINEAR: &str = "scenes/sphere-phong-textured-linear.toml";

/// Textured programs: the reference samples the texels the device does
/// (nearest exactly, linear within the filtering bound), so a shader that
/// samples elsewhere fails, by part of a texel or mirrored.
#[test]
fn a_textured_program_passes_and_a_shifted_or_swapped_lookup_fails() {
    for scene in [NEAREST, LINEAR] {
        let Some((v, mismatched)) = verdict(TEXTURED, &[], scene) else {
            return;
        };
        assert_eq!((v, mismatched), (Verdict::Pass, 0), "{scene}");
    }
    for (name, edit, scene) in [
        (
            "half a texel along u, nearest",
            "DataIn.texCoord + vec2(0.5 / 64.0, 0.0)",
            NEAREST,
        ),
        (
            "a quarter texel along u, linear",
            "DataIn.texCoord + vec2(0.25 / 64.0, 0.0)",
            LINEAR,
        ),
        // (Swapping u and v would keep this checkerboard: 8 squares on
        // each axis. Mirroring u moves every square by one.)
        (
            "u mirrored",
            "vec2(1.0 - DataIn.texCoord.x, DataIn.texCoord.y)",
            NEAREST,
        ),
    ] {
        let edits = [(
            "texture(texUnit, DataIn.texCoord)",
            &*format!("texture(texUnit, {edit})"),
        )];
        let Some((v, mismatched)) = verdict(TEXTURED, &edits, scene) else {
            return;
        };
        assert_eq!(v, Verdict::Fail, "{name}");
        assert!(mismatched > 50, "{name}: only {mismatched} pixels");
    }
}

/// The GL 2.1 reference bites: a wrong attenuation, a spot exponent
/// ignored, the second light dropped, each fails its legacy scene.
#[test]
fn a_wrong_term_of_the_gl_equation_fails_check() {
    const LIGHTING: &str = "legacy/gl21-lighting.glsl";
    for (name, edits, scene) in [
        (
            "linear instead of quadratic attenuation",
            vec![(
                "quadraticAttenuation * dist * dist",
                "quadraticAttenuation * dist",
            )],
            "scenes/legacy-gouraud-point.toml",
        ),
        (
            "the spot exponent ignored",
            vec![(
                "pow(max(sd, 0.0), gl_LightSource[i].spotExponent)",
                "max(sd, 0.0)",
            )],
            "scenes/legacy-phong-spot.toml",
        ),
        (
            "one light of two",
            vec![("i < LIGHTS", "i < 1")],
            "scenes/legacy-phong-two-lights.toml",
        ),
    ] {
        let Some((v, mismatched)) = verdict(LIGHTING, &edits, scene) else {
            return;
        };
        assert_eq!(v, Verdict::Fail, "{name}");
        assert!(mismatched > 100, "{name}: only {mismatched} pixels");
    }
}

/// The forms lavapipe evaluates `pow`, `normalize` and `inversesqrt` in
/// (docs/precision.md): written out, they draw the original bit for bit,
/// so that the rewrites above, which do not, are other roundings and not
/// the same code.
#[test]
fn lavapipe_s_own_pow_and_normalize_draw_the_original_bit_for_bit() {
    let Some(gpu) = common::gpu() else { return };
    if !gpu.adapter.name.contains("llvmpipe") {
        eprintln!("{}: not lavapipe, whose forms these are", gpu.adapter.name);
        return;
    }
    let original = drawn(PHONG, &[], PHONG_SCENE).unwrap().2;
    for (name, from, to) in [
        (
            "pow as exp2(y * log2(x))",
            "pow(intSpec,Material.shininess)",
            "exp2(Material.shininess * log2(intSpec))",
        ),
        (
            "normalize as v / sqrt(dot(v, v))",
            "vec3 e = normalize(DataIn.eye);",
            "vec3 e = DataIn.eye / sqrt(dot(DataIn.eye, DataIn.eye));",
        ),
    ] {
        let (v, _, after) = drawn(PHONG, &[(from, to)], PHONG_SCENE).unwrap();
        assert_eq!(changed(&original, &after), 0, "{name}");
        assert_eq!(v, Verdict::Pass, "{name}");
    }
    // And `inversesqrt` is `1 / sqrt`: the two draw alike, and unlike
    // the original (a multiply by the reciprocal rounds once more than
    // normalize's division).
    let of = |to: &str| {
        let e = [("vec3 e = normalize(DataIn.eye);", to)];
        drawn(PHONG, &e, PHONG_SCENE).unwrap().2
    };
    let rsq = of("vec3 e = DataIn.eye * inversesqrt(dot(DataIn.eye, DataIn.eye));");
    let rcp = of("vec3 e = DataIn.eye * (1.0 / sqrt(dot(DataIn.eye, DataIn.eye)));");
    assert_eq!(changed(&rsq, &rcp), 0);
    assert!(changed(&rsq, &original) > 0);
}

const PASSTHROUGH: &str = "3-color-passthrough.frag";

/// The Gouraud program's fragment stage reading the vertex stage's
/// `Materials` block, declared with `members` in that order, for a floor
/// that is a no-op where the two declarations agree (the vertex colour is
/// already at least the ambient colour).
fn reading_materials(members: &str) -> Vec<(&'static str, String)> {
    vec![
        (
            "in Data {",
            format!("layout (std140) uniform Materials {{\n{members}}} Material;\n\nin Data {{"),
        ),
        (
            "colorOut = vec4(DataIn.color);",
            "colorOut = max(DataIn.color, Material.ambient);".to_string(),
        ),
    ]
}

const IN_ORDER: &str =
    "    vec4 diffuse;\n    vec4 ambient;\n    vec4 specular;\n    float shininess;\n";
const SWAPPED: &str =
    "    vec4 ambient;\n    vec4 diffuse;\n    vec4 specular;\n    float shininess;\n";

/// A fault through the port: a copied fragment shader whose block has two
/// members swapped. `layout` names the block at the fragment shader's
/// declaration; `check` fails exactly where the swap shows: the fragment
/// stage floors with the diffuse colour (0.6, 0.8, 0.6, 1) for the
/// ambient one, so a pixel whose colour lies more than twice its bound
/// below it in a channel mismatches, and one at least half a bound above
/// it in every channel passes. The same edit with the members in order
/// passes both.
#[test]
fn a_block_with_members_swapped_in_one_stage_is_named_by_layout_and_fails_check() {
    for (members, broken) in [(IN_ORDER, false), (SWAPPED, true)] {
        let edits = reading_materials(members);
        let edits: Vec<(&str, &str)> = edits.iter().map(|(a, b)| (*a, b.as_str())).collect();
        let (dir, scene) = variant(PASSTHROUGH, &edits, GOURAUD_SCENE);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_shadercheck"))
            .args(["layout", "blinn-phong-gouraud-fixed"])
            .current_dir(dir.path().join("glsl"))
            .output()
            .unwrap();
        let out =
            String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
        let named = out.contains(
            "error[layout::stage-mismatch]: block `Materials` differs between the stages",
        ) && out.contains("3-color-passthrough.frag:3:1");
        assert_eq!(
            (o.status.code(), named),
            (Some(i32::from(broken)), broken),
            "{out}"
        );
        let Some(gpu) = common::gpu() else { return };
        let opts = Options {
            worst: 1,
            images: true,
            faults: Default::default(),
            program: None,
            oracle: shadercheck::check::Oracle::Reference,
        };
        let r = check::check_scene(gpu, &scene, &opts).unwrap_or_else(|d| panic!("{d:#?}"));
        if !broken {
            assert_eq!(r.verdict, Verdict::Pass, "the control: {:?}", r.pixels);
            continue;
        }
        assert_eq!(r.verdict, Verdict::Fail);
        let kd = [0.6, 0.8, 0.6, 1.0];
        let (must_fail, must_hold) = common::assert_fault_located(&r, |reference| {
            // Floored by Kd where it means Ka: raised by Kd - ref where
            // that is positive (the reference is already at least Ka).
            let below = [0, 1, 2, 3].map(|c| kd[c] - reference[c]);
            (below, below.map(|b| b.max(0.0)))
        });
        assert!(
            must_fail > 10_000 && must_hold > 100,
            "{must_fail} {must_hold}"
        );
        eprintln!("{must_fail} pixels must mismatch and do, {must_hold} must pass and do");
    }
}
