//! Generated inputs, seeded so that a run can be repeated.
//!
//! - Stage inputs: float components uniform in [-1, 1], except colours
//!   and texture coordinates (by name: `color`, `colour`, `tex`, `uv`,
//!   `coord`) in [0, 1]; normals (by name: `normal`) scaled to unit
//!   length; a `vec4` position (by name: `pos`, `vertex`) with w = 1;
//!   integer inputs in [0, 4).
//! - Uniforms, a value per block member by its key (`Block.member`), packed
//!   by the packer `check` uses and handed to OpenGL by name: scalar
//!   floats in [1/16, 2] (factors, exponents and cut-offs are positive),
//!   vector and matrix components in [-1, 1], integers in [0, 4),
//!   booleans either way; a `mat4` is a transform that keeps a position
//!   on screen however many are multiplied into `gl_Position`: x and y
//!   scaled by 1/2, z by 1/4 and moved by 1/2, each of its upper 3x3 and
//!   its translation's x and y perturbed by up to 1/20, its last row
//!   (0, 0, 0, 1).
//! - Textures: the probe's white 1x1 textures (`interp`'s image model):
//!   2D, a 2D array of one layer, a cube of six faces, and a 2D depth
//!   texture of depth 1 compared `LessEqual` for a shadow sampler.

use crate::corpus::UniformSource;

use crate::port::PortedVar;
use crate::types::{GlslType, Scalar};

/// xorshift64*: small, fast and the same on every machine.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.max(1))
    }

    fn next(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Uniform in [lo, hi], an f32.
    fn float(&mut self, lo: f32, hi: f32) -> f32 {
        let u = (self.next() >> 40) as f32 / (1u32 << 24) as f32;
        lo + (hi - lo) * u
    }

    fn below(&mut self, n: u32) -> u32 {
        (self.next() % u64::from(n)) as u32
    }
}

fn integer(t: &GlslType) -> bool {
    matches!(
        t,
        GlslType::Scalar {
            scalar: Scalar::Int | Scalar::Uint | Scalar::Bool
        } | GlslType::Vector {
            scalar: Scalar::Int | Scalar::Uint | Scalar::Bool,
            ..
        }
    )
}

/// Whether an input's name says it holds a colour or a texture
/// coordinate (values in [0, 1]).
fn unit_range(name: &str) -> bool {
    let n = name.to_ascii_lowercase();
    ["color", "colour", "tex", "uv", "coord"]
        .iter()
        .any(|k| n.contains(k))
}

/// One case: a value per stage input, in the reflected order.
pub fn case(rng: &mut Rng, inputs: &[PortedVar]) -> Vec<Vec<f32>> {
    inputs
        .iter()
        .map(|v| {
            // A matrix attribute (an instance's transform) is one that keeps
            // a position on screen, as a uniform `mat4` is.
            if let GlslType::Matrix { columns, rows, .. } = v.ty {
                if (columns, rows) == (4, 4) {
                    return transform(rng).into_iter().map(|x| x as f32).collect();
                }
                return (0..columns * rows).map(|_| rng.float(-1.0, 1.0)).collect();
            }
            let lo = if unit_range(&v.name) { 0.0 } else { -1.0 };
            let mut x: Vec<f32> = (0..v.ty.components())
                .map(|_| {
                    if integer(&v.ty) {
                        rng.below(4) as f32
                    } else {
                        rng.float(lo, 1.0)
                    }
                })
                .collect();
            let name = v.name.to_ascii_lowercase();
            // A position's w is 1, as an application's vertex data has it.
            if (name.contains("pos") || name.contains("vertex")) && x.len() == 4 {
                x[3] = 1.0;
            }
            if name.contains("normal") && !integer(&v.ty) {
                let len = x.iter().map(|c| c * c).sum::<f32>().sqrt();
                if len > 1e-3 {
                    x.iter_mut().for_each(|c| *c /= len);
                }
            }
            x
        })
        .collect()
}

/// A `mat4` that keeps a position on screen, column by column.
fn transform(rng: &mut Rng) -> Vec<f64> {
    let mut p = || f64::from(rng.float(-0.05, 0.05));
    let mut m = vec![0.0; 16];
    for c in 0..3 {
        for r in 0..3 {
            m[4 * c + r] = p();
        }
    }
    m[0] += 0.5;
    m[5] += 0.5;
    m[10] += 0.25;
    m[12] = p();
    m[13] = p();
    m[14] = 0.5;
    m[15] = 1.0;
    m
}

