//! Meshes generated with a tessellation parameter, in f64 with analytic
//! normals: UV sphere, torus, plane grid, cube, the Utah teapot (Newell's 32
//! bicubic Bézier patches, normals from the patch derivatives), and OBJ files.

use std::f64::consts::{PI, TAU};
use std::path::PathBuf;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::diag::{Diagnostic, Location};
use crate::source::SourceFile;

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum MeshSpec {
    Sphere {
        #[serde(default = "one")]
        radius: f64,
        #[serde(default = "sixty_four")]
        segments: u32,
        #[serde(default = "thirty_two")]
        rings: u32,
    },
    Torus {
        #[serde(default = "one")]
        major: f64,
        #[serde(default = "minor")]
        minor: f64,
        #[serde(default = "sixty_four")]
        segments: u32,
        #[serde(default = "thirty_two")]
        sides: u32,
    },
    /// A grid in the xy plane facing +z.
    Plane {
        #[serde(default = "two")]
        size: f64,
        #[serde(default = "one_u")]
        subdivisions: u32,
    },
    Cube {
        #[serde(default = "two")]
        size: f64,
    },
    /// Newell's teapot, y up, centred on its height; each patch edge is cut
    /// into `tessellation` segments.
    Teapot {
        #[serde(default = "ten")]
        tessellation: u32,
    },
    /// A Wavefront OBJ file (path relative to the scene file's directory, or absolute).
    Obj { path: String },
}

fn one() -> f64 {
    1.0
}
fn two() -> f64 {
    2.0
}
fn minor() -> f64 {
    0.4
}
fn one_u() -> u32 {
    1
}
fn ten() -> u32 {
    10
}
fn thirty_two() -> u32 {
    32
}
fn sixty_four() -> u32 {
    64
}

/// `0 < x < inf`, false for NaN (which scene files can hold).
fn positive(x: f64) -> bool {
    x > 0.0 && x.is_finite()
}

/// Triangles with per-vertex normals.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<DVec3>,
    pub normals: Vec<DVec3>,
    /// `(u, v, 0)` per vertex, for the meshes that have texture
    /// coordinates (sphere, plane); empty for the others.
    pub texcoords: Vec<DVec3>,
    pub indices: Vec<u32>,
}

/// The largest buffer a draw may bind: wgpu's default `max_buffer_size`,
/// what the device is opened with and what every WebGPU device offers.
/// A generated mesh is held to it before it is built, so that a huge
/// tessellation is refused at once rather than after gigabytes of work.
pub const MAX_BUFFER_BYTES: u64 = 1 << 28;

/// Whether a grid of (a + 1)(b + 1) vertices and 2ab triangles fits: its
/// widest vertex stream (a `vec4`, 16 bytes a vertex) and its index buffer
/// (12 bytes a triangle) each within [`MAX_BUFFER_BYTES`]. In u64, where
/// `a + 1` cannot wrap.
fn grid_fits(a: u32, b: u32) -> bool {
    let (a, b) = (u64::from(a), u64::from(b));
    (a + 1) * (b + 1) * 16 <= MAX_BUFFER_BYTES && 2 * a * b * 12 <= MAX_BUFFER_BYTES
}

/// What [`grid_fits`] asks, in the words of a message.
const LIMIT: &str = "vertex and index buffers within the 268435456 bytes (max_buffer_size) \
                     of a WebGPU device: 16 bytes a vertex, 12 a triangle";

impl MeshSpec {
    /// `at`: where the scene's `[mesh]` table is.
    pub fn validate(&self, _src: &SourceFile, at: Location) -> Result<(), Diagnostic> {
        let bad = |msg: String| {
            Err(Diagnostic::error(
                crate::diag::Code::SceneRange,
                format!("mesh: {msg}"),
                at.clone(),
            ))
        };
        match self {
            MeshSpec::Sphere {
                radius,
                segments,
                rings,
            } => {
                if !positive(*radius)
                    || *segments < 3
                    || *rings < 2
                    || !grid_fits(*segments, *rings)
                {
                    return bad(format!(
                        "sphere needs a finite radius > 0, segments >= 3, rings >= 2 and \
                        {LIMIT}"
                    ));
                }
            }
            MeshSpec::Torus {
                major,
                minor,
                segments,
                sides,
            } => {
                if !(positive(*major) && positive(*minor))
                    || *segments < 3
                    || *sides < 3
                    || !grid_fits(*segments, *sides)
                {
                    return bad(format!(
                        "torus needs finite major, minor > 0, segments, sides >= 3 and \
                         {LIMIT}"
                    ));
                }
            }
            MeshSpec::Plane { size, subdivisions } => {
                if !positive(*size)
                    || *subdivisions == 0
                    || !grid_fits(*subdivisions, *subdivisions)
                {
                    return bad(format!(
                        "plane needs a finite size > 0, subdivisions >= 1 and \
                         {LIMIT}"
                    ));
                }
            }
            MeshSpec::Cube { size } => {
                if !positive(*size) {
                    return bad("cube needs a finite size > 0".into());
                }
            }
            MeshSpec::Teapot { tessellation } => {
                if *tessellation == 0 || *tessellation > 256 {
                    return bad(format!(
                        "teapot tessellation {tessellation} is outside 1..=256"
                    ));
                }
            }
            MeshSpec::Obj { .. } => {}
        }
        Ok(())
    }

