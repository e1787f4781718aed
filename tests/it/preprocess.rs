//! The preprocessor: macros, conditionals, `#include`, `#line`, expanded
//! line for line before the port, with every diagnostic at the line the
//! user wrote, inside a macro's expansion and inside an included file too.

use std::path::{Path, PathBuf};
use std::process::Command;

use shadercheck::diag::{self, Diagnostic};
use shadercheck::jobs::{self, Status};
use shadercheck::port::PortOptions;
use shadercheck::preprocess::{self, Options};
use shadercheck::source::SourceFile;

const DIR: &str = "tests/fixtures/preprocess";

fn options() -> Options {
    Options {
        include: vec![PathBuf::from(DIR).join("include")],
        defines: Vec::new(),
    }
}

fn expand(text: &str) -> Result<SourceFile, Vec<Diagnostic>> {
    preprocess::preprocess(&SourceFile::new("t.frag", text), &Options::default())
}

fn expanded(text: &str) -> String {
    expand(text)
        .unwrap_or_else(|d| panic!("{d:#?}"))
        .text
        .lines()
        .map(str::trim_end)
        .collect::<Vec<_>>()
        .join("\n")
}

fn translate(path: &str, opts: Options) -> jobs::ShaderOutcome {
    let job = &jobs::collect(&[PathBuf::from(path)]).expect("job")[0];
    jobs::translate_job(
        job,
        PortOptions {
            preprocess: opts,
            ..PortOptions::default()
        },
    )
}

fn rendered(out: &jobs::ShaderOutcome) -> String {
    let src: Vec<&SourceFile> = out.source.iter().collect();
    diag::render(&out.diagnostics, &src)
}

#[test]
fn a_shader_of_macros_and_includes_translates_line_for_line() {
    let path = format!("{DIR}/macros.frag");
    let out = translate(&path, options());
    assert_eq!(out.status, Status::Translated, "{}", rendered(&out));
    let original = std::fs::read_to_string(&path).unwrap();
    let src = out.source.as_ref().unwrap();
    // One line of the expansion per line written.
    assert_eq!(src.text.lines().count(), original.lines().count());
    let mut continued = false;
    for (o, e) in original.lines().zip(src.text.lines()) {
        let directive = continued || o.trim_start().starts_with('#');
        continued = o.ends_with('\\');
        // (A line a conditional excludes is empty.)
        if !directive
            && !e.is_empty()
            && !["SATURATE", "MIX3", "SHININESS"]
                .iter()
                .any(|m| o.contains(m))
        {
            assert_eq!(o, e, "an unexpanded line is kept byte for byte");
        }
    }
    let ported = out.ported.as_ref().unwrap();
    snapshot!("preprocess__macros.frag", ported.text.clone());
    // The included helpers are in the module, once (the include guard).
    let wgsl = &out.translation.as_ref().unwrap().wgsl;
    assert_eq!(wgsl.matches("fn lambert(").count(), 1, "{wgsl}");
    assert!(wgsl.contains("32f"), "SHININESS expanded: {wgsl}");
}

#[test]
fn a_naga_error_inside_a_macro_expansion_is_at_the_call_with_the_definition() {
    let out = translate(&format!("{DIR}/expansion-error.frag"), Options::default());
    assert_eq!(out.status, Status::Failed);
    let d = &out.diagnostics[0];
    assert_eq!(d.location.line, 8, "{d:#?}");
    assert!(d.location.file.ends_with("expansion-error.frag"));
    assert!(
        d.related
            .iter()
            .any(|r| r.message.contains("macro `SHADE`") && r.location.line == 3),
        "{d:#?}"
    );
    snapshot!("preprocess__expansion-error", rendered(&out));
}

#[test]
fn an_error_in_an_included_file_is_at_its_own_line() {
    let out = translate(&format!("{DIR}/included-error.frag"), Options::default());
    assert_eq!(out.status, Status::Failed);
    let d = &out.diagnostics[0];
    assert!(d.location.file.ends_with("broken.glsl"), "{d:#?}");
    assert_eq!((d.location.line, d.location.column), (3, 16));
    let text = rendered(&out);
    assert!(text.contains("return x * missing;"), "{text}");
}

