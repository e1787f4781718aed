//! One case judged: the device's value against the evaluation's value and
//! bound, component by component, and the tally of a stage's cases.

use serde::Serialize;

use crate::interp::{Bounded, Outcome};
use crate::port::PortedVar;

/// A case's inputs by name, as drawn.
#[derive(Debug, Clone, Serialize)]
pub struct Input {
    pub name: String,
    pub value: Vec<f32>,
}

/// One judged component: what the evaluation says, what the device gave.
#[derive(Debug, Clone, Serialize)]
pub struct Sample {
    pub case: usize,
    pub inputs: Vec<Input>,
    /// Which output component (0-3); `None` where the whole case differs
    /// (one side discarded).
    pub component: Option<usize>,
    pub expected: f64,
    pub bound: f64,
    /// `None`: the device drew nothing for the case.
    pub device: Option<f32>,
    /// |device - expected| / bound (infinite where the bound is 0 and the
    /// two differ, or one side discarded).
    pub ratio: f64,
    pub why: String,
}

/// The cases of one stage, by class.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Tally {
    pub passed: usize,
    pub mismatched: usize,
    pub unstable: usize,
    pub ambiguous: usize,
    /// Of the passed: discarded on both sides.
    pub discarded: usize,
    /// The first few mismatches.
    pub mismatches: Vec<Sample>,
    /// The judged component nearest its bound, passed or not.
    pub worst: Option<Sample>,
    pub first_unstable: Option<String>,
    pub first_ambiguous: Option<String>,
    /// The stage writes nothing at location 0 (the probe's target).
    pub no_output: bool,
}

const KEPT: usize = 3;

/// Makes a [`Sample`] of the case being judged: (component, expected,
/// device, ratio, why).
type SampleFn<'a> = dyn Fn(Option<usize>, Bounded, Option<f32>, f64, &str) -> Sample + 'a;

fn inputs(vars: &[PortedVar], case: &[Vec<f32>]) -> Vec<Input> {
    vars.iter()
        .zip(case)
        .map(|(v, x)| Input {
            name: v.name.clone(),
            value: x.clone(),
        })
        .collect()
}

impl Tally {
    fn mismatch(&mut self, s: Sample) {
        self.mismatched += 1;
        if self.mismatches.len() < KEPT {
            self.mismatches.push(s.clone());
        }
        self.keep_worst(s);
    }

    fn keep_worst(&mut self, s: Sample) {
        if self.worst.as_ref().is_none_or(|w| s.ratio > w.ratio) {
            self.worst = Some(s);
        }
    }

    fn unstable(&mut self, why: &str) {
        self.unstable += 1;
        self.first_unstable.get_or_insert_with(|| why.to_string());
    }

    /// Judges case `index` (its inputs `case`, named by `vars`) on the
    /// first `channels` components the other side wrote.
    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &mut self,
        index: usize,
        outcome: &Outcome,
        device: Option<[f32; 4]>,
        channels: usize,
        vars: &[PortedVar],
        case: &[Vec<f32>],
    ) {
        let sample = |component, expected: Bounded, device, ratio, why: &str| Sample {
            case: index,
            inputs: inputs(vars, case),
            component,
            expected: expected.v,
            bound: expected.e,
            device,
            ratio,
            why: why.to_string(),
        };
        match outcome {
            Outcome::Unstable(why) => self.unstable(why),
            Outcome::Unsupported(_) => {}
            Outcome::Discarded => match device {
                None => {
                    self.passed += 1;
                    self.discarded += 1;
                }
                Some(d) => self.mismatch(sample(
                    None,
                    Bounded::default(),
                    Some(d[0]),
                    f64::INFINITY,
                    "the evaluation discards the fragment; the device drew it",
                )),
            },
            Outcome::Values { outputs, ambiguous } => {
                if let Some(why) = ambiguous {
                    self.ambiguous += 1;
                    self.first_ambiguous.get_or_insert_with(|| why.clone());
                    return;
                }
                let Some(out) = outputs.iter().find(|o| o.location == 0) else {
                    self.no_output = true;
                    return;
                };
                let Some(d) = device else {
                    let first = out.value.first().copied().unwrap_or_default();
                    self.mismatch(sample(
                        None,
                        first,
                        None,
                        f64::INFINITY,
                        "the device discarded the fragment; the evaluation did not",
                    ));
                    return;
                };
                let n = out.value.len().min(channels);
                self.components(&out.value[..n], d, &sample);
            }
        }
    }

    fn components(&mut self, value: &[Bounded], d: [f32; 4], sample: &SampleFn) {
        let mut worst: Option<Sample> = None;
        for (c, b) in value.iter().enumerate().take(4) {
            if !b.e.is_finite() {
                self.unstable("an output's bound is infinite (an ill-conditioned value)");
                return;
            }
            let g = f64::from(d[c]);
            let diff = (g - b.v).abs();
            let ratio = if diff == 0.0 {
                0.0
            } else if b.e > 0.0 && g.is_finite() {
                diff / b.e
            } else {
                f64::INFINITY
            };
            if worst.as_ref().is_none_or(|w| ratio > w.ratio) {
                worst = Some(sample(Some(c), *b, Some(d[c]), ratio, "outside the bound"));
            }
        }
        let Some(w) = worst else { return };
        if w.ratio > 1.0 {
            self.mismatch(w);
        } else {
            self.passed += 1;
            self.keep_worst(Sample {
                why: "inside the bound".into(),
                ..w
            });
        }
    }
}
