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
    /// The other implementation's value of the same component, where it
    /// drew the case: OpenGL's in a sample of the device, the device's in
    /// a sample of OpenGL (so a report shows all three values).
    pub other: Option<f32>,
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
    /// Of the passed vertex cases: clipped on both sides (only whether
    /// the point was drawn was compared).
    pub clipped: usize,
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

/// The case being judged, to make its samples.
struct Maker<'a> {
    index: usize,
    vars: &'a [PortedVar],
    case: &'a [Vec<f32>],
}

impl Maker<'_> {
    fn make(
        &self,
        component: Option<usize>,
        expected: Bounded,
        device: Option<f32>,
        ratio: f64,
        why: &str,
    ) -> Sample {
        Sample {
            case: self.index,
            inputs: inputs(self.vars, self.case),
            component,
            expected: expected.v,
            bound: expected.e,
            device,
            ratio,
            why: why.to_string(),
            other: None,
        }
    }
}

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
    /// Records, in the samples kept of case `index`, what the other
    /// implementation drew for it (`None`: nothing).
    pub fn other_side(&mut self, index: usize, other: Option<[f32; 4]>) {
        for s in self.mismatches.iter_mut().chain(self.worst.as_mut()) {
            if s.case == index {
                s.other = other.map(|o| o[s.component.unwrap_or(0)]);
            }
        }
    }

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
        let sample = Maker { index, vars, case };
        let sample = |component, expected, device, ratio, why: &str| {
            sample.make(component, expected, device, ratio, why)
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
            Outcome::Values {
                outputs, ambiguous, ..
            } => {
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
        match worst_component(value, d, sample) {
            Err(why) => self.unstable(why),
            Ok(Some(w)) => self.settle(w),
            Ok(None) => {}
        }
    }

    /// A case whose worst component is `w`: passed inside its bound.
    fn settle(&mut self, w: Sample) {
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

    /// Judges vertex case `index`: where the evaluation's position puts
    /// its point (drawn, clipped, or within its bound of a clip plane),
    /// and each output the device read back there (`device[k]` is output
    /// `outputs[k]`'s: its location, its components, and the relative
    /// error of reading it back through the probe's fragment stage).
    #[allow(clippy::too_many_arguments)]
    pub fn add_vertex(
        &mut self,
        index: usize,
        outcome: &Outcome,
        device: &[Option<[f32; 4]>],
        locations: &[(u32, usize, f64)],
        vars: &[PortedVar],
        case: &[Vec<f32>],
    ) {
        let sample = Maker { index, vars, case };
        let sample = |component, expected, device, ratio, why: &str| {
            sample.make(component, expected, device, ratio, why)
        };
        let (outputs, position) = match outcome {
            Outcome::Unstable(why) => return self.unstable(why),
            Outcome::Unsupported(_) | Outcome::Discarded => return,
            Outcome::Values {
                ambiguous: Some(why),
                ..
            } => {
                self.ambiguous += 1;
                self.first_ambiguous.get_or_insert_with(|| why.clone());
                return;
            }
            Outcome::Values {
                outputs, position, ..
            } => (outputs, position),
        };
        let Some(p) = position else {
            return self.unstable("the stage writes no position");
        };
        match clip(p) {
            Clip::Either => {
                self.ambiguous += 1;
                self.first_ambiguous
                    .get_or_insert_with(|| "a point within its bound of a clip plane".into());
            }
            Clip::Clipped => match device.iter().flatten().next() {
                None => {
                    self.passed += 1;
                    self.clipped += 1;
                }
                Some(d) => self.mismatch(sample(
                    None,
                    Bounded::default(),
                    Some(d[0]),
                    f64::INFINITY,
                    "the device drew a point the evaluation clips",
                )),
            },
            Clip::Drawn => {
                let mut worst: Option<Sample> = None;
                for ((location, channels, readback), d) in locations.iter().zip(device) {
                    let Some(out) = outputs.iter().find(|o| o.location == *location) else {
                        continue;
                    };
                    let Some(d) = d else {
                        return self.mismatch(sample(
                            None,
                            out.value.first().copied().unwrap_or_default(),
                            None,
                            f64::INFINITY,
                            "the device clipped a point the evaluation draws",
                        ));
                    };
                    let n = out.value.len().min(*channels);
                    let read: Vec<Bounded> = out.value[..n]
                        .iter()
                        .map(|b| Bounded::new(b.v, b.e + readback * b.v.abs()))
                        .collect();
                    match worst_component(&read, *d, &sample) {
                        Err(why) => return self.unstable(why),
                        Ok(Some(w)) if worst.as_ref().is_none_or(|x| w.ratio > x.ratio) => {
                            worst = Some(w)
                        }
                        Ok(_) => {}
                    }
                }
                match worst {
                    Some(w) => self.settle(w),
                    None => self.passed += 1,
                }
            }
        }
    }
}

/// The relative error of a vertex output read back through the vertex
/// probe's fragment stage, by its interpolation: a point's varying is
/// still interpolated as the pipeline says (lavapipe: a plane equation of
/// `v / w`, another of `1 / w`, each [`PLANE_K`] half-ULPs, then a divide
/// and a product, correctly rounded); `flat` reads it exactly.
pub fn readback(qualifiers: &[String], integer: bool) -> f64 {
    use crate::reference::num::U;
    use crate::reference::raster::PLANE_K;
    if integer || qualifiers.iter().any(|q| q == "flat") {
        0.0
    } else if qualifiers.iter().any(|q| q == "noperspective") {
        PLANE_K * U
    } else {
        (2.0 * PLANE_K + 2.0) * U
    }
}

/// Where a point lands against Vulkan's clip volume (-w <= x, y <= w,
/// 0 <= z <= w).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clip {
    Drawn,
    Clipped,
    Either,
}