#[test]
fn rescanning_argument_expansion_and_self_reference_follow_c() {
    let e = expanded(
        "#define f(x) x + 1\n#define g f\n#define X X * 2\n#define P(a, b) a ## b\n\
         int a = g(2);\nint b = X;\nint P(na, me) = f(f(3));\n",
    );
    let lines: Vec<&str> = e.lines().collect();
    assert_eq!(lines.len(), 7);
    assert_eq!(lines[4], "int a = 2 + 1;");
    assert_eq!(lines[5], "int b = X * 2;");
    assert_eq!(lines[6], "int name = 3 + 1 + 1;");
}

#[test]
fn a_call_over_several_lines_keeps_the_lines_after_it() {
    let e = expanded("#define ADD(a, b) (a + b)\nfloat x = ADD(1.0,\n  2.0);\nfloat y;\n");
    assert_eq!(e, "\nfloat x = (1.0 + 2.0);\n\nfloat y;");
}

#[test]
fn conditionals_nest_and_skip_what_they_exclude() {
    let e = expanded(
        "#define A 2\n#if A == 1\nbad1\n#elif A == 2\n#ifdef B\nbad2\n#else\ngood\n#endif\n\
         #else\nbad3\n#endif\n#if !defined A || (A << 1) != 4\nbad4\n#endif\n",
    );
    assert_eq!(e.split_whitespace().collect::<Vec<_>>(), ["good"]);
    assert_eq!(e.matches('\n').count(), 14);
}

#[test]
fn line_renumbers_line_macro_but_diagnostics_stay_physical() {
    let e = expanded("int a = __LINE__;\n#line 100\nint b = __LINE__;\n");
    assert_eq!(e, "int a = 1;\n\nint b = 100;");
}

#[test]
fn defines_from_the_command_line() {
    let src = SourceFile::new("t.frag", "float k = LEVEL * SCALE;\n");
    let opts = Options {
        defines: vec![
            Options::define("LEVEL=3").unwrap(),
            Options::define("SCALE").unwrap(),
        ],
        ..Options::default()
    };
    assert_eq!(
        preprocess::preprocess(&src, &opts).unwrap().text,
        "float k = 3 * 1;\n"
    );
    assert!(Options::define("2x=1").is_err());
}

/// Each directive that cannot be expanded is an error at its own line.
#[test]
fn what_cannot_be_expanded_is_an_error_at_its_line() {
    let cases: &[(&str, &str, usize)] = &[
        ("#if FOO\n#endif\n", "`FOO` is not a macro", 1),
        ("\n#if 1\nint a;\n", "has no `#endif`", 2),
        ("#endif\n", "`#endif` without `#if`", 1),
        ("#if 1\n#else\n#else\n#endif\n", "`#else` after `#else`", 3),
        ("\n\n#error needs X\n", "#error needs X", 3),
        ("#define A 1\n#define A 2\n", "redefined differently", 2),
        (
            "#define F(a, b) a\nint x = F(1);\n",
            "takes 2 argument(s), but 1",
            2,
        ),
        ("#define F(a) a\nint x = F(1;\n", "no closing `)`", 2),
        ("#define GL_FOO 1\n", "reserved", 1),
        (
            "#include \"nowhere.glsl\"\n",
            "cannot find `nowhere.glsl`",
            1,
        ),
        ("#include nowhere\n", "needs a \"file\" or <file>", 1),
        ("#line x\n", "needs a line number", 1),
        ("#frobnicate\n", "unknown preprocessor directive", 1),
        ("#if 1 / 0\n#endif\n", "division by zero", 1),
    ];
    for (text, message, line) in cases {
        let d = expand(text).expect_err(text);
        assert!(
            d.iter()
                .any(|d| d.message.contains(message) && d.location.line == *line),
            "{text:?}: {d:#?}"
        );
    }
}

#[test]
fn an_include_cycle_ends_with_an_error() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("a.glsl"), "#include \"b.glsl\"\n").unwrap();
    std::fs::write(dir.path().join("b.glsl"), "#include \"a.glsl\"\n").unwrap();
    let main = dir.path().join("main.frag");
    std::fs::write(&main, "#version 330\n#include \"a.glsl\"\nvoid main() {}\n").unwrap();
    let src = SourceFile::read(&main).unwrap();
    let d = preprocess::preprocess(&src, &Options::default()).unwrap_err();
    assert!(
        d.iter().any(|d| d.message.contains("nested more than")),
        "{d:#?}"
    );
}

