//! The images of a comparison, 8-bit RGB (opaque, as a GL window shows
//! them): the GPU image, the reference, an error heatmap (error relative to
//! the bound, log scale, legend drawn in) and a mask of the pixel classes.

use super::Class;

/// Rows of the four images, appended band by band.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Images {
    pub width: u32,
    pub height: u32,
    pub gpu: Vec<u8>,
    pub reference: Vec<u8>,
    pub heatmap: Vec<u8>,
    pub mask: Vec<u8>,
    /// Per-pixel values for the browsable report (`None` above
    /// `MAX_TABLE_PIXELS`).
    pub table: Option<PixelTable>,
}

/// Frames up to this many pixels keep a per-pixel table (about 65 bytes a
/// covered pixel), so that the report can show any pixel's values.
pub const MAX_TABLE_PIXELS: u32 = 1 << 20;

/// Values per pixel in [`PixelTable::values`]: GPU RGBA, reference RGBA,
/// bound RGBA, n.l, n.h, spot dot, the second frame's (OpenGL's) RGBA
/// (NaN where there is none).
pub const TABLE_STRIDE: usize = 19;

/// The values of every pixel either image covers, for the report.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PixelTable {
    /// Pixel index `y * width + x`.
    pub index: Vec<u32>,
    pub values: Vec<f32>,
    pub class: Vec<u8>,
}

/// A class as a byte of the table (the order of the report's legend).
pub fn class_code(c: Class) -> u8 {
    match c {
        Class::Background => 0,
        Class::Pass => 1,
        Class::Edge => 2,
        Class::Ambiguous => 3,
        Class::Unstable => 4,
        Class::Mismatch => 5,
        Class::Coverage => 6,
    }
}

/// The heatmap's log10(error / bound) range.
const LOG_LO: f64 = -4.0;
const LOG_HI: f64 = 1.0;

/// Mask colours, one per class (the README's legend).
pub fn class_colour(c: Class) -> [u8; 3] {
    match c {
        Class::Background => [0, 0, 0],
        Class::Pass => [60, 60, 60],
        Class::Edge => [40, 110, 255],
        Class::Ambiguous => [255, 220, 0],
        Class::Unstable => [255, 0, 255],
        Class::Mismatch => [255, 0, 0],
        Class::Coverage => [255, 140, 0],
    }
}

fn display(v: f64) -> u8 {
    if v.is_finite() {
        (v.clamp(0.0, 1.0) * 255.0).round() as u8
    } else {
        0
    }
}

/// Colour of an RGB value as GL's default framebuffer shows it; NaN and
/// infinities magenta.
fn shown(rgb: [f64; 3]) -> [u8; 3] {
    if rgb.iter().any(|c| !c.is_finite()) {
        [255, 0, 255]
    } else {
        rgb.map(display)
    }
}

/// A ramp from dark blue (far inside the bound) through green and yellow
/// (at the bound) to red (beyond it).
fn ramp(t: f64) -> [u8; 3] {
    let stops: [(f64, [f64; 3]); 5] = [
        (0.0, [10.0, 10.0, 80.0]),
        (0.4, [0.0, 120.0, 200.0]),
        (0.7, [0.0, 200.0, 80.0]),
        (0.8, [255.0, 230.0, 0.0]),
        (1.0, [255.0, 0.0, 0.0]),
    ];
    let t = t.clamp(0.0, 1.0);
    for w in stops.windows(2) {
        let ((t0, c0), (t1, c1)) = (w[0], w[1]);
        if t <= t1 {
            let k = (t - t0) / (t1 - t0);
            return std::array::from_fn(|i| (c0[i] + (c1[i] - c0[i]) * k).round() as u8);
        }
    }
    [255, 0, 0]
}

fn heat(ratio: f64) -> [u8; 3] {
    if ratio <= 0.0 {
        return ramp(0.0);
    }
    ramp((ratio.log10() - LOG_LO) / (LOG_HI - LOG_LO))
}

impl Images {
    pub fn new(width: u32, rows: u32) -> Self {
        let n = (width * rows * 3) as usize;
        Self {
            width,
            height: rows,
            gpu: vec![0; n],
            reference: vec![0; n],
            heatmap: vec![0; n],
            mask: vec![0; n],
            table: None,
        }
    }

    pub fn with_table(mut self, on: bool) -> Self {
        self.table = on.then(PixelTable::default);
        self
    }

    /// Records a pixel in the table (when the frame keeps one).
    pub fn record(
        &mut self,
        i: usize,
        gpu: [f32; 4],
        alt: Option<&crate::reference::Alt>,
        class: Class,
        second: Option<[f32; 4]>,
    ) {
        let Some(t) = self.table.as_mut() else {
            return;
        };
        t.index.push(i as u32);
        t.values.extend(gpu);
        match alt {
            Some(a) => {
                t.values.extend(a.value.map(|v| v as f32));
                t.values.extend(a.bound.map(|v| v as f32));
                t.values
                    .extend([a.terms.n_dot_l, a.terms.n_dot_h, a.terms.spot_dot].map(|v| v as f32));
            }
            None => t.values.extend([f32::NAN; 11]),
        }
        t.values.extend(second.unwrap_or([f32::NAN; 4]));
        t.class.push(class_code(class));
    }

