//! The porting pass, one rewrite at a time, on small shaders of our own, and
//! the regression for naga's I/O-block member scoping bug.

use crate::common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use shadercheck::port::{self, PortOptions, Ported};
use shadercheck::source::SourceFile;
use shadercheck::{translate, Stage};

fn port_file(path: &str, opts: PortOptions) -> Ported {
    // (Through the preprocessor, as every command reads a shader.)
    let src = shadercheck::preprocess::read(Path::new(path), &Default::default())
        .unwrap_or_else(|_| panic!("{path} preprocesses"));
    let stage = Stage::from_path(Path::new(path)).expect("stage");
    port::port_standalone(&src, stage, opts).unwrap_or_else(|d| panic!("{path}: {d:#?}"))
}

fn ported(path: &str) -> Ported {
    let p = port_file(path, PortOptions::default());
    translate::translate(&p)
        .unwrap_or_else(|d| panic!("{path} does not translate: {d:#?}\n{}", p.text));
    p
}

/// The ported text and the rewrite log, as a reviewer reads them.
fn explain(p: &Ported) -> String {
    let mut s = p.text.clone();
    s.push_str("\n----- rewrites -----\n");
    for r in &p.rewrites {
        match &r.file {
            Some(f) => s.push_str(&format!("{f}:{}: {}\n", r.line, r.what)),
            None => s.push_str(&format!("{}: {}\n", r.line, r.what)),
        }
    }
    s
}

#[test]
fn ported_fixtures_match_snapshots() {
    for f in [
        "gl120.vert",
        "gl120.frag",
        "gl150-loose.frag",
        "collide.vert",
        "anon-block.vert",
        "fragdata.frag",
        "bool-members.frag",
        "padded-arrays.frag",
        "two-row-matrices.frag",
        "samplers.frag",
        "samplers330.frag",
        "bool-arrays.frag",
        "struct-samplers.frag",
        "instanced.vert",
    ] {
        let p = ported(&format!("tests/fixtures/port/{f}"));
        snapshot!(common::snap_name("port", f), explain(&p));
    }
}

#[test]
fn glsl_120_attributes_varyings_and_frag_color() {
    let v = ported("tests/fixtures/port/gl120.vert");
    assert!(v.text.starts_with("#version 450"));
    assert!(v.text.contains("layout(location = 0) in vec4 position;"));
    assert!(v.text.contains("layout(location = 1) in vec3 normal;"));
    assert!(v.text.contains("layout(location = 0) out float shade;"));
    let f = ported("tests/fixtures/port/gl120.frag");
    assert!(f.text.contains("layout(location = 0) in float shade;"));
    assert!(f.text.contains("layout(location = 0) out vec4 fragColor;"));
    assert!(f.text.contains("fragColor = shade * tint;"));
    assert_eq!(f.outputs[0].name, "gl_FragColor");
}

#[test]
fn loose_uniforms_are_gathered_into_one_std140_block() {
    let p = ported("tests/fixtures/port/gl150-loose.frag");
    let b = &p.blocks[0];
    assert!(b.id.gathered);
    assert_eq!(b.id.name, "FragmentUniforms");
    let names: Vec<_> = b.members.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["diffuse", "ambient", "scale"]);
    // `uniform vec3 diffuse, ambient;` is one declaration with two members.
    assert_eq!(b.members[0].location.line, 2);
    assert_eq!(b.members[1].location.line, 2);
    assert_eq!(b.members[2].location.line, 3);
    assert!(p
        .text
        .contains("uniform FragmentUniforms { vec3 diffuse; vec3 ambient; float scale; };"));
}

#[test]
fn colliding_block_members_are_renamed_with_their_uses() {
    let p = ported("tests/fixtures/port/collide.vert");
    assert!(p.text.contains("mat3 Matrices_normal;"));
    assert!(p.text.contains("vec4 Extra_normal;"));
    assert!(p
        .text
        .contains("n = M.Matrices_normal * normal + E.Extra_normal.xyz;"));
    let m = &p.blocks[0].members[1];
    assert_eq!(
        (m.name.as_str(), m.internal.as_str()),
        ("normal", "Matrices_normal")
    );
}

#[test]
fn instance_less_io_block_keeps_member_names_and_qualifiers() {
    let p = ported("tests/fixtures/port/anon-block.vert");
    assert!(
        p.text.contains("layout(location = 0) flat out int id;"),
        "{}",
        p.text
    );
    assert!(p.text.contains("layout(location = 1) out vec2 uv;"));
}

#[test]
fn io_blocks_are_flattened_and_uses_rewritten() {
    let p = ported("glsl/3.3-phong.vert");
    assert!(p
        .text
        .contains("layout(location = 0) out vec3 Data_normal;"));
    assert!(p
        .text
        .contains("Data_normal = normalize(Matrix.Matrices_normal * normal);"));
    let keys: Vec<_> = p
        .outputs
        .iter()
        .map(|v| (v.key.as_str(), v.location))
        .collect();
    assert_eq!(
        keys,
        [("Data.normal", 0), ("Data.eye", 1), ("Data.lightDir", 2)]
    );
}

fn scan(path: &str) -> port::scan::Scanned {
    let src = SourceFile::read(Path::new(path)).unwrap();
    port::scan(&src, Stage::from_path(Path::new(path)).unwrap()).unwrap()
}

#[test]
fn program_locations_match_by_name_not_by_order() {
    // The fragment shader declares its inputs in another order than the
    // vertex shader writes them: locations must follow the names.
    let vs = scan("glsl/4-point-light.vert");
    let src = SourceFile::new(
        "reordered.frag",
        "#version 330\nin vec3 lightDirV;\nin vec3 \
        normalV;\nout vec4 c;\nvoid main() { c = vec4(normalV + lightDirV, 1.0); }\n",
    );
    let fs = port::scan(&src, Stage::Fragment).unwrap();
    let renames = BTreeMap::from([
        ("normalV".to_string(), "Data.normal".to_string()),
        ("lightDirV".to_string(), "Data.lightDir".to_string()),
    ]);
    let plan = port::plan_program(&vs, &fs, &renames);
    let p = port::port(&src, Stage::Fragment, &fs, &plan, PortOptions::default()).unwrap();
    assert!(
        p.text.contains("layout(location = 2) in vec3 lightDirV;"),
        "{}",
        p.text
    );
    assert!(p.text.contains("layout(location = 0) in vec3 normalV;"));
}

#[test]
fn program_bindings_are_shared_across_stages() {
    let vs = scan("glsl/3.3-phong.vert");
    let fs = scan("glsl/3.3-phong.frag");
    let plan = port::plan_program(&vs, &fs, &BTreeMap::new());
    let b: Vec<_> = plan
        .bindings
        .iter()
        .map(|(k, v)| (k.as_str(), *v))
        .collect();
    assert_eq!(b, [("Lights", 1), ("Materials", 2), ("Matrices", 0)]);
}

#[test]
fn every_generated_line_maps_back_into_the_original() {
    let p = ported("glsl/3.3-phong.frag");
    let orig_lines = p.source.text.lines().count();
    for (i, _) in p.text.match_indices('\n') {
        let o = p.map.to_original(i);
        assert!(o <= p.source.text.len());
        assert!(p.source.line_col(o).0 <= orig_lines + 1);
    }
    // The flattened block member comes from the member's own line.
    let at = p.text.find("in vec3 Data_eye").unwrap();
    assert_eq!(p.source.line_col(p.map.to_original(at)).0, 12);
}