/// A value for a uniform of type `t`, as a source the packer reads; `None`
/// for a type it cannot hold (a struct).
pub fn source(rng: &mut Rng, t: &GlslType) -> Option<UniformSource> {
    let one = |rng: &mut Rng, s: &Scalar, alone: bool| -> f64 {
        match s {
            Scalar::Float | Scalar::Double if alone => f64::from(rng.float(0.0625, 2.0)),
            Scalar::Float | Scalar::Double => f64::from(rng.float(-1.0, 1.0)),
            Scalar::Bool => f64::from(rng.below(2)),
            _ => f64::from(rng.below(4)),
        }
    };
    let flat = |rng: &mut Rng, s: &Scalar, n: u32| -> Vec<f64> {
        (0..n).map(|_| one(rng, s, false)).collect()
    };
    Some(match t {
        GlslType::Scalar { scalar } => UniformSource::Number(one(rng, scalar, true)),
        GlslType::Vector { scalar, size } => UniformSource::Vector(flat(rng, scalar, *size)),
        GlslType::Matrix {
            columns: 4,
            rows: 4,
            ..
        } => UniformSource::Vector(transform(rng)),
        GlslType::Matrix {
            scalar,
            columns,
            rows,
        } => UniformSource::Vector(flat(rng, scalar, columns * rows)),
        GlslType::Array {
            element,
            len: Some(n),
        } => match &**element {
            GlslType::Scalar { scalar } => {
                UniformSource::Vector((0..*n).map(|_| one(rng, scalar, true)).collect())
            }
            GlslType::Vector { scalar, size } => UniformSource::Vector(flat(rng, scalar, n * size)),
            _ => return None,
        },
        _ => return None,
    })
}

/// Bytes for a uniform global of IR type `ty`, written at the IR's layout
/// by walking the type (for members the packer cannot hold, such as
/// structs): the device and the evaluation read them alike, OpenGL gets
/// none.
pub fn ir_uniform(rng: &mut Rng, module: &naga::Module, ty: naga::Handle<naga::Type>) -> Vec<u8> {
    let mut layouter = naga::proc::Layouter::default();
    let size = match layouter.update(module.to_ctx()) {
        Ok(()) => layouter[ty].size as usize,
        Err(_) => 0,
    };
    let mut bytes = vec![0u8; size];
    fill(rng, module, ty, &mut bytes, 0, false, &mut Vec::new());
    bytes
}

/// Writes generated values of IR type `ty` at `at` in `bytes`, at the IR's
/// layout, and returns them flat in the order GLSL lists them (a struct
/// field by field, an array element by element, a matrix column by
/// column): what OpenGL is given for the same uniform.
pub fn ir_member(
    rng: &mut Rng,
    module: &naga::Module,
    ty: naga::Handle<naga::Type>,
    bytes: &mut [u8],
    at: usize,
) -> Vec<f64> {
    let mut flat = Vec::new();
    fill(rng, module, ty, bytes, at, false, &mut flat);
    flat
}

fn put(bytes: &mut [u8], at: usize, w: [u8; 4]) {
    if let Some(b) = bytes.get_mut(at..at + 4) {
        b.copy_from_slice(&w);
    }
}

/// The value of a scalar's bytes, as GL is given it.
fn decoded(s: naga::Scalar, w: [u8; 4]) -> f64 {
    match s.kind {
        naga::ScalarKind::Float => f64::from(f32::from_le_bytes(w)),
        naga::ScalarKind::Sint => f64::from(i32::from_le_bytes(w)),
        _ => f64::from(u32::from_le_bytes(w)),
    }
}

fn ir_scalar(rng: &mut Rng, s: naga::Scalar, component: bool) -> [u8; 4] {
    use naga::ScalarKind as K;
    match s.kind {
        K::Float if component => rng.float(-1.0, 1.0).to_le_bytes(),
        K::Float => rng.float(0.0625, 2.0).to_le_bytes(),
        K::Sint => (rng.below(4) as i32).to_le_bytes(),
        K::Uint => rng.below(4).to_le_bytes(),
        _ => rng.below(2).to_le_bytes(),
    }
}

#[allow(clippy::too_many_arguments)]
fn fill(
    rng: &mut Rng,
    module: &naga::Module,
    ty: naga::Handle<naga::Type>,
    bytes: &mut [u8],
    at: usize,
    component: bool,
    flat: &mut Vec<f64>,
) {
    use naga::TypeInner as T;
    let mut scalar = |rng: &mut Rng, s: naga::Scalar, at: usize, component: bool| {
        let w = ir_scalar(rng, s, component);
        put(bytes, at, w);
        flat.push(decoded(s, w));
    };
    match &module.types[ty].inner {
        T::Scalar(s) => scalar(rng, *s, at, component),
        T::Vector { size, scalar: s } => {
            for i in 0..*size as usize {
                scalar(rng, *s, at + 4 * i, true);
            }
        }
        T::Matrix {
            columns,
            rows,
            scalar: s,
        } => {
            let stride = if *rows as usize == 2 { 8 } else { 16 };
            for c in 0..*columns as usize {
                for r in 0..*rows as usize {
                    scalar(rng, *s, at + c * stride + 4 * r, true);
                }
            }
        }
        T::Array {
            base,
            size: naga::ArraySize::Constant(n),
            stride,
        } => {
            for i in 0..n.get() as usize {
                fill(
                    rng,
                    module,
                    *base,
                    bytes,
                    at + i * *stride as usize,
                    component,
                    flat,
                );
            }
        }
        T::Struct { members, .. } => {
            for m in members {
                fill(
                    rng,
                    module,
                    m.ty,
                    bytes,
                    at + m.offset as usize,
                    false,
                    flat,
                );
            }
        }
        _ => {}
    }
}
