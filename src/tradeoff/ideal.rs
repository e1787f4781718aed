//! The ideal image of a scene: the exact lit surface, without tessellation
//! or interpolation, lit per pixel by the model's equations in f64. For a
//! sphere, the ray through each pixel centre hits the true sphere and is lit
//! with its true normal and position; for any other mesh, the per-pixel
//! (Phong) f64 reference on a much finer tessellation.

use glam::{DMat3, DVec3, DVec4};

use crate::model::{LightKind, LightingModel, Shading};
use crate::reference::shade::{self, Ctx, Frame, Terms};
use crate::reference::{Profile, RefError, Reference, Uniforms};
use crate::scene::effects::Effects;
use crate::scene::values::SceneValues;
use crate::scene::Mesh;

/// An image of optional colours (`None`: the background shows).
pub type Picture = Vec<Option<[f64; 4]>>;

/// The sphere's ideal image, ray-cast: `radius` in model space.
pub fn sphere(
    fx: &Effects,
    values: &SceneValues,
    radius: f64,
    (width, height): (u32, u32),
) -> Result<Picture, RefError> {
    let u = Uniforms::of(values)?;
    let m = &values.matrices;
    let inv = m.pvm.inverse();
    let frame = Frame::<f64>::new(&u, fx);
    let light = shade::shader::<f64>(fx);
    let normal: DMat3 = m.normal;
    let light_cam = |pos: DVec3| -> DVec3 {
        let l = &values.lights[0];
        match fx.light {
            LightKind::Directional => m.view.transform_vector3(l.direction),
            LightKind::Point | LightKind::Spot => m.view.transform_point3(l.position) - pos,
        }
    };
    let mut out = Vec::with_capacity((width * height) as usize);
    for py in 0..height {
        for px in 0..width {
            // The pixel centre in NDC (wgpu: y up, row 0 at the top, depth 0..1).
            let x = (f64::from(px) + 0.5) / f64::from(width) * 2.0 - 1.0;
            let y = 1.0 - (f64::from(py) + 0.5) / f64::from(height) * 2.0;
            let near = inv * DVec4::new(x, y, 0.0, 1.0);
            let far = inv * DVec4::new(x, y, 1.0, 1.0);
            let (o, f) = (near.truncate() / near.w, far.truncate() / far.w);
            let d = (f - o).normalize();
            // |o + t d| = r, the nearest hit in front of the near plane.
            let b = o.dot(d);
            let disc = b * b - (o.dot(o) - radius * radius);
            if disc < 0.0 {
                out.push(None);
                continue;
            }
            let t = -b - disc.sqrt();
            if t < 0.0 {
                out.push(None);
                continue;
            }
            let p = o + t * d;
            let pos = m.view_model.transform_point3(p);
            let n = (normal * (p / radius)).normalize();
            let e = (-pos).normalize();
            let l = light_cam(pos).normalize();
            let c = light(
                fx,
                &frame,
                [n.to_array(), e.to_array(), l.to_array()],
                &Profile::LAVAPIPE,
                &mut Ctx::default(),
                &mut Terms::default(),
            );
            out.push(Some(c));
        }
    }
    Ok(out)
}

/// The image of a reference evaluation: each pixel's most likely value.
pub fn picture<N: crate::reference::Num>(r: &Reference<N>) -> Picture {
    use rayon::prelude::*;
    let bands: Vec<Picture> = (0..r.bands())
        .into_par_iter()
        .map_init(crate::reference::Band::default, |band, b| {
            r.band(b, band);
            band.pixels
                .iter()
                .map(|p| {
                    (p.covered && !p.likely_background)
                        .then(|| band.alts_of(p).first().map(|a| a.value))
                        .flatten()
                })
                .collect()
        })
        .collect();
    bands.concat()
}

/// The ideal image of a mesh that is not a sphere: the per-pixel f64
/// reference of the same model, on a finer tessellation.
pub fn fine_mesh(
    model: &LightingModel,
    fx: &Effects,
    values: &SceneValues,
    fine: &Mesh,
    size: (u32, u32),
) -> Result<Picture, RefError> {
    let phong = LightingModel {
        shading: Shading::Phong,
        ..model.clone()
    };
    let r = Reference::<f64>::build(
        &phong,
        fx.clone(),
        values,
        fine,
        size,
        [0.0; 4],
        Profile::LAVAPIPE,
    )?;
    Ok(picture(&r))
}