/// The root global variable an expression reads, through loads and accesses.
fn root_global(
    f: &naga::Function,
    m: &naga::Module,
    mut e: naga::Handle<naga::Expression>,
) -> Option<String> {
    loop {
        match &f.expressions[e] {
            naga::Expression::Load { pointer } => e = *pointer,
            naga::Expression::AccessIndex { base, .. } | naga::Expression::Access { base, .. } => {
                e = *base
            }
            naga::Expression::GlobalVariable(g) => return m.global_variables[*g].name.clone(),
            _ => return None,
        }
    }
}

/// What the `normal` operand of `Matrix.normal * normal` reads in 3.3's vertex shader.
fn normal_operand(opts: PortOptions) -> String {
    let p = port_file("glsl/3.3-phong.vert", opts);
    let m = translate::parse(&p).expect("naga parses it either way");
    let f = m
        .functions
        .iter()
        .map(|(_, f)| f)
        .find(|f| f.name.as_deref() == Some("main"))
        .expect("main");
    let operand = f
        .expressions
        .iter()
        .find_map(|(_, e)| match e {
            naga::Expression::Binary {
                op: naga::BinaryOperator::Multiply,
                left,
                right,
            } => {
                let l = root_global(f, &m, *left)?;
                (l == "Matrix")
                    .then(|| root_global(f, &m, *right))
                    .flatten()
            }
            _ => None,
        })
        .expect("a Matrix * x product");
    operand
}

#[test]
fn naga_io_block_scoping_bug_is_avoided_by_flattening() {
    // Without flattening naga resolves the vertex input `normal` to the
    // member of the output block `DataOut`, silently.
    let broken = normal_operand(PortOptions {
        flatten_io_blocks: false,
        ..PortOptions::default()
    });
    assert_eq!(
        broken, "DataOut",
        "naga's bug is still there: reads {broken}"
    );
    let fixed = normal_operand(PortOptions::default());
    assert_eq!(fixed, "normal");
}

#[test]
fn vec3_fragment_output_is_widened_for_rgba_targets() {
    let p = ported("glsl/5-spotlight.frag");
    assert!(
        p.text
            .contains("layout(location = 0) out vec4 colorOut_rgba;"),
        "{}",
        p.text
    );
    assert!(p.text.contains("\nvec3 colorOut;"));
    assert!(p.text.contains("void main_ported()"));
    assert!(p.text.trim_end().ends_with(
        "void main() {\n    main_ported();\n    colorOut_rgba = vec4(colorOut, 1.0);\n}"
    ));
    let o = &p.outputs[0];
    assert_eq!(
        (
            o.name.as_str(),
            o.internal.as_str(),
            o.ty.to_string().as_str()
        ),
        ("colorOut", "colorOut_rgba", "vec4")
    );
    // A vec4 output is left alone.
    let q = ported("glsl/3.3-phong.frag");
    assert!(q.text.contains("layout(location = 0) out vec4 colorOut;"));
    assert!(!q.text.contains("main_ported"));
}

#[test]
fn a_binding_or_location_the_plan_did_not_assign_is_an_internal_error() {
    // An empty plan for a shader with a uniform block and varyings: the
    // port must not fall back to binding 0 / location 0 for everything.
    let src = SourceFile::read(Path::new("glsl/3.3-phong.vert")).unwrap();
    let scanned = port::scan(&src, Stage::Vertex).unwrap();
    let err = port::port(
        &src,
        Stage::Vertex,
        &scanned,
        &port::LinkPlan::default(),
        PortOptions::default(),
    )
    .unwrap_err();
    assert!(!err.is_empty());
    assert!(
        err.iter()
            .all(|d| d.code == shadercheck::diag::Code::PortInternal),
        "{err:#?}"
    );
    assert!(
        err.iter()
            .any(|d| d.message.contains("no binding to `Matrices`")),
        "{err:#?}"
    );
    assert!(
        err.iter()
            .any(|d| d.message.contains("no location to `Data.normal`")),
        "{err:#?}"
    );
}