    /// Builds the mesh. `base` is the scene file's directory (for OBJ paths).
    pub fn build(&self, base: &std::path::Path) -> Result<Mesh, String> {
        Ok(match *self {
            MeshSpec::Sphere {
                radius,
                segments,
                rings,
            } => sphere(radius, segments, rings),
            MeshSpec::Torus {
                major,
                minor,
                segments,
                sides,
            } => torus(major, minor, segments, sides),
            MeshSpec::Plane { size, subdivisions } => plane(size, subdivisions),
            MeshSpec::Cube { size } => cube(size),
            MeshSpec::Teapot { tessellation } => teapot(tessellation),
            MeshSpec::Obj { ref path } => {
                let p = PathBuf::from(path);
                obj(&if p.is_absolute() { p } else { base.join(p) })?
            }
        })
    }
}

/// Indices of a (cols+1) x (rows+1) vertex grid, two triangles per cell.
fn grid_indices(cols: u32, rows: u32, first: u32, out: &mut Vec<u32>) {
    let w = cols + 1;
    for r in 0..rows {
        for c in 0..cols {
            let a = first + r * w + c;
            let (b, d, e) = (a + 1, a + w, a + w + 1);
            out.extend([a, d, b, b, d, e]);
        }
    }
}

pub fn sphere(radius: f64, segments: u32, rings: u32) -> Mesh {
    let mut m = Mesh::default();
    for r in 0..=rings {
        let theta = PI * f64::from(r) / f64::from(rings);
        for s in 0..=segments {
            let phi = TAU * f64::from(s) / f64::from(segments);
            let n = DVec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                -theta.sin() * phi.sin(),
            );
            m.positions.push(n * radius);
            m.normals.push(n);
            // u around the axis, v from the north pole (GL's convention
            // for gluSphere, t flipped so the image is upright).
            m.texcoords.push(DVec3::new(
                f64::from(s) / f64::from(segments),
                f64::from(r) / f64::from(rings),
                0.0,
            ));
        }
    }
    grid_indices(segments, rings, 0, &mut m.indices);
    m
}

pub fn torus(major: f64, minor: f64, segments: u32, sides: u32) -> Mesh {
    let mut m = Mesh::default();
    for i in 0..=sides {
        let v = TAU * f64::from(i) / f64::from(sides);
        for j in 0..=segments {
            let u = TAU * f64::from(j) / f64::from(segments);
            let n = DVec3::new(v.cos() * u.cos(), v.sin(), -v.cos() * u.sin());
            let centre = DVec3::new(u.cos(), 0.0, -u.sin()) * major;
            m.positions.push(centre + n * minor);
            m.normals.push(n);
        }
    }
    grid_indices(segments, sides, 0, &mut m.indices);
    m
}

pub fn plane(size: f64, subdivisions: u32) -> Mesh {
    let mut m = Mesh::default();
    let n = f64::from(subdivisions);
    for r in 0..=subdivisions {
        for c in 0..=subdivisions {
            let x = (f64::from(c) / n - 0.5) * size;
            let y = (0.5 - f64::from(r) / n) * size;
            m.positions.push(DVec3::new(x, y, 0.0));
            m.normals.push(DVec3::Z);
            m.texcoords
                .push(DVec3::new(f64::from(c) / n, f64::from(r) / n, 0.0));
        }
    }
    grid_indices(subdivisions, subdivisions, 0, &mut m.indices);
    m
}

