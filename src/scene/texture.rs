//! Textures a scene binds to a program's samplers: a procedural
//! checkerboard or a PNG file, RGBA8 (UNORM, not sRGB: the texel values are
//! the numbers the file holds), one mip level, with the filter and wrap
//! mode of the sampler.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::diag::{Code, Diagnostic, Location};

/// The depth every texel of the probe's depth textures holds (white):
/// what the device, OpenGL and the IR's evaluation all sample.
pub const PROBE_DEPTH: f64 = 1.0;

/// The depth a draw that reads its depth buffer (a depth-only stage's
/// probe, on the device and on OpenGL) clears it to: a value no fragment
/// writes by chance, so a pixel still holding it drew nothing.
pub const DEPTH_SENTINEL: f32 = 0.987_654_3;

/// The largest texture side a scene may ask for.
pub const MAX_TEXTURE_SIDE: u32 = 4096;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Filter {
    #[default]
    Nearest,
    Linear,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Wrap {
    #[default]
    Repeat,
    ClampToEdge,
    MirrorRepeat,
}

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Checkerboard {
    /// Texels, `[width, height]`.
    pub size: [u32; 2],
    /// Squares along each side.
    pub squares: u32,
    /// The two colours, RGBA in [0, 1] (stored as 8-bit).
    pub colours: [[f64; 4]; 2],
}

/// `[[texture]]` of a scene.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TextureSpec {
    /// The sampler uniform it is bound to, as the shader names it.
    pub sampler: String,
    #[serde(default)]
    pub checkerboard: Option<Checkerboard>,
    /// A PNG file, relative to the scene file.
    #[serde(default)]
    pub file: Option<String>,
    /// Minification and magnification filter (one mip level).
    #[serde(default)]
    pub filter: Filter,
    /// Address mode of both coordinates.
    #[serde(default)]
    pub wrap: Wrap,
}

/// A texture's texels and its sampler state, as the GPU and the reference
/// both read it.
#[derive(Debug, Clone, PartialEq)]
pub struct TexImage {
    pub sampler: String,
    pub width: u32,
    pub height: u32,
    /// RGBA8, rows from `v = 0` (the first row uploaded).
    pub texels: Vec<u8>,
    pub filter: Filter,
    pub wrap: Wrap,
}

impl TexImage {
    /// Texel `(x, y)` as the shader reads it (UNORM: `k / 255`).
    pub fn texel(&self, x: u32, y: u32) -> [f64; 4] {
        let i = ((y * self.width + x) * 4) as usize;
        std::array::from_fn(|c| f64::from(self.texels[i + c]) / 255.0)
    }
}

impl TextureSpec {
    /// What is wrong with the table, if anything.
    pub fn check(&self) -> Result<(), String> {
        match (&self.checkerboard, &self.file) {
            (Some(_), Some(_)) => return Err("give `checkerboard` or `file`, not both".into()),
            (None, None) => return Err("give a `checkerboard` or a `file`".into()),
            _ => {}
        }
        if let Some(c) = &self.checkerboard {
            if c.size.iter().any(|s| *s == 0 || *s > MAX_TEXTURE_SIDE) {
                return Err(format!(
                    "checkerboard.size {:?} is outside 1..={MAX_TEXTURE_SIDE}",
                    c.size
                ));
            }
            if c.squares == 0 || c.squares > c.size[0].min(c.size[1]) {
                return Err(format!(
                    "checkerboard.squares {} is outside 1..={}",
                    c.squares,
                    c.size[0].min(c.size[1])
                ));
            }
            if let Some(x) = c
                .colours
                .iter()
                .flatten()
                .find(|x| !(0.0..=1.0).contains(*x))
            {
                return Err(format!("checkerboard.colours: {x} is outside [0, 1]"));
            }
        }
        Ok(())
    }

    /// The texels: generated, or read from the PNG next to `scene`.
    pub fn image(&self, scene: &Path) -> Result<TexImage, Diagnostic> {
        let (width, height, texels) = match (&self.checkerboard, &self.file) {
            (Some(c), _) => checkerboard(c),
            (None, Some(f)) => {
                let path = scene.parent().unwrap_or(Path::new("")).join(f);
                let (w, h, rgba) = read_png(&path).map_err(|(code, e)| {
                    Diagnostic::error(
                        code,
                        format!("texture `{}`: {e}", self.sampler),
                        Location::file(scene.display().to_string()),
                    )
                })?;
                (w, h, rgba)
            }
            (None, None) => unreachable!("checked when the scene was read"),
        };
        Ok(TexImage {
            sampler: self.sampler.clone(),
            width,
            height,
            texels,
            filter: self.filter,
            wrap: self.wrap,
        })
    }
}

/// The largest texture file read.
const MAX_TEXTURE_BYTES: u64 = 64 << 20;

/// A texture file's RGBA8 texels. Only a regular file of bounded size is
/// opened, and its size is read from the header before anything is
/// decoded, with the decoder's memory capped at what the largest
/// texture allowed takes: a huge or hostile file is refused, not decoded.
fn read_png(path: &Path) -> Result<(u32, u32, Vec<u8>), (Code, String)> {
    let io = |e: String| (Code::SceneIo, e);
    let bytes = crate::source::read_bounded(path, MAX_TEXTURE_BYTES).map_err(io)?;
    let name = path.display();
    let cannot = |e: image::ImageError| (Code::SceneIo, format!("cannot read {name}: {e}"));
    let reader = || {
        image::ImageReader::new(std::io::Cursor::new(&bytes))
            .with_guessed_format()
            .map_err(|e| io(format!("cannot read {name}: {e}")))
    };
    let (w, h) = reader()?.into_dimensions().map_err(cannot)?;
    if w > MAX_TEXTURE_SIDE || h > MAX_TEXTURE_SIDE {
        return Err((
            Code::SceneRange,
            format!("{name}: {w}x{h} is larger than {MAX_TEXTURE_SIDE} on a side"),
        ));
    }
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_TEXTURE_SIDE);
    limits.max_image_height = Some(MAX_TEXTURE_SIDE);
    // RGBA with 16 bits a channel at the largest side, and the 8-bit copy.
    limits.max_alloc = Some(u64::from(MAX_TEXTURE_SIDE).pow(2) * 8 * 2);
    let mut r = reader()?;
    r.limits(limits);
    let img = r.decode().map_err(cannot)?;
    let rgba = img.to_rgba8();
    Ok((w, h, rgba.into_raw()))
}

fn checkerboard(c: &Checkerboard) -> (u32, u32, Vec<u8>) {
    let [w, h] = c.size;
    let byte = |x: f64| (x * 255.0).round() as u8;
    let mut texels = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h {
        for x in 0..w {
            let square = (x * c.squares / w + y * c.squares / h) % 2;
            texels.extend(c.colours[square as usize].map(byte));
        }
    }
    (w, h, texels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_checkerboard_alternates_its_colours() {
        let c = Checkerboard {
            size: [4, 4],
            squares: 2,
            colours: [[1.0, 1.0, 1.0, 1.0], [0.0, 0.0, 0.0, 1.0]],
        };
        let (_, _, t) = checkerboard(&c);
        let at = |x: usize, y: usize| t[(y * 4 + x) * 4];
        assert_eq!((at(0, 0), at(1, 1), at(2, 0), at(2, 2)), (255, 255, 0, 255));
    }
}
