use glsl_lang::parse::DefaultParse;

use super::*;

/// The lines of `body`'s samples found in non-uniform control flow,
/// and of those that may be hoisted, in a shader with input `v`,
/// uniform `u` and sampler `s`.
fn found(body: &str) -> (Vec<usize>, Vec<usize>) {
    let src = format!(
        "#version 450\nin vec2 v;\nuniform float u;\nuniform sampler2D s;\nout vec4 o;\n{body}"
    );
    let tu = ast::TranslationUnit::parse(src.as_str()).unwrap();
    let inputs = BTreeSet::from(["v".to_string()]);
    let nu = analyse(&tu, &inputs);
    let line = |at: usize| src[..at].matches('\n').count() + 1;
    let all = nu.samples.keys().map(|(a, _)| line(*a)).collect();
    let hoist = nu
        .samples
        .iter()
        .filter(|(_, h)| h.anchor.is_some() && h.fixed)
        .map(|((a, _), _)| line(*a))
        .collect();
    (all, hoist)
}

#[test]
fn a_branch_on_a_uniform_is_uniform_and_on_an_input_is_not() {
    let (all, hoist) = found(
        "void main() {\n\
         if (u > 0.0) o = texture(s, v);\n\
         if (v.x > 0.0) o = texture(s, v);\n\
         }\n",
    );
    assert_eq!((all, hoist), (vec![8], vec![8]));
}

#[test]
fn a_local_is_non_uniform_where_it_is_assigned_so() {
    let (all, hoist) = found(
        "void main() {\n\
         float a = u;\n\
         float b = 0.0;\n\
         b = v.y;\n\
         if (a > 0.0) o = texture(s, v);\n\
         if (b > 0.0) o = texture(s, vec2(a));\n\
         if (b > 0.0) o = texture(s, v * u);\n\
         }\n",
    );
    // `a` is a local: its sample is not hoisted.
    assert_eq!((all, hoist), (vec![11, 12], vec![12]));
}

#[test]
fn loops_returns_and_private_globals_make_the_rest_non_uniform() {
    let (all, _) = found(
        "int n = 4;\n\
         void main() {\n\
         for (int i = 0; i < n; i++) o += texture(s, v);\n\
         o += texture(s, v);\n\
         if (v.x > 0.5) return;\n\
         o += texture(s, v);\n\
         }\n",
    );
    assert_eq!(all, vec![8, 11]);
}

#[test]
fn a_break_under_a_non_uniform_branch_makes_the_loop_non_uniform() {
    let (all, _) = found(
        "void main() {\n\
         for (int i = 0; i < 4; i++) {\n\
         o += texture(s, v);\n\
         if (o.x > 1.0) break;\n\
         }\n\
         o += texture(s, v);\n\
         }\n",
    );
    assert_eq!(all, vec![8]);
}

#[test]
fn short_circuits_conditionals_and_called_functions_count() {
    let (all, _) = found(
        "vec4 f(vec2 p) { return texture(s, p); }\n\
         void main() {\n\
         bool a = v.x > 0.0 && texture(s, v).x > 0.5;\n\
         o = u > 0.0 ? texture(s, v) : vec4(0.0);\n\
         o += v.y > 0.0 ? texture(s, v) : vec4(0.0);\n\
         if (v.x > 0.0) o += f(v);\n\
         }\n",
    );
    assert_eq!(all, vec![6, 8, 10]);
}

#[test]
fn an_out_argument_takes_the_function_s_result() {
    let (all, _) = found(
        "void g(out float r) { r = v.x; }\n\
         void main() {\n\
         float r;\n\
         g(r);\n\
         if (r > 0.0) o = texture(s, v);\n\
         }\n",
    );
    assert_eq!(all, vec![10]);
}

#[test]
fn a_coordinate_declared_before_the_loop_has_its_derivatives_there() {
    let src = "#version 450\nin vec2 v;\nuniform sampler2D s;\nout vec4 o;\n\
        void main() {\n\
        vec2 p = v;\n\
        while (o.a < v.x) { o += texture(s, p); p += v; }\n\
        for (int i = 0; i < int(v.y); i++) { vec2 q = v * float(i); o += texture(s, q); }\n\
        }\n";
    let tu = ast::TranslationUnit::parse(src).unwrap();
    let nu = analyse(&tu, &BTreeSet::from(["v".to_string()]));
    let calls: Vec<Range<usize>> = nu.samples.keys().map(|(a, b)| *a..*b).collect();
    assert_eq!(calls.len(), 2);
    let anchor = nu.gradient(&calls[0]).unwrap();
    assert!(src[anchor.clone()].starts_with("while"), "{anchor:?}");
    // `q` is declared inside its loop: there is nothing to take before.
    assert_eq!(nu.gradient(&calls[1]), None);
    assert_eq!(nu.hoist(&calls[0]), None);
}

#[test]
fn a_local_that_shares_a_uniform_s_name_is_not_hoisted() {
    let (all, hoist) = found(
        "void main() {\n\
         if (v.x > 0.0) { float u = v.y; o = texture(s, v * u); }\n\
         if (v.x > 0.0) o = texture(s, v * u);\n\
         }\n",
    );
    // The first `u` is the local: only the second sample reads the
    // uniform, and in `main` the name is declared once, but as a local:
    // neither is hoisted.
    assert_eq!((all, hoist), (vec![7, 8], vec![]));
}
