use super::*;

fn module(src: &str) -> Module {
    let mut f = naga::front::glsl::Frontend::default();
    let m = f
        .parse(
            &naga::front::glsl::Options::from(ShaderStage::Fragment),
            src,
        )
        .expect("test shader parses");
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&m)
    .expect("test shader validates");
    m
}

fn run(src: &str, inputs: &[(u32, Vec<f32>)], uniforms: &[(u32, &[u8])]) -> Outcome {
    let m = module(src);
    let s = Stage::new(&m, ShaderStage::Fragment, uniforms, Profile::LAVAPIPE).expect("evaluable");
    s.fragment(&FragmentCase {
        inputs,
        frag_coord: [0.5, 0.5, 0.5, 1.0],
    })
}

fn values(o: Outcome) -> Vec<Bounded> {
    match o {
        Outcome::Values { outputs, .. } => outputs.into_iter().next().expect("an output").value,
        other => panic!("not values: {other:?}"),
    }
}

const LAMBERT: &str = "#version 450
layout(location = 0) in vec3 n;
layout(std140, binding = 0) uniform L { vec3 dir; float k; };
layout(location = 0) out vec4 color;
void main() {
    float d = max(dot(normalize(n), dir), 0.0);
    color = vec4(vec3(d * k), 1.0);
}
";

fn light(dir: [f32; 3], k: f32) -> Vec<u8> {
    let mut b: Vec<u8> = dir.iter().flat_map(|x| x.to_le_bytes()).collect();
    b.extend(k.to_le_bytes());
    b
}

#[test]
fn lambert_is_the_f64_formula_with_a_small_bound() {
    let u = light([0.0, 0.6, 0.8], 0.5);
    let v = values(run(LAMBERT, &[(0, vec![0.0, 3.0, 4.0])], &[(0, &u)]));
    let want = 0.5 * (0.6f64 as f32 as f64 * 0.6 + 0.8f64 as f32 as f64 * 0.8);
    assert!((v[0].v - want).abs() < 1e-7, "{v:?}");
    assert!(v[0].e > 0.0 && v[0].e < 1e-6, "{v:?}");
    assert_eq!(v[3], Bounded::new(1.0, 0.0));
}

/// An f32 evaluation of the same shader, as a correctly rounding device
/// computes it, lies within the bound at every case.
#[test]
fn an_f32_device_stays_inside_the_bound() {
    let mut r = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        r ^= r << 13;
        r ^= r >> 7;
        r ^= r << 17;
        (r >> 40) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
    };
    let m = module(LAMBERT);
    for _ in 0..2000 {
        let dir = [next(), next(), next()];
        let k = next();
        let n = [next(), next(), next()];
        let u = light(dir, k);
        let s = Stage::new(&m, ShaderStage::Fragment, &[(0, &u)], Profile::LAVAPIPE).unwrap();
        let inputs = [(0, n.to_vec())];
        let o = s.fragment(&FragmentCase {
            inputs: &inputs,
            frag_coord: [0.5; 4],
        });
        let Outcome::Values {
            outputs, ambiguous, ..
        } = o
        else {
            panic!("{o:?}")
        };
        if ambiguous.is_some() {
            continue;
        }
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let inv = 1.0 / len;
        let d = (n[0] * inv) * dir[0] + (n[1] * inv) * dir[1] + (n[2] * inv) * dir[2];
        let f = d.max(0.0) * k;
        let b = outputs[0].value[0];
        assert!((f64::from(f) - b.v).abs() <= b.e, "{f} vs {b:?}");
    }
}