/// Deep nesting and long expressions overflowed the stack (an abort) in
/// naga's recursive GLSL front end; the port now refuses them at a located
/// limit well before, and naga runs on a thread with a stack sized for it.
#[test]
fn nesting_and_expression_limits_hold_just_under_and_just_over() {
    use shadercheck::port::limits::{MAX_ELSE_IF, MAX_NESTING, MAX_OPERATORS};
    let shader = |body: String| format!("#version 450\nout vec4 c;\nvoid main() {{\n{body}\n}}\n");
    // main's body is one level: n - 1 more braces reach the limit.
    let braces = |n: usize| format!("{}c.x = 1.0;{}", "{".repeat(n - 1), "}".repeat(n - 1));
    let parens = |n: usize| format!("c = vec4{}1.0{};", "(".repeat(n - 1), ")".repeat(n - 1));
    let sum = |n: usize| format!("float x = 0.5;\nc = vec4({});", vec!["x"; n].join(" + "));
    let ifs = |n: usize| {
        let links: Vec<String> = (0..=n)
            .map(|k| format!("if (c.x > {k}.0) c = vec4(1.0);"))
            .collect();
        format!("c = vec4(0.0);\n{}", links.join(" else "))
    };
    type Case = (&'static str, Box<dyn Fn(usize) -> String>, usize);
    let cases: Vec<Case> = vec![
        ("braces", Box::new(braces), MAX_NESTING),
        ("parens", Box::new(parens), MAX_NESTING),
        ("sum", Box::new(sum), MAX_OPERATORS),
        ("else-if", Box::new(ifs), MAX_ELSE_IF),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (name, body, limit) in cases {
        for (n, over) in [(limit, false), (limit + 1, true)] {
            let path = dir.path().join(format!("{name}-{n}.frag"));
            std::fs::write(&path, shader(body(n))).unwrap();
            // In process, on an ordinary test thread: no overflow either way.
            let src = SourceFile::read(&path).unwrap();
            let scanned = port::scan(&src, Stage::Fragment);
            assert_eq!(scanned.is_err(), over, "{name} {n}");
            if let Err(d) = &scanned {
                assert_eq!(d[0].code, shadercheck::diag::Code::PortLimit);
                assert!(d[0].location.line >= 4, "{name}: {:?}", d[0].location);
            } else {
                // At the limit the shader is ported and translated whole.
                let p = port::port_standalone(&src, Stage::Fragment, PortOptions::default())
                    .unwrap_or_else(|d| panic!("{name} {n}: {d:?}"));
                let t = translate::translate(&p).unwrap_or_else(|d| panic!("{name} {n}: {d:?}"));
                assert!(t.wgsl.contains("fn main"), "{name} {n}");
            }
            // The command exits with a status, never a signal.
            let o = std::process::Command::new(env!("CARGO_BIN_EXE_shadercheck"))
                .arg("translate")
                .arg(&path)
                .output()
                .unwrap();
            assert!(o.status.code().is_some(), "{name} {n}: killed by a signal");
            if over {
                assert!(
                    String::from_utf8_lossy(&o.stdout).contains("port::limit"),
                    "{name} {n}"
                );
            }
        }
    }
}

/// A member declared twice, or an output declared twice, translated before
/// (a 304-byte block; two outputs, location 0 never written): each is an
/// error at the second declaration, pointing at the first.
#[test]
fn redefinitions_are_errors_at_the_second_declaration() {
    let vert = std::fs::read_to_string("glsl/3-directional-diffuse.vert").unwrap();
    let twice_member = vert.replacen(
        "    vec4 specular;\n",
        "    vec4 specular;\n    vec4 specular;\n",
        1,
    );
    let frag = std::fs::read_to_string("glsl/3-color-passthrough.frag").unwrap();
    let twice_out = frag.replacen(
        "out vec4 colorOut;\n",
        "out vec4 colorOut;\nout vec4 colorOut;\n",
        1,
    );
    for (name, text, stage, what, line) in [
        (
            "member.vert",
            twice_member,
            Stage::Vertex,
            "member of `Materials` `specular`",
            14,
        ),
        (
            "out.frag",
            twice_out,
            Stage::Fragment,
            "variable `colorOut`",
            8,
        ),
    ] {
        let src = SourceFile::new(name, text);
        let err = port::port_standalone(&src, stage, PortOptions::default()).unwrap_err();
        let d = err
            .iter()
            .find(|d| d.code == shadercheck::diag::Code::PortRedefinition)
            .unwrap_or_else(|| panic!("{name}: {err:#?}"));
        assert_eq!(d.message, format!("{what} is declared twice"));
        assert_eq!(d.location.line, line, "{name}");
        assert_eq!(d.related[0].location.line, line - 1, "{name}");
    }
}

/// The port's errors for a shader text (a fragment or vertex file), as
/// (code, line) pairs.
fn port_errors(text: &str, stage: Stage) -> Vec<(String, usize, String)> {
    let name = match stage {
        Stage::Vertex => "t.vert",
        Stage::Fragment => "t.frag",
    };
    let src = SourceFile::new(name, text.to_string());
    match port::port_standalone(&src, stage, PortOptions::default()) {
        Ok(_) => Vec::new(),
        Err(d) => d
            .iter()
            .map(|d| (d.code.to_string(), d.location.line, d.message.clone()))
            .collect(),
    }
}

const LIGHTS: &str = "#version 330\nlayout(std140) uniform Lights { vec4 dir; vec4 pos; } Light;\n";

/// naga binds an undeclared name to a member of an instance-named block
/// (its scoping bug); the port resolves names by GLSL's rules first.
#[test]
fn an_undeclared_name_is_an_error_even_when_a_block_member_has_it() {
    let e = port_errors(
        &format!("{LIGHTS}out vec4 c;\nvoid main() {{\n    c = dir;\n}}\n"),
        Stage::Fragment,
    );
    assert_eq!(e.len(), 1, "{e:?}");
    assert_eq!((e[0].0.as_str(), e[0].1), ("port::undeclared", 5), "{e:?}");
    // Its own initializer: `pos` is not in scope yet (GLSL 4.60 4.2.2).
    let e = port_errors(
        &format!(
            "{LIGHTS}out vec4 c;\nvoid main() {{\n    vec4 pos = 2.0 * pos;\n    c = pos;\n}}\n"
        ),
        Stage::Fragment,
    );
    assert_eq!(e.len(), 1, "{e:?}");
    assert_eq!((e[0].0.as_str(), e[0].1), ("port::undeclared", 5), "{e:?}");
    // Used before its declaration, and out of its block's scope.
    let e = port_errors(
        "#version 330\nout vec4 c;\nvoid main() {\n    c = vec4(x);\n    float x = 1.0;\n    { float y = 2.0; }\n    c += vec4(y);\n}\n",
        Stage::Fragment,
    );
    let lines: Vec<usize> = e.iter().map(|e| e.1).collect();
    assert_eq!(lines, vec![4, 7], "{e:?}");
    // Parameters, loop variables, struct fields and built-ins resolve.
    let ok = port_errors(
        "#version 330\nstruct S { float a; };\nuniform float k;\nout vec4 c;\nfloat f(float t) { return t * k; }\nvoid main() {\n    S s = S(1.0);\n    for (int i = 0; i < 3; i++) { c += vec4(f(s.a) + float(i)); }\n    c += gl_FragCoord;\n}\n",
        Stage::Fragment,
    );
    assert!(ok.is_empty(), "{ok:?}");
}

#[test]
fn a_variable_declared_twice_in_one_scope_is_an_error() {
    let e = port_errors(
        "#version 330\nin vec3 normal;\nvec3 normal;\nvoid main() { gl_Position = vec4(normal, 1.0); }\n",
        Stage::Vertex,
    );
    assert!(
        e.iter().any(|e| e.0 == "port::redefinition" && e.1 == 3),
        "{e:?}"
    );
    let e = port_errors(
        "#version 330\nout vec4 c;\nvoid main() {\n    float a = 1.0;\n    float a = 2.0;\n    c = vec4(a);\n}\n",
        Stage::Fragment,
    );
    assert!(
        e.iter().any(|e| e.0 == "port::redefinition" && e.1 == 5),
        "{e:?}"
    );
    // Shadowing in an inner scope is allowed.
    let ok = port_errors(
        "#version 330\nout vec4 c;\nvoid main() {\n    float a = 1.0;\n    { float a = 2.0; c = vec4(a); }\n}\n",
        Stage::Fragment,
    );
    assert!(ok.is_empty(), "{ok:?}");
}

/// Features newer than the declared version (or GLSL 1.10 without one)
/// are errors, as glslang reports them; so are two storage qualifiers.
#[test]
fn features_newer_than_the_version_are_errors_at_their_line() {
    let block =
        "in Data {\n    vec4 color;\n} DataIn;\nout vec4 c;\nvoid main() { c = DataIn.color; }\n";
    let e = port_errors(block, Stage::Fragment);
    assert!(
        e.iter()
            .any(|e| e.0 == "port::version" && e.1 == 1 && e.2.contains("GLSL 1.10")),
        "{e:?}"
    );
    let e = port_errors(&format!("#version 140\n{block}"), Stage::Fragment);
    assert!(
        e.iter()
            .any(|e| e.0 == "port::version" && e.2.contains("#version 150")),
        "{e:?}"
    );
    assert!(port_errors(&format!("#version 150\n{block}"), Stage::Fragment).is_empty());
    let e = port_errors(
        "#version 120\nlayout(location = 0) in vec4 p;\nvoid main() { gl_Position = p; }\n",
        Stage::Vertex,
    );
    assert!(
        e.iter().any(|e| e.0 == "port::version" && e.1 == 2),
        "{e:?}"
    );
    let e = port_errors(
        "#version 330\nuniform\nout Data { vec4 color; } D;\nvoid main() { D.color = vec4(1.0); gl_Position = vec4(0.0); }\n",
        Stage::Vertex,
    );
    assert!(
        e.iter()
            .any(|e| e.2.contains("too many storage qualifiers")),
        "{e:?}"
    );
}

/// GLSL 1.10 and GLSL ES convert no type implicitly; naga (GLSL 4.50)
/// converts int to float silently. Each int where a float is needed is an
/// error at its line; what is valid in 1.10 stays valid.
#[test]
fn an_int_where_a_float_is_needed_is_an_error_before_glsl_120() {
    let lines = |text: &str| -> Vec<usize> {
        port_errors(text, Stage::Fragment)
            .iter()
            .filter(|e| e.0 == "port::version")
            .map(|e| e.1)
            .collect()
    };
    let bad =
        "struct L { float k; };\nuniform L l;\nuniform float u;\nfloat f(float a) { return a; }\n\
               float g() { return 1; }\nvoid main() {\n    float a = f(2);\n    a *= 3;\n    \
               a = u > 0.0 ? a : 0;\n    a = l.k + 1;\n    a = clamp(a, 0, 1.0);\n    \
               gl_FragColor = vec4(a) * 2;\n}\n";
    assert_eq!(lines(bad), [5, 7, 8, 9, 10, 11, 12]);
    assert_eq!(
        lines(&format!("#version 100\nprecision mediump float;\n{bad}")).len(),
        7
    );
    // GLSL 1.20 converts int to float.
    assert!(lines(&format!("#version 120\n{bad}")).is_empty());
    let good = "uniform float u[4];\nvoid main() {\n    int n = 2;\n    float s = 0.0;\n    \
                for (int i = 0; i < 4; i++) { s += u[i] * float(n - i); }\n    \
                bool b = n == 2 && s > 1.0;\n    vec4 c = vec4(1, 0, 0, 1) * (b ? 1.0 : 0.5);\n    \
                gl_FragColor = c + vec4(mat2(1)[n - 2], vec2(-s));\n}\n";
    assert!(
        lines(good).is_empty(),
        "{:?}",
        port_errors(good, Stage::Fragment)
    );
}

/// What glslang refuses and Mesa lets through, refused by the port at its
/// line: a struct member declared twice, a `u` literal before GLSL 1.30,
/// and a location beyond what WebGPU gives every device.
#[test]
fn duplicate_struct_members_early_uint_literals_and_far_locations_are_errors() {
    let one = |text: &str, stage: Stage| -> Vec<(String, usize)> {
        port_errors(text, stage)
            .into_iter()
            .map(|e| (e.0, e.1))
            .collect()
    };
    assert_eq!(
        one("#version 330\nstruct S {\n    float a;\n    float a;\n};\nuniform S s;\nout vec4 c;\nvoid main() { c = vec4(s.a); }\n", Stage::Fragment),
        [("port::redefinition".to_string(), 4)]
    );
    assert_eq!(
        one(
            "#version 120\nvoid main() {\n    gl_Position = vec4(float(3u));\n}\n",
            Stage::Vertex
        ),
        [("port::version".to_string(), 3)]
    );
    assert!(one(
        "#version 130\nvoid main() { gl_Position = vec4(float(3u)); }\n",
        Stage::Vertex
    )
    .is_empty());
    for (text, stage, ok) in [
        (
            "#version 330\nlayout(location = 8) out vec4 c;\nvoid main() { c = vec4(1.0); }\n",
            Stage::Fragment,
            false,
        ),
        (
            "#version 330\nlayout(location = 7) out vec4 c;\nvoid main() { c = vec4(1.0); }\n",
            Stage::Fragment,
            true,
        ),
        (
            "#version 330\nlayout(location = 16) in vec4 p;\nvoid main() { gl_Position = p; }\n",
            Stage::Vertex,
            false,
        ),
        (
            "#version 330\nlayout(location = 15) in vec4 p;\nvoid main() { gl_Position = p; }\n",
            Stage::Vertex,
            true,
        ),
    ] {
        let e = one(text, stage);
        assert_eq!(e.is_empty(), ok, "{text}: {e:?}");
        if !ok {
            assert_eq!(e, [("port::syntax".to_string(), 2)], "{text}");
        }
    }
}

/// naga reports these without a place; the port names the declarations.
#[test]
fn a_shared_location_and_a_missing_main_are_errors_at_lines() {
    let e = port_errors(
        "#version 330\nlayout(location = 0) out vec4 a;\nlayout(location = 0) out vec4 b;\nvoid main() { a = vec4(1.0); b = vec4(0.0); }\n",
        Stage::Fragment,
    );
    assert_eq!(e.len(), 1, "{e:?}");
    assert_eq!(
        (e[0].0.as_str(), e[0].1),
        ("interface::location", 3),
        "{e:?}"
    );
    let e = port_errors(
        "#version 330\nout vec4 a;\nvoid notmain() { a = vec4(1.0); }\n",
        Stage::Fragment,
    );
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(e[0].2.contains("no `void main()`"), "{e:?}");
}

/// A padded array used whole (passed on, assigned) cannot be rewritten
/// element by element: an error at the use.
#[test]
fn a_padded_array_used_whole_is_an_error_at_the_use() {
    let e = port_errors(
        "#version 330\nlayout(std140) uniform W { float w[2]; } B;\nout vec4 c;\nfloat sum(float a[2]) { return a[0] + a[1]; }\nvoid main() {\n    c = vec4(sum(B.w));\n}\n",
        Stage::Fragment,
    );
    assert_eq!(e.len(), 1, "{e:?}");
    assert_eq!(e[0].1, 6, "{e:?}");
    assert!(e[0].2.contains("whole array"), "{e:?}");
}

#[test]
fn combined_samplers_split_into_textures_and_samplers_with_their_own_bindings() {
    let p = ported("tests/fixtures/port/samplers.frag");
    let t: Vec<_> = p
        .textures
        .iter()
        .map(|t| {
            (
                t.name.as_str(),
                t.ty.as_str(),
                t.texture_binding,
                t.sampler_binding,
                t.shadow,
            )
        })
        .collect();
    assert_eq!(
        t,
        [
            ("diffuseMap", "texture2D", 0, 1, false),
            ("environment", "textureCube", 2, 3, false),
            ("shadowMap", "texture2D", 4, 5, true),
            ("layers[0]", "texture2D", 6, 7, false),
            ("layers[1]", "texture2D", 8, 9, false),
        ]
    );
    assert!(p
        .text
        .contains("texture(sampler2D(diffuseMap, diffuseMap_sampler), uv)"));
    assert!(p
        .text
        .contains("texture(samplerCube(environment, environment_sampler), reflected)"));
    // shadow2DProj's vec4 result, rebuilt from the core function's float.
    assert!(p.text.contains(
        "vec4(vec3(textureProj(sampler2DShadow(shadowMap, shadowMap_sampler), shadowCoord)), 1.0).r"
    ));
    assert!(p
        .text
        .contains("texture(sampler2D(layers_0, layers_0_sampler), uv * 4.0)"));
    // The IR holds what the port declared (a depth texture for the shadow map).
    let r = shadercheck::reflect::reflect(&p, Some(&translate::translate(&p).unwrap().module));
    assert!(r.textures.iter().all(|t| t.agrees()), "{:#?}", r.textures);
    assert_eq!(
        r.textures[2].ir_texture.as_deref(),
        Some("texture_depth_2d")
    );
}

#[test]
fn an_array_texture_layer_is_rounded_as_glsl_does_not_truncated_as_naga_does() {
    let p = ported("tests/fixtures/port/samplers330.frag");
    assert!(p.text.contains(
        "texture(sampler2DArray(atlas, atlas_sampler), shadercheck_layer3z(vec3(uv, 1.0)))"
    ));
    assert!(p
        .text
        .contains("vec3 shadercheck_layer3z(vec3 p) { p.z = floor(p.z + 0.5); return p; }"));
    let wgsl = translate::translate(&p).unwrap().wgsl;
    assert!(wgsl.contains("floor("), "{wgsl}");
}

#[test]
fn sampler_uses_the_port_cannot_split_are_errors_at_their_lines() {
    let cases = [
        (
            "uniform isampler2D ids;\nin vec2 uv;\nout vec4 c;\nvoid main() { c = vec4(texture(ids, uv)); }\n",
            "integer texture `ids`",
            4,
        ),
        (
            "uniform sampler2D t[2];\nuniform int k;\nin vec2 uv;\nout vec4 c;\nvoid main() { c = texture(t[k], uv); }\n",
            "indexed by other than a constant",
            5,
        ),
        (
            "uniform sampler2D t[2];\nin vec2 uv;\nout vec4 c;\nvoid main() { c = texture(t[2], uv); }\n",
            "indexed by other than a constant in range",
            4,
        ),
        (
            "uniform sampler2D t;\nin vec2 uv;\nout vec4 c;\nvec4 f(sampler2D s) { return texture(s, uv); }\nvoid main() { c = f(t); }\n",
            "takes a combined sampler",
            4,
        ),
    ];
    for (body, message, line) in cases {
        let src = SourceFile::new("t.frag", format!("#version 330\n{body}"));
        let d =
            port::port_standalone(&src, Stage::Fragment, PortOptions::default()).expect_err(body);
        assert!(
            d.iter()
                .any(|d| d.message.contains(message) && d.location.line == line + 1),
            "{body}: {d:#?}"
        );
    }
}

/// A legacy shader (preprocessed: it includes the GL 2.1 equation), ported.
fn ported_legacy(path: &str) -> Ported {
    let src = shadercheck::preprocess::read(Path::new(path), &Default::default())
        .unwrap_or_else(|_| panic!("{path} preprocesses"));
    let stage = Stage::from_path(Path::new(path)).expect("stage");
    let p = port::port_standalone(&src, stage, PortOptions::default())
        .unwrap_or_else(|d| panic!("{path}: {d:#?}"));
    translate::translate(&p).unwrap_or_else(|d| panic!("{path}: {d:#?}\n{}", p.text));
    p
}

#[test]
fn fixed_function_state_becomes_blocks_inputs_and_varyings() {
    let p = ported_legacy("glsl/legacy/gouraud-two-lights.vert");
    snapshot!("port__legacy-gouraud-two-lights_vert", explain(&p));
    let blocks: Vec<(&str, Vec<&str>)> = p
        .blocks
        .iter()
        .map(|b| {
            (
                b.id.name.as_str(),
                b.members.iter().map(|m| m.name.as_str()).collect(),
            )
        })
        .collect();
    assert!(blocks.contains(&(
        "FixedFunction",
        vec![
            "modelViewMatrix",
            "modelViewProjectionMatrix",
            "normalMatrix"
        ]
    )));
    assert!(blocks.contains(&("FrontMaterial", vec!["diffuse", "shininess"])));
    let light = p
        .blocks
        .iter()
        .find(|b| b.id.name == "LightSource")
        .unwrap();
    // Every light of GL's eight, a scalar field as std140 stores `float[8]`.
    assert_eq!(light.members[2].ty.to_string(), "float[8]");
    assert!(p.text.contains("vec4 spotExponent[8];"));
    assert!(p.text.contains("lightSource.spotExponent[i].x"));
    let inputs: Vec<&str> = p.inputs.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(inputs, ["gl_Normal", "gl_Vertex"]);
    assert_eq!(p.outputs[0].key, "gl_FrontColor");
    assert!(p
        .text
        .contains("gl_Position = (fixedFunction.modelViewProjectionMatrix * Vertex);"));
    // The fragment stage reads gl_Color as the same varying.
    let f = ported_legacy("glsl/legacy/color.frag");
    assert_eq!(f.inputs[0].key, "gl_FrontColor");
    assert_eq!(f.inputs[0].name, "gl_Color");
}

#[test]
fn fixed_function_state_the_port_does_not_rewrite_is_an_error_at_its_line() {
    for (body, message) in [
        (
            "gl_Position = gl_TextureMatrix[0] * gl_Vertex;",
            "`gl_TextureMatrix` is fixed-function",
        ),
        (
            "gl_Position = gl_Vertex; float f = gl_Fog.density;",
            "`gl_Fog` is fixed-function",
        ),
        (
            "gl_Position = gl_LightSource[0].nothing;",
            "has no member `nothing`",
        ),
        (
            "int k = 1; gl_TexCoord[k] = gl_Vertex; gl_Position = gl_Vertex;",
            "indexed by other than a constant",
        ),
    ] {
        let src = SourceFile::new(
            "t.vert",
            format!("#version 120\nvoid main() {{\n    {body}\n}}\n"),
        );
        let d = port::port_standalone(&src, Stage::Vertex, PortOptions::default()).expect_err(body);
        assert!(
            d.iter()
                .any(|d| d.message.contains(message) && d.location.line == 3),
            "{body}: {d:#?}"
        );
    }
}

#[test]
fn boolean_arrays_are_uvec4_elements_read_back_as_booleans() {
    let p = ported("tests/fixtures/port/bool-arrays.frag");
    assert!(p.text.contains("uvec4 on[3];"), "{}", p.text);
    assert!(p.text.contains("uvec4 pairs[2];"));
    assert!(p.text.contains("(S.on[0].x != 0u) && !(S.on[2].x != 0u)"));
    assert!(p.text.contains("any(notEqual(S.pairs[1].xy, uvec2(0u)))"));
    assert!(p.text.contains("(mask[1].x != 0u)"));
}

#[test]
fn struct_samplers_newer_keywords_and_uniform_initializers() {
    let p = ported("tests/fixtures/port/struct-samplers.frag");
    let names: Vec<&str> = p.textures.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["material.albedo", "material.gloss"]);
    assert!(p
        .text
        .contains("texture(sampler2D(material_albedo, material_albedo_sampler), uv)"));
    // The struct keeps its other members; a block holds it.
    assert!(p.text.contains("float shininess;"));
    assert!(!p.text.contains("sampler2D albedo;"));
    // `sample` is a keyword since GLSL 4.00: renamed.
    assert!(p.text.contains("vec3 sample_ ="));
    // The initializer is the uniform's value until the application writes one.
    let block = &p.blocks[0];
    let w = block.members.iter().find(|m| m.name == "weights").unwrap();
    // (f32 literals, as the GPU holds them.)
    let f = |x: f32| f64::from(x);
    assert_eq!(w.default, Some(vec![f(0.5), f(0.3), f(0.2)]));
    // naga places the structs where std140 does (padding before `material`).
    let r = shadercheck::reflect::reflect(&p, Some(&translate::translate(&p).unwrap().module));
    let offsets: Vec<(&str, u32)> = r.blocks[0]
        .members
        .iter()
        .map(|m| (m.name.as_str(), m.naga.unwrap().offset))
        .collect();
    assert_eq!(
        offsets,
        [
            ("eyePos", 0),
            ("material", 16),
            ("light", 32),
            ("weights", 64)
        ]
    );
    // Without a source, the packer writes the initializer.
    let src = SourceFile::new(
        "w.frag",
        "#version 330\nuniform float w[2] = float[](0.25, 0.75);\nout vec4 c;\n\
         void main() { c = vec4(w[0] + w[1]); }\n",
    );
    let p = port::port_standalone(&src, Stage::Fragment, PortOptions::default()).unwrap();
    let r = shadercheck::reflect::reflect(&p, Some(&translate::translate(&p).unwrap().module));
    let bytes = shadercheck::pack::pack_block(&r.blocks[0], &Default::default(), None).unwrap();
    let at = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    assert_eq!((at(0), at(16)), (0.25, 0.75));
}

#[test]
fn matrix_inputs_instance_index_and_point_size() {
    let p = ported("tests/fixtures/port/instanced.vert");
    assert!(p
        .text
        .contains("layout(location = 3) in vec4 instanceModel_column0;"));
    assert!(p
        .text
        .contains("layout(location = 6) in vec4 instanceModel_column3;"));
    assert!(p.text.contains(
        "instanceModel = mat4(instanceModel_column0, instanceModel_column1, instanceModel_column2, instanceModel_column3);"
    ));
    assert!(p.text.contains("offsets[gl_InstanceIndex]"));
    assert!(!p.text.contains("gl_PointSize ="));
    assert!(p
        .warnings
        .iter()
        .any(|w| w.message.contains("gl_PointSize")));
}

/// The locations of a translated entry point's varyings by name: the
/// vertex stage's outputs or the fragment stage's inputs.
fn varying_locations(p: &Ported) -> BTreeMap<String, (u32, String)> {
    let m = translate::translate(p).unwrap().module;
    let ep = &m.entry_points[0];
    let loc = |b: &Option<naga::Binding>| match b {
        Some(naga::Binding::Location { location, .. }) => Some(*location),
        _ => None,
    };
    let ty = |t: naga::Handle<naga::Type>| format!("{:?}", m.types[t].inner);
    let mut out = BTreeMap::new();
    if ep.stage == naga::ShaderStage::Vertex {
        let r = ep.function.result.as_ref().unwrap();
        if let naga::TypeInner::Struct { members, .. } = &m.types[r.ty].inner {
            for mem in members {
                if let Some(l) = loc(&mem.binding) {
                    out.insert(mem.name.clone().unwrap(), (l, ty(mem.ty)));
                }
            }
        }
    } else {
        for a in &ep.function.arguments {
            if let Some(l) = loc(&a.binding) {
                out.insert(a.name.clone().unwrap(), (l, ty(a.ty)));
            }
        }
    }
    out
}

#[test]
fn matrix_varyings_pass_a_column_a_location() {
    let (vp, fp) = (
        "tests/fixtures/port/matrix-varyings.vert",
        "tests/fixtures/port/matrix-varyings.frag",
    );
    let (vs, fs) = (scan(vp), scan(fp));
    let plan = port::plan_program(&vs, &fs, &BTreeMap::new());
    let stage = |path: &str, s: &port::scan::Scanned, st| {
        let src = SourceFile::read(Path::new(path)).unwrap();
        port::port(&src, st, s, &plan, PortOptions::default()).unwrap()
    };
    let v = stage(vp, &vs, Stage::Vertex);
    let f = stage(fp, &fs, Stage::Fragment);
    // The vertex stage writes the columns after the user's `main` (which
    // may return early); the fragment stage rebuilds the matrix first.
    assert!(
        v.text.contains("VS_OUT_TBN_column2 = VS_OUT_TBN[2];"),
        "{}",
        v.text
    );
    assert!(f.text.contains(
        "VS_OUT_TBN = mat3(VS_OUT_TBN_column0, VS_OUT_TBN_column1, VS_OUT_TBN_column2);"
    ));
    let (out, inp) = (varying_locations(&v), varying_locations(&f));
    // Matched by name, each column a location of its own, in both stages
    // (the fragment stage declares them in another order).
    let trim = |m: BTreeMap<String, (u32, String)>| -> BTreeMap<String, (u32, String)> {
        m.into_iter()
            .map(|(k, v)| (k.trim_end_matches('_').to_string(), v))
            .collect()
    };
    let (out, inp) = (trim(out), trim(inp));
    assert_eq!(out, inp);
    let locs: BTreeSet<u32> = out.values().map(|(l, _)| *l).collect();
    assert_eq!(locs.len(), 6, "{out:?}");
    for c in 0..3 {
        assert!(
            out[&format!("VS_OUT_TBN_column{c}")].1.contains("Tri"),
            "{out:?}"
        );
    }
    for c in 0..2 {
        assert!(
            out[&format!("twoByTwo_column{c}")].1.contains("Bi"),
            "{out:?}"
        );
    }
    let log = v
        .rewrites
        .iter()
        .map(|r| r.what.clone())
        .collect::<Vec<_>>();
    assert!(log
        .iter()
        .any(|w| w.contains("`out mat3 vs_out.TBN`: one `vec3` varying a column")));
}

#[test]
fn struct_bools_held_by_uniforms_become_uints() {
    let p = ported("tests/fixtures/port/struct-bools.frag");
    assert!(p.text.contains("    uint on;"), "{}", p.text);
    assert!(p.text.contains("    uvec2 axes;"));
    assert!(p.text.contains("if ((lamp.on != 0u)) c += lamp.color;"));
    assert!(p
        .text
        .contains("if ((lamps[i].on != 0u) && notEqual(lamps[i].axes, uvec2(0u)).y)"));
    // The block follows the struct it needs, not the first uniform.
    let block = p.text.find("uniform FragmentUniforms").unwrap();
    assert!(p.text.find("struct Lamp").unwrap() < block);
    // naga places the members where std140 does (bool and uint: 4 bytes
    // each; `Lamp` is 32 bytes: color 0, on 12, axes 16, rounded to 16).
    let m = translate::translate(&p).unwrap().module;
    let r = shadercheck::reflect::reflect(&p, Some(&m));
    let offsets: Vec<(&str, u32)> = r.blocks[0]
        .members
        .iter()
        .map(|m| (m.name.as_str(), m.naga.unwrap().offset))
        .collect();
    assert_eq!(offsets, [("tint", 0), ("lamp", 16), ("lamps", 48)]);
}

#[test]
fn struct_bools_refused_where_the_struct_serves_otherwise() {
    let src = SourceFile::new(
        "local.frag",
        "#version 330\nstruct S { bool on; };\nuniform S s;\nout vec4 c;\n\
         void main() { S t = s; c = vec4(t.on ? 1.0 : 0.0); }\n",
    );
    let e = port::port_standalone(&src, Stage::Fragment, PortOptions::default()).unwrap_err();
    let d = e
        .iter()
        .find(|d| d.message.contains("holds a `bool`"))
        .unwrap();
    assert_eq!(d.location.line, 5, "{d:?}");
    // A read before the struct the gathered block needs cannot see it.
    let src = SourceFile::new(
        "early.frag",
        "#version 330\nuniform float k;\nfloat f() { return k; }\nstruct S { float x; };\n\
         uniform S s;\nout vec4 c;\nvoid main() { c = vec4(f() + s.x); }\n",
    );
    let e = port::port_standalone(&src, Stage::Fragment, PortOptions::default()).unwrap_err();
    let d = e
        .iter()
        .find(|d| d.message.contains("is read before"))
        .unwrap();
    assert_eq!(d.location.line, 3, "{d:?}");
}

#[test]
fn unsplittable_varyings_are_refused_at_their_line() {
    let src = SourceFile::new(
        "v.vert",
        "#version 330 core\nlayout(location = 0) in vec3 a;\nout mat3 m[2];\n\
         out Block { vec3 n; mat2 k[2]; } o;\nvoid main() { gl_Position = vec4(a, 1.0); }\n",
    );
    let e = port::port_standalone(&src, Stage::Vertex, PortOptions::default()).unwrap_err();
    let lines: Vec<(usize, &str)> = e
        .iter()
        .map(|d| (d.location.line, d.message.as_str()))
        .collect();
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert_eq!(lines[0].0, 3);
    assert!(lines[0]
        .1
        .contains("varying `m` of type `mat3[2]` cannot be ported"));
    assert_eq!(lines[1].0, 4);
    assert!(lines[1].1.contains("varying `o.k` of type `mat2[2]`"));
}

/// Ports and translates a shader given as text.
fn ported_text(name: &str, text: &str) -> Ported {
    let src = SourceFile::new(name, text.to_string());
    let stage = Stage::from_path(Path::new(name)).expect("stage");
    let p = port::port_standalone(&src, stage, PortOptions::default())
        .unwrap_or_else(|d| panic!("{name}: {d:#?}"));
    translate::translate(&p).unwrap_or_else(|d| panic!("{name}: {d:#?}\n{}", p.text));
    p
}

#[test]
fn a_built_in_inside_another_rewritten_built_in_is_rewritten_in_place() {
    // A light's member indexed by another light's member.
    let p = ported_text(
        "nested.vert",
        "#version 120\nvoid main() {\n    gl_Position = ftransform();\n    gl_FrontColor = \
         gl_LightSource[int(gl_LightSource[0].diffuse.x)].diffuse * gl_FrontMaterial.diffuse;\n}\n",
    );
    let line = p.text.lines().find(|l| l.contains("FrontColor =")).unwrap();
    assert!(
        line.contains("lightSource.diffuse[int(lightSource.diffuse[0].x)]"),
        "{line}"
    );
    assert!(!line.contains("gl_"), "{line}");
}

#[test]
fn a_built_in_inside_a_dropped_statement_goes_with_it() {
    let p = ported_text(
        "point.vert",
        "#version 120\nvoid main() {\n    gl_Position = ftransform();\n    gl_PointSize = 10.0 * \
         gl_Color.x;\n}\n",
    );
    let line = p.text.lines().find(|l| l.contains("gl_PointSize")).unwrap();
    assert!(!line.contains("Color.x"), "{line}");
    assert_eq!(p.warnings.len(), 1, "{:#?}", p.warnings);
}

/// Ports and translates `body` (after `#version`) as a shader of `stage`;
/// whether it translated, and the first error's line.
fn outcome(name: &str, text: &str) -> (bool, Option<usize>) {
    let src = SourceFile::new(name, text.to_string());
    let stage = Stage::from_path(Path::new(name)).expect("stage");
    match port::port_standalone(&src, stage, PortOptions::default()) {
        Err(d) => (false, d.first().map(|d| d.location.line)),
        Ok(p) => match translate::translate(&p) {
            Ok(_) => (true, None),
            Err(d) => (false, d.first().map(|d| d.location.line)),
        },
    }
}

#[test]
fn what_glslang_refuses_in_calls_and_initializers_does_not_translate() {
    // Each case: (shader, glslang's verdict). Written for shadercheck; the
    // refused line is line 3 in each.
    let frag = |decl: &str, expr: &str| {
        format!("#version 330\nout vec4 c;\n{decl}\nvoid main() {{ c = {expr}; }}\n")
    };
    let cases = [
        (frag("", "vec4(0.0)"), true),
        (
            frag("vec3 v = vec3(0.0, 0.0, 0.0, 1.0);", "vec4(v, 1.0)"),
            false,
        ),
        (frag("vec4 v = vec4(vec3(1.0), 1.0, 2.0);", "v"), false),
        (
            frag("vec4 v = vec4(vec3(vec2(0.0), 1.0, 2.0), 1.0);", "v"),
            false,
        ),
        (
            frag(
                "mat2 m = mat2(1.0, 2.0, 3.0, 4.0, 5.0);",
                "vec4(m[0], m[1])",
            ),
            false,
        ),
        (frag("vec4 v = vec4(vec2(1.0), 2.0, 3.0);", "v"), true),
        (frag("vec4 v = vec4(1.0, vec4(2.0));", "v"), true),
        (frag("uniform float x = vec3(1.0);", "vec4(x)"), false),
        (frag("uniform vec3 w = vec4(1.0);", "vec4(w, 1.0)"), false),
        (frag("uniform ivec2 i = vec2(1.0);", "vec4(i, 0, 1)"), false),
        (
            frag("uniform float y[2] = float[](1.0, 2.0, 3.0);", "vec4(y[0])"),
            false,
        ),
        (
            frag("uniform vec2 u = ivec2(1);", "vec4(u, 0.0, 1.0)"),
            true,
        ),
        (frag("uniform float z = 1;", "vec4(z)"), true),
    ];
    for (text, ok) in &cases {
        let (translated, line) = outcome("t.frag", text);
        assert_eq!(translated, *ok, "{text}");
        if !ok {
            assert_eq!(line, Some(3), "{text}");
        }
    }
    let (translated, line) = outcome(
        "t.vert",
        "#version 120\nvoid main() {\n    gl_Position = ftransform(1.0);\n}\n",
    );
    assert_eq!((translated, line), (false, Some(3)));
    if common::require_tool("glslangValidator") {
        let dir = tempfile::tempdir().unwrap();
        for (text, ok) in &cases {
            let f = dir.path().join("t.frag");
            std::fs::write(&f, text).unwrap();
            let accepted = std::process::Command::new("glslangValidator")
                .arg(&f)
                .output()
                .unwrap()
                .status
                .success();
            assert_eq!(accepted, *ok, "glslang differs on: {text}");
        }
    }
}

#[test]
fn a_deep_expression_translates_to_wgsl_that_naga_reads_back() {
    // A sum of 250 terms nests 250 deep as written: the WGSL binds steps
    // with `let`, so naga's WGSL front end (200 levels) reads it back.
    let terms: Vec<String> = (0..250).map(|i| format!("v.x * {i}.0")).collect();
    let text = format!(
        "#version 330\nin vec4 v;\nout vec4 c;\nvoid main() {{ c = vec4({}); }}\n",
        terms.join(" + ")
    );
    let src = SourceFile::new("sum.frag", text);
    let p = port::port_standalone(&src, Stage::Fragment, PortOptions::default()).unwrap();
    let t = translate::translate(&p).unwrap_or_else(|d| panic!("{d:#?}"));
    let nesting = |l: &str| {
        let mut d: usize = 0;
        let mut most = 0;
        for c in l.chars() {
            match c {
                '(' => d += 1,
                ')' => d = d.saturating_sub(1),
                _ => {}
            }
            most = most.max(d);
        }
        most
    };
    let deepest = t.wgsl.lines().map(nesting).max().unwrap();
    assert!(deepest <= translate::MAX_EXPRESSION_DEPTH + 2, "{deepest}");
    assert!(t.wgsl.contains("let _step"), "{}", t.wgsl);
}

#[test]
fn isnan_and_isinf_translate_and_a_wgsl_writer_error_names_the_line() {
    let text =
        "#version 330\nin vec3 v;\nout vec4 c;\nvoid main() {\n    c = vec4(vec3(isnan(v)), \
                float(isinf(v.x)));\n}\n";
    let p = ported_text("class.frag", text);
    assert!(p.text.contains("floatBitsToUint"), "{}", p.text);
    // The IR naga's writer refuses, as the port would pass it without the
    // rewrite: the helper's name put back (padded, so every offset of the
    // source map still holds).
    let mut raw = p.clone();
    let helper = "shadercheck_isnan(";
    let padded = format!("{}isnan(", " ".repeat(helper.len() - "isnan(".len()));
    raw.text = raw
        .text
        .replacen(&format!("vec3({helper}"), &format!("vec3({padded}"), 1);
    let e = translate::translate(&raw).unwrap_err();
    assert_eq!(e[0].code, shadercheck::diag::Code::NagaWgslOut, "{e:#?}");
    assert_eq!(e[0].location.line, 5, "{e:#?}");
}

/// Ports and translates a shader written to a file as given (bytes), read
/// as the CLI reads it: the errors' codes, lines and messages.
fn translate_bytes(name: &str, bytes: &[u8]) -> Result<String, Vec<(String, usize, String)>> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    let stage = Stage::from_path(&path).unwrap();
    let flat = |d: Vec<shadercheck::diag::Diagnostic>| {
        d.iter()
            .map(|d| (d.code.to_string(), d.location.line, d.message.clone()))
            .collect::<Vec<_>>()
    };
    let src = shadercheck::preprocess::read(&path, &Default::default()).map_err(|e| match e {
        shadercheck::preprocess::ReadError::Io(d) => flat(vec![d]),
        shadercheck::preprocess::ReadError::Shader(_, d) => flat(d),
    })?;
    let p = port::port_standalone(&src, stage, PortOptions::default()).map_err(flat)?;
    let t = shadercheck::translate::translate(&p).map_err(flat)?;
    Ok(t.wgsl)
}

