//! Drawing the probes and judging every channel against the bound the
//! interpreter derives from the profile.

use std::collections::BTreeMap;

use crate::diag::{Code, Diagnostic, Location};
use crate::gpu::Gpu;
use crate::interp::{self, FragmentCase, Outcome, Profile};
use crate::probe;
use crate::source::SourceFile;
use crate::Stage;

use super::grid::{probes, Probe};
use super::{Calibration, FunctionError};

/// Measures the device's function errors against `profile` (the one its
/// adapter name selects where `None`).
pub fn measure(gpu: &Gpu, profile: Option<Profile>) -> Result<Calibration, Vec<Diagnostic>> {
    let profile = profile.unwrap_or_else(|| Profile::for_adapter(&gpu.adapter.name));
    let mut worst: BTreeMap<&'static str, FunctionError> = BTreeMap::new();
    let probes = probes();
    for p in &probes {
        measure_probe(gpu, p, profile, &mut worst)?;
    }
    // In the order the probes name them.
    let mut order: Vec<&'static str> = Vec::new();
    for p in &probes {
        for c in p.channels.iter().filter(|c| !c.is_empty()) {
            if !order.contains(c) {
                order.push(c);
            }
        }
    }
    let functions = order.iter().filter_map(|f| worst.remove(f)).collect();
    Ok(Calibration {
        adapter: gpu.adapter.clone(),
        profile,
        functions,
    })
}

fn internal(p: &Probe, what: String) -> Vec<Diagnostic> {
    vec![Diagnostic::error(
        Code::ProfileInternal,
        what,
        Location::file(p.name),
    )]
}

fn measure_probe(
    gpu: &Gpu,
    p: &Probe,
    profile: Profile,
    worst: &mut BTreeMap<&'static str, FunctionError>,
) -> Result<(), Vec<Diagnostic>> {
    let src = SourceFile::new(p.name, p.glsl);
    let ported = crate::port::port_standalone(&src, Stage::Fragment, Default::default())?;
    let t = crate::translate::translate(&ported)?;
    let device = probe::probe_fragments(gpu, &t.module, &ported.inputs, &[], &p.cases, None)
        .map_err(|e| {
            vec![Diagnostic::error(
                Code::GpuProbe,
                e.to_string(),
                Location::file(p.name),
            )]
        })?;
    let eval = interp::Stage::new(&t.module, naga::ShaderStage::Fragment, &[], profile)
        .map_err(|e| internal(p, format!("the interpreter cannot run the probe: {e:?}")))?;
    for (i, case) in p.cases.iter().enumerate() {
        let located: Vec<(u32, Vec<f32>)> = ported
            .inputs
            .iter()
            .zip(case)
            .map(|(v, x)| (v.location, x.clone()))
            .collect();
        let (x, y) = probe::fragment_pixel(i, p.cases.len());
        let out = eval.fragment(&FragmentCase {
            inputs: &located,
            frag_coord: [x as f32 + 0.5, y as f32 + 0.5, 0.5, 1.0],
        });
        let Outcome::Values { outputs, .. } = &out else {
            return Err(internal(
                p,
                format!("case {i} {case:?} gives no value: {out:?}"),
            ));
        };
        let Some(d) = device[i] else {
            return Err(internal(p, format!("case {i} {case:?} was not drawn")));
        };
        for (c, function) in p.channels.iter().enumerate() {
            if function.is_empty() {
                continue;
            }
            let b = outputs[0].value[c];
            let all = case.concat();
            let input: Vec<f32> = p.arguments[c].iter().map(|k| all[*k]).collect();
            judge(worst, function, &input, d[c], b.v, b.e);
        }
    }
    Ok(())
}

fn judge(
    worst: &mut BTreeMap<&'static str, FunctionError>,
    function: &'static str,
    input: &[f32],
    device: f32,
    exact: f64,
    bound: f64,
) {
    let err = (f64::from(device) - exact).abs();
    // A value the bound says is exact must be: any error is infinitely
    // over it.
    let ratio = match (err, bound) {
        (0.0, _) => 0.0,
        (e, b) if b > 0.0 => e / b,
        _ => f64::INFINITY,
    };
    let w = worst.entry(function).or_insert_with(|| FunctionError {
        function,
        values: 0,
        worst_ratio: -1.0,
        worst_input: Vec::new(),
        device,
        exact,
        bound,
        max_abs: 0.0,
        max_rel: 0.0,
    });
    w.values += 1;
    w.max_abs = w.max_abs.max(err);
    if exact != 0.0 {
        w.max_rel = w.max_rel.max(err / exact.abs());
    }
    // A value that is not a number (device or f64) ranks above everything.
    let ratio = if ratio.is_nan() { f64::INFINITY } else { ratio };
    if ratio > w.worst_ratio {
        w.worst_ratio = ratio;
        w.worst_input = input.to_vec();
        w.device = device;
        w.exact = exact;
        w.bound = bound;
    }
}
