//! The sweep: which points are measured. Each point is a scene derived from
//! a base scene (the program, the mesh and the image size replaced), so
//! every point goes through the same loading, packing and drawing as
//! `render` and `check`.

use serde::Serialize;

/// How the reference of a reference point is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RefKind {
    /// f64 with the error bound, only the scene's effects (what `check` runs).
    Bounded,
    /// f64 with the error bound, every term of the model.
    BoundedFull,
    /// Plain f64, no bound.
    F64,
    /// Plain f32: what a correctly rounding device computes.
    F32,
}

/// What a point measures.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Subject {
    /// The GPU drawing the scene with `program`.
    Gpu { program: String },
    /// The CPU reference of the scene's program.
    Reference { reference: RefKind },
}

/// The mesh of a point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "lowercase", tag = "kind")]
pub enum MeshChoice {
    /// The base scene's sphere with `segments` (rings: half of them).
    Sphere { segments: u32 },
    /// Newell's teapot, each patch edge cut `tessellation` times.
    Teapot { tessellation: u32 },
}

impl MeshChoice {
    pub fn name(&self) -> String {
        match self {
            MeshChoice::Sphere { segments } => format!("sphere {segments}"),
            MeshChoice::Teapot { tessellation } => format!("teapot {tessellation}"),
        }
    }
}

/// The base scene a point derives from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Base {
    /// The directional-light scene (`--scene`, or the built-in one).
    Directional,
    /// The built-in spotlight scene.
    Spot,
    /// The built-in teapot scene (section 3.3's figure).
    Teapot,
    /// The directional scene with no specular colour: its effect set
    /// drops the specular term, which the full model still evaluates.
    Matte,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointSpec {
    /// The question a group of points answers.
    pub group: &'static str,
    pub label: String,
    #[serde(flatten)]
    pub subject: Subject,
    pub base: Base,
    pub mesh: MeshChoice,
    pub size: u32,
}

fn gpu(group: &'static str, program: &str, base: Base, mesh: MeshChoice, size: u32) -> PointSpec {
    PointSpec {
        group,
        label: format!("{program} {} {size}", mesh.name()),
        subject: Subject::Gpu {
            program: program.to_string(),
        },
        base,
        mesh,
        size,
    }
}

/// The programs of the shading frequencies, one lighting model.
pub const FLAT: &str = "blinn-phong-flat";
pub const GOURAUD: &str = "blinn-phong-gouraud-fixed";
pub const PHONG: &str = "phong-directional";

/// The built-in sweep.
pub fn default_sweep() -> Vec<PointSpec> {
    let mut out = Vec::new();
    let sphere = |segments| MeshChoice::Sphere { segments };
    for p in [FLAT, GOURAUD, PHONG] {
        for s in [8, 16, 32, 64, 128, 256, 512] {
            out.push(gpu(
                "shading x tessellation",
                p,
                Base::Directional,
                sphere(s),
                512,
            ));
        }
    }
    for p in [GOURAUD, PHONG] {
        for size in [256, 1024] {
            out.push(gpu("image size", p, Base::Directional, sphere(64), size));
        }
    }
    for p in [GOURAUD, PHONG] {
        for t in [2, 4, 8, 16] {
            let mesh = MeshChoice::Teapot { tessellation: t };
            out.push(gpu("teapot", p, Base::Teapot, mesh, 512));
        }
    }
    for r in [
        RefKind::Bounded,
        RefKind::BoundedFull,
        RefKind::F64,
        RefKind::F32,
    ] {
        let label = format!("reference {} ({PHONG} matte sphere 64 512)", kebab(r));
        out.push(PointSpec {
            group: "reference",
            label,
            subject: Subject::Reference { reference: r },
            base: Base::Matte,
            mesh: sphere(64),
            size: 512,
        });
    }
    for p in ["spotlight", "spotlight-cosine"] {
        out.push(gpu("spot cutoff", p, Base::Spot, sphere(96), 512));
    }
    out
}

pub fn kebab(r: RefKind) -> String {
    serde_json::to_value(r)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// The built-in base scenes (the corpus scenes of the sphere).
pub const DIRECTIONAL_SCENE: &str = include_str!("../../scenes/sphere-phong-directional.toml");
pub const SPOT_SCENE: &str = include_str!("../../scenes/sphere-spotlight.toml");
pub const TEAPOT_SCENE: &str = include_str!("../../scenes/fig-3.3-phong.toml");

/// The tessellation of the teapot's ideal image (per-pixel f64 reference).
pub const TEAPOT_IDEAL: u32 = 64;