pub fn cube(size: f64) -> Mesh {
    let mut m = Mesh::default();
    let h = size / 2.0;
    for axis in [
        DVec3::X,
        DVec3::NEG_X,
        DVec3::Y,
        DVec3::NEG_Y,
        DVec3::Z,
        DVec3::NEG_Z,
    ] {
        // Two tangents with t1 x t2 = axis, so faces wind counter-clockwise.
        let t1 = if axis.x.abs() > 0.5 {
            DVec3::Y
        } else {
            DVec3::X
        };
        let t2 = axis.cross(t1);
        let first = m.positions.len() as u32;
        for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
            m.positions.push((axis + t1 * a + t2 * b) * h);
            m.normals.push(axis);
        }
        m.indices
            .extend([first, first + 1, first + 2, first + 2, first + 1, first + 3]);
    }
    m
}

const TEAPOT_DATA: &str = include_str!("teapot.dat");

/// The 32 patches (16 control points each, rows of 4) in the data's z-up frame.
pub fn teapot_patches() -> Vec<[DVec3; 16]> {
    let lines: Vec<&str> = TEAPOT_DATA
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .collect();
    let nums = |l: &str| -> Vec<f64> {
        l.split_whitespace()
            .map(|x| x.parse().expect("teapot.dat is well-formed"))
            .collect()
    };
    let points: Vec<DVec3> = lines[32..]
        .iter()
        .map(|l| {
            let v = nums(l);
            DVec3::new(v[0], v[1], v[2])
        })
        .collect();
    lines[..32]
        .iter()
        .map(|l| {
            let idx = nums(l);
            std::array::from_fn(|k| points[idx[k] as usize])
        })
        .collect()
}

fn bernstein(t: f64) -> [f64; 4] {
    let s = 1.0 - t;
    [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t]
}

fn bernstein_d(t: f64) -> [f64; 4] {
    let s = 1.0 - t;
    [
        -3.0 * s * s,
        3.0 * s * s - 6.0 * t * s,
        6.0 * t * s - 3.0 * t * t,
        3.0 * t * t,
    ]
}

/// Position and the two partial derivatives of a bicubic patch.
pub fn eval_patch(p: &[DVec3; 16], u: f64, v: f64) -> (DVec3, DVec3, DVec3) {
    let (bu, bv, du, dv) = (bernstein(u), bernstein(v), bernstein_d(u), bernstein_d(v));
    let mut pos = DVec3::ZERO;
    let mut pu = DVec3::ZERO;
    let mut pv = DVec3::ZERO;
    for i in 0..4 {
        for j in 0..4 {
            let c = p[i * 4 + j];
            pos += c * (bu[i] * bv[j]);
            pu += c * (du[i] * bv[j]);
            pv += c * (bu[i] * dv[j]);
        }
    }
    (pos, pu, pv)
}

/// The outward normal at (u, v). Rows run down the body and columns
/// clockwise seen from above, so `pv x pu` points out. At the lid's and the
/// bottom's centre one derivative vanishes: step inside the patch.
pub fn patch_normal(p: &[DVec3; 16], u: f64, v: f64) -> DVec3 {
    let (_, pu, pv) = eval_patch(p, u, v);
    let n = pv.cross(pu);
    if n.length() > 1e-9 {
        return n.normalize();
    }
    let e = 1e-4;
    let (uu, vv) = (
        if u < 0.5 { u + e } else { u - e },
        if v < 0.5 { v + e } else { v - e },
    );
    let (_, pu, pv) = eval_patch(p, uu, vv);
    pv.cross(pu).normalize_or_zero()
}

/// z-up data to y-up, centred on the height (the data spans z in [0, 3.15]).
fn y_up(v: DVec3) -> DVec3 {
    DVec3::new(v.x, v.z, -v.y)
}

pub fn teapot(tessellation: u32) -> Mesh {
    let mut m = Mesh::default();
    let n = tessellation;
    let lift = DVec3::new(0.0, 3.15 / 2.0, 0.0);
    for p in teapot_patches() {
        let first = m.positions.len() as u32;
        for i in 0..=n {
            for j in 0..=n {
                let (u, v) = (f64::from(i) / f64::from(n), f64::from(j) / f64::from(n));
                let (pos, _, _) = eval_patch(&p, u, v);
                m.positions.push(y_up(pos) - lift);
                m.normals.push(y_up(patch_normal(&p, u, v)));
            }
        }
        grid_indices(n, n, first, &mut m.indices);
    }
    m
}

/// An OBJ file, triangulated; faces without normals get smooth averaged ones.
/// The largest OBJ file read (a mesh of millions of triangles is smaller).
const MAX_OBJ_BYTES: u64 = 256 << 20;