///
/// The probe's 1x1 viewport also decides: the point covers its pixel's
/// centre only if its window position, snapped to lavapipe's 8 sub-pixel
/// bits, lies inside the viewport, so within [`EDGE_MARGIN`] sub-pixel
/// units of its side (`|x / w|` near 1) either may happen.
pub fn clip(p: &[Bounded]) -> Clip {
    use crate::reference::raster::EDGE_MARGIN;
    let [x, y, z, w] = [0, 1, 2, 3].map(|i| p.get(i).copied().unwrap_or_default());
    // A viewport side is 256 sub-pixel units from the other, 2 in NDC.
    let side = 2.0 * EDGE_MARGIN / 256.0 * w.v.abs();
    // A value and its copy (`gl_Position = p.xyww`) are equal on the
    // device too: their difference is exactly 0.
    let minus = |a: Bounded, b: Bounded| if a == b { Bounded::default() } else { a - b };
    let planes = [
        (minus(w, x), side),
        (w + x, side),
        (minus(w, y), side),
        (w + y, side),
        (z, 0.0),
        (minus(w, z), 0.0),
        (w, 0.0),
    ];
    // Depth's planes are inclusive: exactly on one is inside.
    let inside =
        |(d, m): &(Bounded, f64)| d.v - d.e - m > 0.0 || (*m == 0.0 && d.e == 0.0 && d.v >= 0.0);
    if planes.iter().any(|(d, m)| d.v + d.e + m < 0.0) {
        Clip::Clipped
    } else if planes[..6].iter().all(inside) && w.v - w.e > 0.0 {
        Clip::Drawn
    } else {
        Clip::Either
    }
}

/// The component farthest out of its bound; `Err` where a bound is
/// infinite.
fn worst_component(
    value: &[Bounded],
    d: [f32; 4],
    sample: &SampleFn,
) -> Result<Option<Sample>, &'static str> {
    let mut worst: Option<Sample> = None;
    for (c, b) in value.iter().enumerate().take(4) {
        if !b.e.is_finite() {
            return Err("an output's bound is infinite (an ill-conditioned value)");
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
    Ok(worst)
}