#[test]
fn open_rules_are_unstable() {
    let u = light([0.0, 0.6, 0.8], 0.5);
    let o = run(LAMBERT, &[(0, vec![0.0, 0.0, 0.0])], &[(0, &u)]);
    assert_eq!(o, Outcome::Unstable("`normalize` of a zero vector".into()));
    let pow = "#version 450
layout(location = 0) in float x;
layout(location = 0) out vec4 color;
void main() { color = vec4(pow(x, 2.0)); }
";
    assert!(matches!(run(pow, &[(0, vec![-1.0])], &[]), Outcome::Unstable(w) if w.contains("pow")));
    assert!(matches!(
        run(pow, &[(0, vec![0.5])], &[]),
        Outcome::Values { .. }
    ));
    // x * x - y * y is 0 in f64 for x = y, but each product is rounded on
    // the device, which may make the difference negative: the square root
    // or power of it may be NaN there, so the case is unstable, not 0.
    let near_zero = |f: &str| {
        let src = format!(
            "#version 450
layout(location = 0) in vec2 a;
layout(location = 0) out vec4 color;
void main() {{ color = vec4({f}(a.x * a.x - a.y * a.y{})); }}
",
            if f == "pow" { ", 0.5" } else { "" }
        );
        run(&src, &[(0, vec![0.1, 0.1])], &[])
    };
    for f in ["sqrt", "pow", "inversesqrt"] {
        let o = near_zero(f);
        assert!(
            matches!(&o, Outcome::Unstable(w) if w.contains(f)),
            "{f}: {o:?}"
        );
    }
}

#[test]
fn loops_run_and_stop_at_the_cap() {
    let src = "#version 450
layout(location = 0) flat in int n;
layout(location = 0) out vec4 color;
void main() {
    float s = 0.0;
    for (int i = 0; i < n; i++) { s += 0.5; }
    color = vec4(s);
}
";
    let v = values(run(src, &[(0, vec![10.0])], &[]));
    assert_eq!(v[0].v, 5.0);
    let o = run(src, &[(0, vec![1.0e7])], &[]);
    assert!(
        matches!(&o, Outcome::Unstable(w) if w.contains("loop")),
        "{o:?}"
    );
}

#[test]
fn discard_and_functions() {
    let src = "#version 450
layout(location = 0) in float x;
layout(location = 0) out vec4 color;
float twice(float y) { return y + y; }
void main() {
    if (x < 0.0) discard;
    color = vec4(twice(x), step(0.5, x), floor(x * 4.0), 1.0);
}
";
    assert_eq!(run(src, &[(0, vec![-1.0])], &[]), Outcome::Discarded);
    let v = values(run(src, &[(0, vec![0.75])], &[]));
    assert_eq!(
        v.iter().map(|b| b.v).collect::<Vec<_>>(),
        vec![1.5, 1.0, 3.0, 1.0]
    );
    // 0.5 exactly at the step: the device's x is exact, so it is sure.
    let o = run(src, &[(0, vec![0.5])], &[]);
    assert!(
        matches!(
            o,
            Outcome::Values {
                ambiguous: None,
                ..
            }
        ),
        "{o:?}"
    );
}

#[test]
fn a_comparison_inside_the_bound_is_ambiguous() {
    let src = "#version 450
layout(location = 0) in float x;
layout(location = 0) out vec4 color;
void main() { color = (x * 3.0 / 3.0 > 0.1) ? vec4(1.0) : vec4(0.0); }
";
    let o = run(src, &[(0, vec![0.1])], &[]);
    assert!(
        matches!(
            o,
            Outcome::Values {
                ambiguous: Some(_),
                ..
            }
        ),
        "{o:?}"
    );
    let o = run(src, &[(0, vec![0.5])], &[]);
    assert!(
        matches!(
            o,
            Outcome::Values {
                ambiguous: None,
                ..
            }
        ),
        "{o:?}"
    );
}