#[test]
fn a_shader_without_directives_is_not_touched() {
    let src = SourceFile::read(Path::new("glsl/3.3-phong.frag")).unwrap();
    let out = preprocess::preprocess(&src, &Options::default()).unwrap();
    assert!(out.origin.is_none());
    assert_eq!(out.text, src.text);
}

#[test]
fn the_cli_takes_include_folders_and_defines_and_a_missing_include_is_bad_input() {
    let bin = env!("CARGO_BIN_EXE_shadercheck");
    let ok = Command::new(bin)
        .args(["translate", &format!("{DIR}/macros.frag"), "-I"])
        .arg(format!("{DIR}/include"))
        .output()
        .unwrap();
    assert_eq!(
        ok.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&ok.stdout)
    );
    let missing = Command::new(bin)
        .args(["translate", &format!("{DIR}/macros.frag")])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&missing.stdout);
    assert_eq!(missing.status.code(), Some(2), "{text}");
    assert!(text.contains("lighting.glsl:4:1"), "{text}");
    assert!(
        text.contains("cannot find `shared/constants.glsl`"),
        "{text}"
    );
    let bad = Command::new(bin)
        .args(["translate", &format!("{DIR}/macros.frag"), "-D", "1x"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
}

/// Whatever the text, the preprocessor returns (text or located errors):
/// the fixture cut, spliced and sprinkled with directive characters.
#[test]
fn mutated_directives_never_panic() {
    let base = std::fs::read_to_string(format!("{DIR}/macros.frag")).unwrap();
    let pieces = [
        "#",
        "##",
        "(",
        ")",
        ",",
        "\\\n",
        "\n",
        "#define ",
        "#if ",
        "#endif\n",
        "#else\n",
        "defined",
        "__LINE__",
        "SATURATE(",
        "MIX3(",
        "/*",
        "*/",
        "//",
        "\"",
        "<",
        ">",
        "#include ",
        "#line ",
        "0x",
        "9999999999999999999",
        "é",
    ];
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = |n: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n as u64) as usize
    };
    let opts = options();
    for _ in 0..3000 {
        let mut text = base.clone();
        for _ in 0..1 + next(4) {
            let mut at = next(text.len() + 1);
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            match next(3) {
                0 => text.insert_str(at, pieces[next(pieces.len())]),
                1 => {
                    let mut end = (at + next(40)).min(text.len());
                    while !text.is_char_boundary(end) {
                        end -= 1;
                    }
                    text.replace_range(at..end, "");
                }
                _ => {
                    let copy: String = text[at..].chars().take(next(30)).collect();
                    text.insert_str(at, &copy);
                }
            }
        }
        let src = SourceFile::new(format!("{DIR}/m.frag"), text);
        match preprocess::preprocess(&src, &opts) {
            Ok(out) => {
                // Line for line: one line out per line in (includes inline).
                assert_eq!(
                    out.text.matches('\n').count(),
                    src.text.matches('\n').count()
                );
            }
            Err(d) => assert!(d.iter().all(|d| d.location.line > 0), "{d:#?}"),
        }
    }
}

/// The diagnostics of expanding `text` (it must fail), with the codes.
fn refused(text: &str) -> Vec<Diagnostic> {
    expand(text).expect_err("expansion must be refused")
}