/// What used to reach the user as naga's words, or as no message at all,
/// now either translates (GL's limits, all eight texture coordinate sets,
/// a lone CR ending lines, Latin-1 in a comment) or is an error in GLSL's
/// words at its line.
#[test]
fn built_in_limits_line_endings_and_mixed_outputs_are_said_in_glsl_terms() {
    let wgsl = translate_bytes(
        "l.frag",
        b"#version 120\nvoid main() {\n    vec4 c = vec4(0.0);\n    for (int i = 0; i < gl_MaxLights; i++) c += gl_LightSource[i].diffuse;\n    gl_FragColor = c;\n}\n",
    )
    .unwrap();
    assert!(wgsl.contains("< 8i"), "{wgsl}");
    translate_bytes(
        "t.vert",
        b"#version 120\nvoid main() { gl_TexCoord[0] = gl_MultiTexCoord7; gl_Position = ftransform(); }\n",
    )
    .unwrap();
    translate_bytes(
        "cr.frag",
        b"#version 330 core\r// a comment\rout vec4 c;\rvoid main() { c = vec4(1.0); }\r",
    )
    .unwrap();
    translate_bytes(
        "latin.frag",
        b"#version 330 core\n// Andr\xe9, 1998\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n",
    )
    .unwrap();
    for (name, text, code, line, words) in [
        (
            "l8.frag",
            &b"#version 120\nvoid main() {\n    gl_FragColor = gl_LightSource[8].diffuse;\n}\n"[..],
            "port::syntax",
            3,
            "`gl_LightSource[8]` is outside `gl_LightSource`, which has 8 elements",
        ),
        (
            "p.frag",
            b"#version 120\nvoid main() {\n    gl_LightSourceParameters p = gl_LightSource[0];\n    gl_FragColor = p.diffuse;\n}\n",
            "port::unsupported",
            3,
            "built-in struct type `gl_LightSourceParameters`",
        ),
        (
            "mix.frag",
            b"#version 330 core\nout vec4 c;\nvoid main() {\n    c = vec4(1.0);\n    gl_FragColor = vec4(0.0);\n}\n",
            "port::syntax",
            5,
            "`gl_FragColor` is written beside the declared output `c`",
        ),
        (
            "clip.frag",
            b"#version 120\nvoid main() { gl_FragColor = vec4(float(gl_MaxClipPlanes)); }\n",
            "port::unsupported",
            2,
            "`gl_MaxClipPlanes` is an implementation limit",
        ),
        (
            "latin2.frag",
            b"#version 330 core\nout vec4 c;\nvoid main() { float caf\xe9 = 1.0; c = vec4(1.0); }\n",
            "input::io",
            0,
            "latin2.frag:3:24: cannot read",
        ),
    ] {
        let e = translate_bytes(name, text).unwrap_err();
        assert!(
            e.iter().any(|(c, l, m)| c == code && (line == 0 || *l == line) && m.contains(words)),
            "{name}: {e:#?}"
        );
        assert!(e.iter().all(|(_, _, m)| !m.contains("[9]")), "{name}: {e:#?}");
    }
}