#[test]
fn matrices_structs_and_arrays() {
    let src = "#version 450
layout(location = 0) in vec3 p;
layout(std140, binding = 0) uniform U { mat3 m; float w[2]; };
layout(location = 0) out vec4 color;
struct S { vec2 a; float b; };
void main() {
    S s = S((m * p).xy, w[1]);
    vec3 q = transpose(m) * p;
    color = vec4(s.a, s.b, q.x);
}
";
    // mat3 columns at 16-byte stride in std140; w[] at stride 16.
    let mut u = Vec::new();
    let cols = [
        1.0f32, 2.0, 0.0, 0.0, 3.0, 4.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
    ];
    for x in cols
        .into_iter()
        .chain([9.0, 0.0, 0.0, 0.0, 7.0, 0.0, 0.0, 0.0])
    {
        u.extend(x.to_le_bytes());
    }
    let m = module(src);
    let s = Stage::new(&m, ShaderStage::Fragment, &[(0, &u)], Profile::LAVAPIPE);
    let o = s.unwrap().fragment(&FragmentCase {
        inputs: &[(0, vec![1.0, 1.0, 0.0])],
        frag_coord: [0.5; 4],
    });
    let v = values(o);
    // m's columns (1, 2, 0), (3, 4, 0), (0, 0, 1): m (1, 1, 0) = (4, 6, 0),
    // m^T (1, 1, 0) = (3, 7, 0).
    assert_eq!(
        v.iter().map(|b| b.v).collect::<Vec<_>>(),
        vec![4.0, 6.0, 7.0, 3.0]
    );
}

#[test]
fn inverse_and_determinant_of_a_matrix() {
    let src = "#version 450
layout(location = 0) in vec3 p;
layout(std140, binding = 0) uniform U { mat3 m; };
layout(location = 0) out vec4 color;
void main() { color = vec4(inverse(m) * (m * p), determinant(m)); }
";
    // m's columns (2, 0, 0), (1, 3, 0), (0, 1, 4): determinant 24.
    let mut u = Vec::new();
    for x in [
        2.0f32, 0.0, 0.0, 0.0, 1.0, 3.0, 0.0, 0.0, 0.0, 1.0, 4.0, 0.0,
    ] {
        u.extend(x.to_le_bytes());
    }
    let v = values(run(src, &[(0, vec![0.5, -0.25, 0.75])], &[(0, &u)]));
    for (b, want) in v.iter().zip([0.5, -0.25, 0.75, 24.0]) {
        assert!((b.v - want).abs() <= b.e.max(1e-12), "{v:?}");
    }
    assert_eq!(v[3], Bounded::new(24.0, v[3].e));
}

/// The quad at window `(x, y)`..`(x + 1, y + 1)` of an input `uv` that is
/// `f(x, y)` at each pixel centre (exact).
fn quad_of(
    src: &str,
    f: impl Fn(f64, f64) -> [f64; 2],
    lane: usize,
) -> (Outcome, [(u32, Vec<Bounded>); 4]) {
    let m = module(src);
    let s = Stage::new(&m, ShaderStage::Fragment, &[], Profile::LAVAPIPE).expect("evaluable");
    let centres = [(2.5, 4.5), (3.5, 4.5), (2.5, 5.5), (3.5, 5.5)];
    let inputs = centres.map(|(x, y)| {
        let [u, v] = f(x, y);
        (0u32, vec![Bounded::new(u, 0.0), Bounded::new(v, 0.0)])
    });
    let slices: Vec<Vec<(u32, Vec<Bounded>)>> = inputs.iter().map(|i| vec![i.clone()]).collect();
    let quad: [crate::reference::FragmentIn; 4] =
        std::array::from_fn(|i| crate::reference::FragmentIn {
            inputs: &slices[i],
            frag_coord: [
                Bounded::new(centres[i].0, 0.0),
                Bounded::new(centres[i].1, 0.0),
                Bounded::new(0.5, 0.0),
                Bounded::new(1.0, 0.0),
            ],
            front_facing: true,
        });
    (s.quad_fragment(&quad, lane), inputs)
}

const DERIVATIVES: &str = "#version 450
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 color;
void main() {
    color = vec4(dFdx(uv.x), dFdy(uv.y), fwidth(uv.x * uv.y), dFdxFine(gl_FragCoord.y));
}
";