    pub fn put(
        &mut self,
        i: usize,
        gpu: [f32; 4],
        reference: Option<[f64; 4]>,
        clear: [f32; 4],
        ratio: Option<f64>,
        class: Class,
    ) {
        let at = i * 3..i * 3 + 3;
        let g = shown([0, 1, 2].map(|c| f64::from(gpu[c])));
        let r = shown(
            reference.map_or([0, 1, 2].map(|c| f64::from(clear[c])), |v| {
                [v[0], v[1], v[2]]
            }),
        );
        let h = match (class, ratio) {
            (Class::Background, _) => [0, 0, 0],
            (Class::Mismatch | Class::Coverage, None) => [255, 0, 0],
            (_, Some(q)) => heat(q),
            (_, None) => [0, 0, 0],
        };
        self.gpu[at.clone()].copy_from_slice(&g);
        self.reference[at.clone()].copy_from_slice(&r);
        self.heatmap[at.clone()].copy_from_slice(&h);
        self.mask[at].copy_from_slice(&class_colour(class));
    }

    pub fn append(&mut self, o: Images) {
        if let (Some(all), Some(t)) = (self.table.as_mut(), o.table) {
            let offset = self.height * self.width;
            all.index.extend(t.index.iter().map(|i| i + offset));
            all.values.extend(t.values);
            all.class.extend(t.class);
        }
        self.height += o.height;
        self.gpu.extend(o.gpu);
        self.reference.extend(o.reference);
        self.heatmap.extend(o.heatmap);
        self.mask.extend(o.mask);
    }

    /// The heatmap with its legend below: the ramp from 1e-4 to 10 times
    /// the bound, ticks at each decade, labelled.
    pub fn heatmap_with_legend(&self) -> (u32, u32, Vec<u8>) {
        let w = self.width.max(120);
        let legend = 30;
        let h = self.height + legend;
        let mut out = vec![0u8; (w * h * 3) as usize];
        for y in 0..self.height {
            let src = (y * self.width * 3) as usize;
            let dst = (y * w * 3) as usize;
            out[dst..dst + (self.width * 3) as usize]
                .copy_from_slice(&self.heatmap[src..src + (self.width * 3) as usize]);
        }
        let (x0, x1) = (4, w - 4);
        let bar_y = self.height + 3;
        let mut set = |x: u32, y: u32, c: [u8; 3]| {
            if x < w && y < h {
                let i = ((y * w + x) * 3) as usize;
                out[i..i + 3].copy_from_slice(&c);
            }
        };
        for x in x0..x1 {
            let t = f64::from(x - x0) / f64::from(x1 - x0 - 1);
            for y in bar_y..bar_y + 8 {
                set(x, y, ramp(t));
            }
        }
        let decades = (LOG_HI - LOG_LO) as i32;
        for d in 0..=decades {
            let x = x0 + ((f64::from(d) / f64::from(decades)) * f64::from(x1 - x0 - 1)) as u32;
            for y in bar_y + 8..bar_y + 11 {
                set(x, y, [255, 255, 255]);
            }
            let label = match LOG_LO as i32 + d {
                0 => "1".to_string(),
                1 => "10".to_string(),
                e => format!("1e{e}"),
            };
            let lw = label.len() as u32 * 4;
            let lx = x.saturating_sub(lw / 2).min(w.saturating_sub(lw));
            draw_text(&mut set, lx, bar_y + 13, &label);
        }
        (w, h, out)
    }
}

/// 3x5 glyphs of the characters the legend uses.
fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 3, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        'e' => [0, 7, 7, 4, 7],
        '-' => [0, 0, 7, 0, 0],
        _ => [0; 5],
    }
}

fn draw_text(set: &mut impl FnMut(u32, u32, [u8; 3]), x: u32, y: u32, s: &str) {
    for (i, c) in s.chars().enumerate() {
        let g = glyph(c);
        for (row, bits) in g.iter().enumerate() {
            for col in 0..3 {
                if bits >> (2 - col) & 1 == 1 {
                    set(x + i as u32 * 4 + col, y + row as u32, [255, 255, 255]);
                }
            }
        }
    }
}

/// PNG bytes of an RGB8 image.
pub fn png(width: u32, height: u32, rgb: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    let enc = image::codecs::png::PngEncoder::new(&mut out);
    image::ImageEncoder::write_image(enc, rgb, width, height, image::ExtendedColorType::Rgb8)
        .expect("encoding to memory");
    out
}