pub fn obj(path: &std::path::Path) -> Result<Mesh, String> {
    // Only a regular file of bounded size: `/dev/zero` would grow without
    // end, a FIFO would block forever.
    let meta = std::fs::metadata(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if !meta.is_file() {
        return Err(format!("{}: not a regular file", path.display()));
    }
    if meta.len() > MAX_OBJ_BYTES {
        return Err(format!(
            "{}: {} bytes, over the {MAX_OBJ_BYTES}-byte limit for an OBJ mesh",
            path.display(),
            meta.len()
        ));
    }
    let (models, _) = tobj::load_obj(
        path,
        &tobj::LoadOptions {
            triangulate: true,
            single_index: true,
            ..Default::default()
        },
    )
    .map_err(|e| format!("{}: cannot load OBJ: {e}", path.display()))?;
    let mut m = Mesh::default();
    for model in models {
        let mesh = model.mesh;
        let first = m.positions.len() as u32;
        let pos: Vec<DVec3> = mesh
            .positions
            .chunks_exact(3)
            .map(|c| DVec3::new(c[0].into(), c[1].into(), c[2].into()))
            .collect();
        let mut normals: Vec<DVec3> = mesh
            .normals
            .chunks_exact(3)
            .map(|c| DVec3::new(c[0].into(), c[1].into(), c[2].into()).normalize_or_zero())
            .collect();
        if normals.len() != pos.len() {
            normals = vec![DVec3::ZERO; pos.len()];
            for t in mesh.indices.chunks_exact(3) {
                let [a, b, c] = [t[0], t[1], t[2]].map(|i| i as usize);
                let face = (pos[b] - pos[a]).cross(pos[c] - pos[a]);
                for i in [a, b, c] {
                    normals[i] += face;
                }
            }
            normals.iter_mut().for_each(|n| *n = n.normalize_or_zero());
        }
        m.positions.extend(pos);
        m.normals.extend(normals);
        m.indices.extend(mesh.indices.iter().map(|i| first + i));
    }
    if m.indices.is_empty() {
        return Err(format!("{}: the OBJ file has no faces", path.display()));
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_normals_are_unit_and_radial() {
        let m = sphere(2.0, 16, 8);
        for (p, n) in m.positions.iter().zip(&m.normals) {
            assert!((n.length() - 1.0).abs() < 1e-12);
            assert!((*p - *n * 2.0).length() < 1e-12);
        }
        assert_eq!(m.indices.len(), 16 * 8 * 6);
    }

    #[test]
    fn teapot_has_32_patches_and_outward_normals() {
        let patches = teapot_patches();
        assert_eq!(patches.len(), 32);
        // Body (patches 4..8), at mid-height: the normal points away from the axis.
        for p in &patches[4..8] {
            let (pos, _, _) = eval_patch(p, 0.5, 0.5);
            let n = patch_normal(p, 0.5, 0.5);
            let radial = DVec3::new(pos.x, pos.y, 0.0).normalize();
            assert!(n.dot(radial) > 0.5, "body normal {n} at {pos}");
        }
        // The lid's knob top points up, the bottom points down (z up in the data).
        assert!(patch_normal(&patches[20], 0.0, 0.3).z > 0.9);
        assert!(patch_normal(&patches[28], 0.0, 0.3).z < -0.9);
        let m = teapot(4);
        assert!(m.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-9));
    }

    #[test]
    fn torus_normals_point_away_from_the_ring() {
        let m = torus(1.0, 0.25, 24, 12);
        for (p, n) in m.positions.iter().zip(&m.normals) {
            let ring = DVec3::new(p.x, 0.0, p.z).normalize();
            assert!(((*p - ring) / 0.25 - *n).length() < 1e-12);
        }
    }

    #[test]
    fn obj_without_normals_gets_face_normals() {
        let m = obj(std::path::Path::new("tests/fixtures/meshes/quad.obj")).unwrap();
        assert_eq!(m.indices.len(), 6);
        assert!(m.normals.iter().all(|n| (*n - DVec3::Z).length() < 1e-12));
        let e = obj(std::path::Path::new("tests/fixtures/meshes/none.obj")).unwrap_err();
        assert!(e.contains("tests/fixtures/meshes/none.obj"), "{e}");
    }

    #[test]
    fn plane_faces_plus_z() {
        let m = plane(2.0, 3);
        assert_eq!(m.positions.len(), 16);
        assert!(m.normals.iter().all(|n| *n == DVec3::Z));
    }

    #[test]
    fn cube_faces_wind_counter_clockwise_outward() {
        let m = cube(2.0);
        for t in m.indices.chunks(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| m.positions[i as usize]);
            let face = (b - a).cross(c - a).normalize();
            assert!((face - m.normals[t[0] as usize]).length() < 1e-12);
        }
    }
}
