//! The points each function is measured at: its hard ranges (bases near
//! 1 and exponents up to 64 for `pow`, arguments near +-1 for `acos`, the
//! extremes of f32 for `log2` and `inversesqrt`, vectors from 1e-10 to
//! 1e10 long for `normalize` and `length`), as fragment-stage inputs.

use crate::probe::Case;

/// One probe shader: its GLSL and, per output channel, the function that
/// channel measures (`""`: none) and which components of the case's input
/// are its arguments.
pub(super) struct Probe {
    pub name: &'static str,
    pub glsl: &'static str,
    pub channels: [&'static str; 4],
    pub arguments: [&'static [usize]; 4],
    pub cases: Vec<Case>,
}

pub(super) fn probes() -> Vec<Probe> {
    let (a, b) = scalar_cases();
    vec![
        Probe {
            name: "pow-acos-exp2.frag",
            glsl: "#version 330 core\nin vec4 a;\nout vec4 r;\n\
                   void main() { r = vec4(pow(a.x, a.y), acos(a.z), exp2(a.w), 0.0); }\n",
            channels: ["pow", "acos", "exp2", ""],
            arguments: [&[0, 1], &[2], &[3], &[]],
            cases: a,
        },
        Probe {
            name: "log2-inversesqrt.frag",
            glsl: "#version 330 core\nin vec4 a;\nout vec4 r;\n\
                   void main() { r = vec4(log2(a.x), inversesqrt(a.y), 0.0, 0.0); }\n",
            channels: ["log2", "inversesqrt", "", ""],
            arguments: [&[0], &[1], &[], &[]],
            cases: b,
        },
        Probe {
            name: "normalize-length.frag",
            glsl: "#version 330 core\nin vec3 v;\nout vec4 r;\n\
                   void main() { r = vec4(normalize(v).xy, length(v), normalize(v).z); }\n",
            channels: ["normalize", "normalize", "length", "normalize"],
            arguments: [&[0, 1, 2]; 4],
            cases: vector_cases(),
        },
    ]
}

/// `pow`'s grid of base by exponent, the other scalar functions' points
/// cycled beside it (one case each of the two scalar probes).
fn scalar_cases() -> (Vec<Case>, Vec<Case>) {
    let bases = [
        1e-3f32, 0.01, 0.1, 0.5, 0.9, 0.999, 1.0, 1.001, 2.0, 10.0, 100.0,
    ];
    let exponents = [0.5f32, 1.0, 2.0, 8.0, 20.0, 64.0];
    let cosines = [-1.0f32, -0.9999, -0.999, -0.5, 0.0, 0.3, 0.999, 0.9999, 1.0];
    let powers = [-100.0f32, -30.0, -1.5, -0.25, 0.0, 0.7, 3.0, 30.0, 100.0];
    let logs = [1e-30f32, 1e-10, 0.5, 0.999, 1.0, 1.0001, 2.0, 1e10, 1e30];
    let roots = [1e-30f32, 1e-6, 0.25, 1.0, 2.0, 1e6, 1e30];
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for (i, x) in bases.iter().enumerate() {
        for (j, y) in exponents.iter().enumerate() {
            // Within f32's range: 100^20 overflows, and is no case.
            if (f64::from(*x).log2() * f64::from(*y)).abs() > 120.0 {
                continue;
            }
            let k = i * exponents.len() + j;
            let (z, w) = (cosines[k % cosines.len()], powers[k % powers.len()]);
            let (l, q) = (logs[k % logs.len()], roots[k % roots.len()]);
            a.push(vec![vec![*x, *y, z, w]]);
            b.push(vec![vec![l, q, 0.0, 0.0]]);
        }
    }
    (a, b)
}

/// 64 directions from a fixed xorshift sequence, with lengths from 1e-10
/// to 1e10.
fn vector_cases() -> Vec<Case> {
    let mut state = 0xdecade_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..64)
        .map(|i| {
            let v = loop {
                let v = [next(), next(), next()];
                let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                if (0.1..=1.0).contains(&n) {
                    break v.map(|x| x / n);
                }
            };
            let scale = 10f64.powi(i % 21 - 10);
            vec![v.iter().map(|x| (x * scale) as f32).collect()]
        })
        .collect()
}