#[test]
fn derivatives_are_the_quad_s_differences() {
    // uv = (3x, -2y): dFdx(u) = 3, dFdy(v) = -2 wherever they are taken.
    for lane in 0..4 {
        let (o, _) = quad_of(DERIVATIVES, |x, y| [3.0 * x, -2.0 * y], lane);
        let v = values(o);
        assert!(
            (v[0].v - 3.0).abs() <= v[0].e && v[0].e < 1e-5,
            "{lane}: {v:?}"
        );
        assert!(
            (v[1].v + 2.0).abs() <= v[1].e && v[1].e < 1e-5,
            "{lane}: {v:?}"
        );
        assert_eq!((v[3].v, v[3].e), (0.0, 0.0), "{lane}: {v:?}");
    }
    // u v = -6 x y is not linear: each row's dFdx differs, so a coarse or
    // unqualified derivative may be either; fwidth's bound holds both
    // rows' |d/dx| + |d/dy|.
    let (o, inputs) = quad_of(DERIVATIVES, |x, y| [3.0 * x, -2.0 * y], 0);
    let w = values(o)[2];
    let p = |i: usize| inputs[i].1[0].v * inputs[i].1[1].v;
    for (dx, dy) in [(p(1) - p(0), p(2) - p(0)), (p(3) - p(2), p(3) - p(1))] {
        let want = dx.abs() + dy.abs();
        assert!((w.v - want).abs() <= w.e, "{w:?} {want}");
    }
    // The rows' |d/dx| are 27 and 33, the columns' |d/dy| 15 and 21: the
    // hull is 48 +- 6, and no wider than rounding makes it.
    assert!((w.v - 48.0).abs() < 1e-5 && w.e < 6.0 + 1e-4, "{w:?}");
}

#[test]
fn fine_derivatives_take_the_own_row() {
    let src = "#version 450
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 color;
void main() { color = vec4(dFdxFine(uv.x * uv.y), dFdyFine(uv.x * uv.y), 0.0, 1.0); }
";
    let f = |x: f64, y: f64| [x, y];
    for lane in 0..4 {
        let (o, inputs) = quad_of(src, f, lane);
        let v = values(o);
        let p = |i: usize| inputs[i].1[0].v * inputs[i].1[1].v;
        let (row, col) = (lane / 2, lane % 2);
        let dx = p(2 * row + 1) - p(2 * row);
        let dy = p(2 + col) - p(col);
        assert!(
            (v[0].v - dx).abs() <= v[0].e && v[0].e < 1e-5,
            "{lane}: {v:?} {dx}"
        );
        assert!(
            (v[1].v - dy).abs() <= v[1].e && v[1].e < 1e-5,
            "{lane}: {v:?} {dy}"
        );
    }
}

#[test]
fn a_derivative_not_every_fragment_of_the_quad_reaches_is_unstable() {
    let src = "#version 450
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 color;
void main() {
    color = vec4(0.0);
    if (uv.x > 3.0) { color = vec4(dFdx(uv.y)); }
}
";
    // The left column's u is 2.5, the right's 3.5: only half the quad
    // takes the branch.
    let (o, _) = quad_of(src, |x, y| [x, y], 1);
    assert!(
        matches!(&o, Outcome::Unstable(w) if w.contains("non-uniform")),
        "{o:?}"
    );
    // Where every fragment takes it, the derivative is known.
    let (o, _) = quad_of(src, |x, y| [x + 10.0, y], 1);
    assert!((values(o)[0].v).abs() < 1e-9);
    // A probe's point: its quad's helpers have its inputs, at their own
    // window positions.
    let o = run(
        "#version 450
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 color;
void main() { color = vec4(dFdx(uv.x), dFdy(uv.y), dFdx(gl_FragCoord.x), dFdy(gl_FragCoord.x)); }
",
        &[(0, vec![12.0, 1.0])],
        &[],
    );
    let v: Vec<f64> = values(o).iter().map(|b| b.v).collect();
    assert_eq!(v, [0.0, 0.0, 1.0, 0.0]);
}