/// Arrays past what WebGPU gives a stage are refused by the port at their
/// declaration, before naga's front end (which revisits every global at
/// each declaration: minutes for 200,000 split textures).
#[test]
fn sampler_and_stage_arrays_past_webgpu_s_limits_are_errors_at_their_declaration() {
    for (text, stage, words) in [
        (
            "#version 330\nuniform sampler2D s[100000];\nout vec4 c;\nvoid main() { c = texture(s[2], vec2(0.5)); }\n",
            Stage::Fragment,
            "100000 sampled textures",
        ),
        (
            "#version 330\nuniform sampler2D a[8];\nuniform sampler2D b[9];\nout vec4 c;\nvoid main() { c = texture(a[0], vec2(0.5)) + texture(b[0], vec2(0.5)); }\n",
            Stage::Fragment,
            "17 sampled textures",
        ),
        (
            "#version 330\nin vec3 p;\nout vec3 v[100000];\nvoid main() { v[0] = p; gl_Position = vec4(p, 1.0); }\n",
            Stage::Vertex,
            "100000 inter-stage locations",
        ),
        (
            "#version 330\nlayout(location = 0) out vec4 c[9];\nvoid main() { c[0] = vec4(1.0); }\n",
            Stage::Fragment,
            "9 colour targets",
        ),
    ] {
        let e = port_errors(text, stage);
        let line = text.lines().position(|l| l.contains("[100000]") || l.contains("b[9]") || l.contains("c[9]")).unwrap() + 1;
        assert!(
            e.iter().any(|(c, l, m)| c == "port::limit" && *l == line && m.contains(words)),
            "{text}: {e:?}"
        );
    }
    assert!(port_errors(
        "#version 330\nuniform sampler2D s[16];\nout vec4 c;\nvoid main() { c = texture(s[15], vec2(0.5)); }\n",
        Stage::Fragment
    )
    .is_empty());
}
