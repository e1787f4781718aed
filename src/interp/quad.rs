//! Derivatives as a device takes them: per 2x2 quad of fragments of one
//! primitive, the difference of a value between horizontally (`dFdx`) or
//! vertically (`dFdy`) neighbouring invocations, helpers outside the
//! primitive included (their inputs extrapolated from its planes).
//!
//! The four invocations run apart, each until it meets a derivative whose
//! result it has not been given; when all four stopped at the same one,
//! its operands give each its result, and they run again from the start
//! with one more result known (evaluation is deterministic, so the rerun
//! retraces the same steps). A quad where not every invocation reaches
//! the derivative (non-uniform control flow, a `discard` before it) is
//! `unstable`: GLSL leaves the result undefined there.
//!
//! Which differences a device takes is its choice: a fine derivative is
//! the invocation's own row (column), a coarse one a row the device picks
//! for the whole quad, and plain `dFdx` may be either. So the result is
//! the hull of what the allowed choices give, each difference with its
//! operands' bounds and its rounding.

use naga::{DerivativeAxis, DerivativeControl};

use super::value::{Sc, Value};
use super::{Case, Outcome, Stage, Stop};
use crate::reference::num::Bounded;
use crate::reference::FragmentIn;

/// Why a derivative is unstable where no quad is evaluated.
pub(super) const NO_QUAD: &str = "a derivative outside a 2x2 quad";

/// Whether any function of `module` takes a derivative.
pub(super) fn takes_derivatives(module: &naga::Module) -> bool {
    let takes = |f: &naga::Function| {
        f.expressions
            .iter()
            .any(|(_, e)| matches!(e, naga::Expression::Derivative { .. }))
    };
    module.functions.iter().any(|(_, f)| takes(f))
        || module.entry_points.iter().any(|e| takes(&e.function))
}

/// Derivatives one invocation may take before the quad is `unstable`:
/// each costs a rerun of the four.
pub const DERIVATIVE_CAP: usize = 64;

/// A derivative an invocation stopped at: where (the function and the
/// expression), which, and its operand's value at this invocation.
#[derive(Debug, Clone, PartialEq)]
pub struct Need {
    pub(super) site: (usize, usize),
    pub(super) axis: DerivativeAxis,
    pub(super) ctrl: DerivativeControl,
    pub(super) arg: Value,
}

/// The derivatives' results an invocation has been given, in the order
/// it meets them.
pub(super) struct Known {
    results: Vec<Value>,
    next: usize,
}

impl Known {
    pub(super) fn new(results: Vec<Value>) -> Self {
        Known { results, next: 0 }
    }

    /// The next derivative's result, where it is known.
    pub(super) fn next(&mut self) -> Option<Value> {
        let v = self.results.get(self.next).cloned()?;
        self.next += 1;
        Some(v)
    }
}

/// How one run of an invocation ended.
pub(super) enum Ran {
    Done(Outcome),
    /// At a derivative not known yet, with the first ambiguity met so far.
    Need(Box<Need>, Option<String>),
}

