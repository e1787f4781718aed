//! The trade-off plot: 99th-percentile error against time, log-log, one colour per
//! program, the Pareto front of each group drawn through its points.
//! SVG text needs no fonts on this machine (the viewer renders it).

use plotters::prelude::*;

use super::{PointResult, Subject};

const COLOURS: [RGBColor; 6] = [
    RGBColor(213, 94, 0),
    RGBColor(0, 114, 178),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

/// The series a point belongs to: its program (GPU) or "reference".
fn series(r: &PointResult) -> String {
    match &r.spec.subject {
        Subject::Gpu { program } => format!("{program}, {}", r.spec.group),
        Subject::Reference { .. } => "CPU reference (its own time)".to_string(),
    }
}

/// The x of a point: GPU time, or the reference's time for reference points.
fn time(r: &PointResult) -> f64 {
    r.gpu_ms.map_or(r.reference_ms.median, |t| t.median)
}

/// Errors below this are drawn on it (a log axis has no 0).
const FLOOR: f64 = 1e-7;

/// The SVG text of the plot of the shading-frequency x tessellation points
/// (all points when the sweep has none of them; the table has the rest).
pub fn plot_svg(all: &[PointResult], title: &str) -> Result<String, String> {
    let main: Vec<PointResult> = all
        .iter()
        .filter(|r| r.spec.group == "shading x tessellation")
        .cloned()
        .collect();
    let points: &[PointResult] = if main.is_empty() { all } else { &main };
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (1000, 640)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let ts: Vec<f64> = points.iter().map(time).collect();
        let es: Vec<f64> = points.iter().map(|r| r.error.p99.max(FLOOR)).collect();
        let (t0, t1) = bounds(&ts);
        let (e0, e1) = bounds(&es);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d((t0..t1).log_scale(), (e0..e1).log_scale())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("time per frame, ms (log)")
            .y_desc("99th-percentile error against the ideal image (log)")
            .draw()
            .map_err(|e| e.to_string())?;
        let mut seen: Vec<String> = Vec::new();
        for r in points {
            if !seen.contains(&series(r)) {
                seen.push(series(r));
            }
        }
        for (k, n) in seen.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let mine: Vec<&PointResult> = points.iter().filter(|r| &series(r) == n).collect();
            let xy: Vec<(f64, f64)> = mine
                .iter()
                .map(|r| (time(r), r.error.p99.max(FLOOR)))
                .collect();
            // The series in sweep order (coarse to fine), thin.
            chart
                .draw_series(LineSeries::new(xy.clone(), colour.mix(0.5).stroke_width(1)))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(
                    xy.iter()
                        .zip(mine.iter().map(|r| short(r)))
                        .map(|(&(x, y), l)| {
                            EmptyElement::at((x, y))
                                + Circle::new((0, 0), 4, colour.filled())
                                + Text::new(l, (6, -10), ("sans-serif", 11))
                        }),
                )
                .map_err(|e| e.to_string())?
                .label(n.clone())
                .legend(move |(x, y)| Circle::new((x, y), 4, colour.filled()));
        }
        // The Pareto front of the points: what no other point beats in both.
        let mut front: Vec<(f64, f64)> = points
            .iter()
            .filter(|r| r.pareto)
            .map(|r| (time(r), r.error.p99.max(FLOOR)))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        if front.len() > 1 {
            chart
                .draw_series(LineSeries::new(front, BLACK.stroke_width(3)))
                .map_err(|e| e.to_string())?
                .label("Pareto front")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x - 8, y), (x + 8, y)], BLACK.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// A point's label on the plot: what varies within its series.
fn short(r: &PointResult) -> String {
    match &r.spec.subject {
        Subject::Reference { reference } => super::sweep::kebab(*reference),
        Subject::Gpu { .. } => match r.spec.group {
            "image size" => format!("{} px", r.spec.size),
            _ => match r.spec.mesh {
                super::MeshChoice::Sphere { segments } => segments.to_string(),
                super::MeshChoice::Teapot { tessellation } => format!("t{tessellation}"),
            },
        },
    }
}

/// A log axis range around the values.
fn bounds(v: &[f64]) -> (f64, f64) {
    let lo = v
        .iter()
        .copied()
        .filter(|x| *x > 0.0)
        .fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(0.0, f64::max);
    if !lo.is_finite() || hi <= 0.0 {
        return (1e-3, 1.0);
    }
    (lo / 2.0, hi * 2.0)
}
