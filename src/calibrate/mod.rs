//! `profile`: a device's function errors measured. Each probe shader is
//! drawn on the GPU over the hard ranges of `grid.rs` and evaluated by the
//! interpreter with the error bound its [`Profile`] implies; for each
//! function the largest error and its ratio to that bound are kept. A
//! ratio above 1 means the profile the bounds assume is wrong for the
//! device: the measurement a new device's profile starts from.

mod grid;
mod measure;

use serde::Serialize;

pub use measure::measure;

use crate::gpu::AdapterSummary;
use crate::interp::Profile;

/// The largest error one function made over its points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FunctionError {
    pub function: &'static str,
    /// Values judged (channels of cases).
    pub values: usize,
    /// The largest `|device - f64| / bound` over them.
    pub worst_ratio: f64,
    /// Where it was: the function's arguments, the device's value, the
    /// f64 value and the bound.
    pub worst_input: Vec<f32>,
    pub device: f32,
    pub exact: f64,
    pub bound: f64,
    /// The largest absolute and relative errors (to the f64 value) over
    /// every point, whichever point each was at.
    pub max_abs: f64,
    pub max_rel: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    pub adapter: AdapterSummary,
    /// The profile the bounds assumed.
    pub profile: Profile,
    pub functions: Vec<FunctionError>,
}

impl Calibration {
    /// Exit 1 where a function's error passed its bound.
    pub fn ok(&self) -> bool {
        self.functions.iter().all(|f| f.worst_ratio <= 1.0)
    }
}