impl Stage<'_> {
    /// Evaluates the fragment stage at invocation `lane` of a 2x2 quad:
    /// `quad[0]` and `quad[1]` the upper row left to right, `quad[2]` and
    /// `quad[3]` the lower, all of one primitive.
    pub fn quad_fragment(&self, quad: &[FragmentIn; 4], lane: usize) -> Outcome {
        self.quad(
            &quad.each_ref().map(|f| Case {
                inputs: super::Inputs::Bounded(f.inputs),
                frag_coord: f.frag_coord,
                front_facing: f.front_facing,
                vertex_index: 0,
            }),
            lane,
        )
    }

    /// The quad of a probe's point, one pixel wide at `case`: the device
    /// runs its three other fragments as helpers with the same inputs (a
    /// point's are constant), at their own window positions.
    pub(super) fn point_quad(&self, case: &Case) -> Outcome {
        let [x, y] = [0, 1].map(|i| case.frag_coord[i].v.floor() as i64);
        let lane = ((y & 1) * 2 + (x & 1)) as usize;
        let cases = std::array::from_fn(|l| {
            let mut c = case.clone();
            c.frag_coord[0] = Bounded::new((x & !1) as f64 + 0.5 + (l % 2) as f64, 0.0);
            c.frag_coord[1] = Bounded::new((y & !1) as f64 + 0.5 + (l / 2) as f64, 0.0);
            c
        });
        self.quad(&cases, lane)
    }

    fn quad(&self, cases: &[Case; 4], lane: usize) -> Outcome {
        let mut known: [Vec<Value>; 4] = Default::default();
        let mut ambiguous = None;
        for _ in 0..=DERIVATIVE_CAP {
            let need = match self.execute(&cases[lane], Some(known[lane].clone())) {
                Ran::Done(o) => return with_ambiguity(o, ambiguous),
                Ran::Need(n, a) => {
                    ambiguous = ambiguous.or(a);
                    n
                }
            };
            let mut args = Vec::with_capacity(4);
            for (l, case) in cases.iter().enumerate() {
                if l == lane {
                    args.push(need.arg.clone());
                    continue;
                }
                match self.execute(case, Some(known[l].clone())) {
                    Ran::Need(n, a)
                        if (n.site, n.axis, n.ctrl) == (need.site, need.axis, need.ctrl) =>
                    {
                        ambiguous = ambiguous.or(a);
                        args.push(n.arg);
                    }
                    Ran::Done(Outcome::Discarded) => {
                        return Outcome::Unstable(
                            "a derivative after a fragment of its 2x2 quad discarded".into(),
                        )
                    }
                    Ran::Done(o @ Outcome::Unsupported(_)) => return o,
                    Ran::Done(Outcome::Unstable(why)) => {
                        return Outcome::Unstable(format!("a fragment of the 2x2 quad: {why}"))
                    }
                    Ran::Need(..) | Ran::Done(Outcome::Values { .. }) => {
                        return Outcome::Unstable(
                            "a derivative in non-uniform control flow: not every fragment of \
                             its 2x2 quad reaches it"
                                .into(),
                        )
                    }
                }
            }
            for (l, k) in known.iter_mut().enumerate() {
                match derivative(need.axis, need.ctrl, &args, l) {
                    Ok(v) => k.push(v),
                    Err(Stop::Unsupported(w)) => return Outcome::Unsupported(w),
                    Err(_) => return Outcome::Unstable(NO_QUAD.into()),
                }
            }
        }
        Outcome::Unstable(format!(
            "more than {DERIVATIVE_CAP} derivatives in one fragment"
        ))
    }
}

fn with_ambiguity(o: Outcome, met: Option<String>) -> Outcome {
    match o {
        Outcome::Values {
            outputs,
            position,
            depth,
            ambiguous,
        } => Outcome::Values {
            outputs,
            position,
            depth,
            ambiguous: ambiguous.or(met),
        },
        other => other,
    }
}

/// The derivative at invocation `lane` of the quad whose operands are
/// `args` (upper row, then lower).
pub(super) fn derivative(
    axis: DerivativeAxis,
    ctrl: DerivativeControl,
    args: &[Value],
    lane: usize,
) -> Result<Value, Stop> {
    if args.len() != 4 {
        return Err(Stop::Unsupported(
            "a quad of other than four fragments".into(),
        ));
    }
    let comps = args
        .iter()
        .map(Value::components)
        .collect::<Result<Vec<_>, _>>()?;
    let vector = matches!(args[lane], Value::Vector(_));
    let n = comps[lane].len();
    if comps.iter().any(|c| c.len() != n) {
        return Err(Stop::Unsupported(
            "a derivative of values of unequal sizes".into(),
        ));
    }
    let out = (0..n)
        .map(|c| {
            let q = |l: usize| comps[l][c].float();
            let [tl, tr, bl, br] = [q(0)?, q(1)?, q(2)?, q(3)?];
            let rows = [tr - tl, br - bl];
            let columns = [bl - tl, br - tr];
            let pick = |pair: [Bounded; 2], own: usize| match ctrl {
                DerivativeControl::Fine => pair[own],
                DerivativeControl::Coarse | DerivativeControl::None => hull(pair[0], pair[1]),
            };
            let dx = pick(rows, lane / 2);
            let dy = pick(columns, lane % 2);
            Ok(Sc::F(match axis {
                DerivativeAxis::X => dx,
                DerivativeAxis::Y => dy,
                DerivativeAxis::Width => magnitude(dx) + magnitude(dy),
            }))
        })
        .collect::<Result<Vec<_>, Stop>>()?;
    Ok(Value::of(out, vector))
}

/// The smallest value and bound that hold both.
fn hull(a: Bounded, b: Bounded) -> Bounded {
    let lo = (a.v - a.e).min(b.v - b.e);
    let hi = (a.v + a.e).max(b.v + b.e);
    Bounded::spanning(lo, hi)
}

/// `|x|`: exact, so the bound is the operand's.
fn magnitude(x: Bounded) -> Bounded {
    Bounded::new(x.v.abs(), x.e)
}