#[test]
fn every_kind_of_runaway_expansion_stops_at_a_named_limit() {
    use shadercheck::diag::Code;
    // Each doubling macro doubles the expansion.
    let mut laughs = String::from("#version 330\n#define A0 x\n");
    for i in 1..40 {
        laughs.push_str(&format!("#define A{i} A{} A{}\n", i - 1, i - 1));
    }
    laughs.push_str("float f = A39;\n");
    let calls = format!(
        "#version 330\n#define F(x) x\nfloat f = {}1{};\n",
        "F(".repeat(4000),
        ")".repeat(4000)
    );
    let ifs = format!(
        "#version 330\n{}void main() {{}}\n",
        "#if 1\n".repeat(20000)
    );
    let parens = format!(
        "#version 330\n#if {}1{}\n#endif\n",
        "(".repeat(9000),
        ")".repeat(9000)
    );
    for (what, text) in [
        ("expansion", laughs),
        ("calls", calls),
        ("conditionals", ifs),
        ("parentheses", parens),
    ] {
        let start = std::time::Instant::now();
        let d = refused(&text);
        let limits: Vec<&Diagnostic> = d
            .iter()
            .filter(|d| d.message.contains("the limit"))
            .collect();
        assert_eq!(limits.len(), 1, "{what}: one error names its limit: {d:#?}");
        assert!(
            limits[0].location.line >= 2,
            "{what}: located: {:?}",
            limits[0].location
        );
        assert!(
            d.len() <= 3,
            "{what}: the limit stops the rest: {} errors",
            d.len()
        );
        assert!(
            [Code::PreprocessLimit, Code::Preprocess].contains(&limits[0].code),
            "{what}"
        );
        // (Not a timed assertion: a printed figure for the log.)
        eprintln!("{what}: {:?}", start.elapsed());
    }
}

#[test]
fn an_include_fan_out_ends_with_one_error() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    std::fs::write(
        dir.join("bomb.glsl"),
        "#include \"bomb.glsl\"\n#include \"bomb.glsl\"\n",
    )
    .unwrap();
    let shader = dir.join("bomb.frag");
    std::fs::write(
        &shader,
        "#version 330\n#include \"bomb.glsl\"\nvoid main() {}\n",
    )
    .unwrap();
    let out = translate(shader.to_str().unwrap(), Options::default());
    assert_eq!(out.status, Status::Failed);
    assert_eq!(out.diagnostics.len(), 1, "{:#?}", out.diagnostics);
}

#[test]
fn an_include_outside_the_shader_s_folder_and_the_include_path_is_refused_unread() {
    let scratch = tempfile::tempdir().unwrap();
    let root = scratch.path();
    std::fs::create_dir_all(root.join("project/shaders")).unwrap();
    std::fs::write(root.join("secret.txt"), "the secret content\n").unwrap();
    std::fs::write(root.join("project/common.glsl"), "float k = 1.0;\n").unwrap();
    let shader = root.join("project/shaders/s.frag");
    for (include, extra, ok) in [
        ("../../secret.txt", vec![], false),
        ("../common.glsl", vec![], false),
        // The folder of the shared file named with -I: allowed.
        ("../common.glsl", vec![root.join("project")], true),
        ("common.glsl", vec![root.join("project")], true),
    ] {
        std::fs::write(
            &shader,
            format!("#version 330\n#include \"{include}\"\nout vec4 c;\nvoid main() {{ c = vec4(0.0); }}\n"),
        )
        .unwrap();
        let opts = Options {
            include: extra.clone(),
            defines: Vec::new(),
        };
        let out = translate(shader.to_str().unwrap(), opts);
        let text = rendered(&out);
        assert_eq!(
            out.status == Status::Translated,
            ok,
            "{include} {extra:?}: {text}"
        );
        assert!(!text.contains("secret content"), "{text}");
        if !ok {
            assert!(text.contains("outside the shader's folder"), "{text}");
            assert_eq!(out.diagnostics[0].location.line, 2, "{text}");
        }
    }
}

#[test]
fn a_fifo_or_a_device_is_refused_before_it_is_opened() {
    let scratch = tempfile::tempdir().unwrap();
    let fifo = scratch.path().join("pipe.glsl");
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success());
    assert!(made, "mkfifo");
    let shader = scratch.path().join("s.frag");
    for name in [fifo.display().to_string(), "/dev/zero".into()] {
        std::fs::write(
            &shader,
            format!("#version 330\n#include \"{name}\"\nvoid main() {{}}\n"),
        )
        .unwrap();
        let opts = Options {
            include: vec![PathBuf::from("/dev"), scratch.path().to_path_buf()],
            defines: Vec::new(),
        };
        let out = translate(shader.to_str().unwrap(), opts);
        assert_eq!(out.status, Status::Failed);
        assert!(
            rendered(&out).contains("not a regular file"),
            "{}",
            rendered(&out)
        );
    }
}
