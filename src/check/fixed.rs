//! How far Mesa's own fixed-function pipeline may be from the program
//! generated for the same state, beyond each one's rounding: both are f32
//! programs of GL 2.1's equations, but Mesa's may associate the sums
//! otherwise and fuse multiplies into adds.

use naga::{BinaryOperator, Expression, MathFunction};

use crate::render::PreparedScene;

/// The unit roundoff of f32.
const U: f64 = 1.0 / (1u64 << 24) as f64;

/// The widening of the evaluation's bound that Mesa's frame is judged
/// with, per channel; `None` for a scene drawn by a program of its own.
///
/// Every colour GL's pipeline sums is a sum of non-negative terms (the
/// emission and scene ambient, each light's ambient, diffuse and specular
/// products scaled by attenuation and spot factors, and the fog blend of
/// two colours in [0, 1]), clamped to [0, 1]. A partial sum in any order
/// is then at most the total, and a total past 1 clamps to 1 in both
/// programs, so reassociating one addition moves the result by at most
/// `u` (one rounding of a value at most 1), and fusing a multiply into it
/// by at most `u` again. Over the program's `n` additions that is
/// `2 n u`; `n` is counted in the generated IR (each `+` and `-`, two for
/// a 3-component dot product, normalize and length, one for a mix), both
/// stages together.
pub(super) fn reordering(p: &PreparedScene) -> Option<[f64; 4]> {
    p.scene.fixed_function.as_ref()?;
    let n = additions(&p.program.vertex.translation.module)
        + additions(&p.program.fragment.translation.module);
    Some([2.0 * n as f64 * U; 4])
}

fn additions(m: &naga::Module) -> usize {
    let functions = m
        .functions
        .iter()
        .map(|(_, f)| f)
        .chain(m.entry_points.iter().map(|e| &e.function));
    functions
        .flat_map(|f| f.expressions.iter())
        .map(|(_, e)| match e {
            Expression::Binary {
                op: BinaryOperator::Add | BinaryOperator::Subtract,
                ..
            } => 1,
            Expression::Math {
                fun: MathFunction::Dot | MathFunction::Normalize | MathFunction::Length,
                ..
            } => 2,
            Expression::Math {
                fun: MathFunction::Mix,
                ..
            } => 1,
            _ => 0,
        })
        .sum()
}

#[cfg(test)]
mod tests {
    #[test]
    fn additions_are_counted_in_the_ir() {
        let src = "fn f(a: vec3f, b: vec3f) -> f32 { return dot(a, b) + length(a) - 1.0; }";
        let m = naga::front::wgsl::parse_str(src).unwrap();
        assert_eq!(super::additions(&m), 2 + 2 + 2);
    }
}
