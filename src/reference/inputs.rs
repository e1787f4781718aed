//! The scene quantities the reference derives itself, in f64, from the
//! scene's camera, model transform and lights, by its own formulas (none of
//! [`Scene::matrices`]'s glam helpers), and the check that the values the
//! packer handed the device are the same: a fault in the host's matrices,
//! normal matrix or light vectors would otherwise be in both sides' inputs
//! and pass.

use glam::{DMat3, DMat4, DVec3, DVec4};

use crate::scene::{LightKind, Matrices, Projection, Scene, Space};

use crate::scene::values::SceneValues;

/// How far (relative to the largest entry, or 1) a packed quantity may lie
/// from the reference's own: far below an f32 ULP, far above the f64
/// rounding of either formula.
const AGREE: f64 = 1e-9;

/// The scene's matrices by the reference's own formulas.
pub fn matrices(scene: &Scene) -> Matrices {
    let model = model(scene);
    let view = view(scene);
    let projection = projection(scene);
    let view_model = mul(&view, &model);
    Matrices {
        model,
        view,
        projection,
        view_model,
        pvm: mul(&projection, &view_model),
        normal: normal(&view_model),
    }
}

fn col(m: &DMat4, j: usize) -> [f64; 4] {
    m.col(j).to_array()
}

/// `a * b`, entry by entry.
fn mul(a: &DMat4, b: &DMat4) -> DMat4 {
    let cols: [[f64; 4]; 4] = std::array::from_fn(|j| {
        let bj = col(b, j);
        std::array::from_fn(|i| (0..4).map(|k| col(a, k)[i] * bj[k]).sum())
    });
    DMat4::from_cols_array_2d(&cols)
}

/// Translation, then rotation (Rodrigues' formula), then scale.
fn model(scene: &Scene) -> DMat4 {
    let t = &scene.model;
    let r = t
        .rotation
        .map_or([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], |r| {
            let n = r.axis.iter().map(|x| x * x).sum::<f64>().sqrt();
            let a = r.axis.map(|x| x / n);
            let (s, c) = r.degrees.to_radians().sin_cos();
            // Column j of c I + s [a]x + (1 - c) a a^T.
            let cross = [[0.0, a[2], -a[1]], [-a[2], 0.0, a[0]], [a[1], -a[0], 0.0]];
            std::array::from_fn(|j| {
                std::array::from_fn(|i| {
                    let id = if i == j { c } else { 0.0 };
                    id + s * cross[j][i] + (1.0 - c) * a[i] * a[j]
                })
            })
        });
    let cols: [[f64; 4]; 4] = std::array::from_fn(|j| {
        if j == 3 {
            [t.translation[0], t.translation[1], t.translation[2], 1.0]
        } else {
            [
                r[j][0] * t.scale[j],
                r[j][1] * t.scale[j],
                r[j][2] * t.scale[j],
                0.0,
            ]
        }
    });
    DMat4::from_cols_array_2d(&cols)
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt();
    a.map(|x| x / n)
}

/// The camera's basis `[side, up, back]` (right-handed, looking down -z).
fn basis(scene: &Scene) -> [[f64; 3]; 3] {
    let c = &scene.camera;
    let f = unit(std::array::from_fn(|i| c.target[i] - c.eye[i]));
    let s = unit(cross(f, c.up));
    let u = cross(s, f);
    [s, u, f.map(|x| -x)]
}

/// World to camera: the basis as rows, the eye moved to the origin.
fn view(scene: &Scene) -> DMat4 {
    let b = basis(scene);
    let eye = scene.camera.eye;
    let cols: [[f64; 4]; 4] = std::array::from_fn(|j| {
        if j == 3 {
            [-dot(b[0], eye), -dot(b[1], eye), -dot(b[2], eye), 1.0]
        } else {
            [b[0][j], b[1][j], b[2][j], 0.0]
        }
    });
    DMat4::from_cols_array_2d(&cols)
}

/// Camera to world: the basis as columns, at the eye.
fn camera_to_world(scene: &Scene) -> DMat4 {
    let b = basis(scene);
    let e = scene.camera.eye;
    DMat4::from_cols_array_2d(&[
        [b[0][0], b[0][1], b[0][2], 0.0],
        [b[1][0], b[1][1], b[1][2], 0.0],
        [b[2][0], b[2][1], b[2][2], 0.0],
        [e[0], e[1], e[2], 1.0],
    ])
}

/// WebGPU's clip space: x and y in [-1, 1], depth in [0, 1].
fn projection(scene: &Scene) -> DMat4 {
    let aspect = f64::from(scene.width()) / f64::from(scene.height());
    let cols = match *scene.camera.projection.get_ref() {
        Projection::Perspective { fov_y, near, far } => {
            let h = 1.0 / (0.5 * fov_y.to_radians()).tan();
            let d = far / (near - far);
            [
                [h / aspect, 0.0, 0.0, 0.0],
                [0.0, h, 0.0, 0.0],
                [0.0, 0.0, d, -1.0],
                [0.0, 0.0, d * near, 0.0],
            ]
        }
        Projection::Orthographic { height, near, far } => {
            let d = 1.0 / (near - far);
            [
                [2.0 / (height * aspect), 0.0, 0.0, 0.0],
                [0.0, 2.0 / height, 0.0, 0.0],
                [0.0, 0.0, d, 0.0],
                [0.0, 0.0, d * near, 1.0],
            ]
        }
    };
    DMat4::from_cols_array_2d(&cols)
}

/// The inverse transpose of the upper 3x3: its cofactors over its
/// determinant.
fn normal(m: &DMat4) -> DMat3 {
    let c: [[f64; 3]; 3] = std::array::from_fn(|j| std::array::from_fn(|i| col(m, j)[i]));
    // Column j of the cofactor matrix is the cross product of the other
    // two columns.
    let cof = [cross(c[1], c[2]), cross(c[2], c[0]), cross(c[0], c[1])];
    let det = dot(c[0], cof[0]);
    DMat3::from_cols_array_2d(&cof.map(|v| v.map(|x| x / det)))
}

/// Where a light's vector given in `space` is in world space.
fn to_world(scene: &Scene, m: &Matrices, space: Space) -> DMat4 {
    match space {
        Space::World => DMat4::IDENTITY,
        Space::Model => m.model,
        Space::Camera => camera_to_world(scene),
    }
}

/// The packed `values` checked against the reference's own: `Err` names
/// the first quantity the host computed otherwise, and by how much.
pub fn verify(scene: &Scene, values: &SceneValues) -> Result<(), String> {
    let own = matrices(scene);
    let m = &values.matrices;
    let pairs: [(&str, Vec<f64>, Vec<f64>); 6] = [
        (
            "model",
            own.model.to_cols_array().into(),
            m.model.to_cols_array().into(),
        ),
        (
            "view",
            own.view.to_cols_array().into(),
            m.view.to_cols_array().into(),
        ),
        (
            "projection",
            own.projection.to_cols_array().into(),
            m.projection.to_cols_array().into(),
        ),
        (
            "view_model",
            own.view_model.to_cols_array().into(),
            m.view_model.to_cols_array().into(),
        ),
        (
            "pvm",
            own.pvm.to_cols_array().into(),
            m.pvm.to_cols_array().into(),
        ),
        (
            "normal_matrix",
            own.normal.to_cols_array().into(),
            m.normal.to_cols_array().into(),
        ),
    ];
    for (name, a, b) in pairs {
        agree(name, &a, &b)?;
    }
    for (i, (l, w)) in scene.lights.iter().zip(&values.lights).enumerate() {
        let t = to_world(scene, &own, l.space);
        let vector = |v: [f64; 3]| {
            let w = t * DVec4::from((DVec3::from(v), 0.0));
            let w = [w.x, w.y, w.z];
            if l.normalize {
                unit(w)
            } else {
                w
            }
        };
        let point = |p: [f64; 3]| (t * DVec4::from((DVec3::from(p), 1.0))).truncate();
        let dir = l.direction.map(vector).unwrap_or([0.0; 3]);
        let pick = |k: LightKind| if l.kind == k { dir } else { [0.0; 3] };
        let light = |f: &str| format!("light[{i}].{f}");
        agree(
            &light("direction"),
            &pick(LightKind::Directional),
            &w.direction.to_array(),
        )?;
        agree(
            &light("spot_direction"),
            &pick(LightKind::Spot),
            &w.spot_direction.to_array(),
        )?;
        let p = l.position.map(point).unwrap_or(DVec3::ZERO);
        agree(&light("position"), &p.to_array(), &w.position.to_array())?;
    }
    Ok(())
}

fn agree(name: &str, own: &[f64], packed: &[f64]) -> Result<(), String> {
    let scale = own.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let d = own
        .iter()
        .zip(packed)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    if d <= AGREE * scale {
        return Ok(());
    }
    Err(format!(
        "the `{name}` the device was given differs from the reference's own by {d:.3e} \
         (largest entry {scale:.3e}): the host computed it wrong"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_corpus_scenes_quantities_agree_with_the_packer_s() {
        for e in std::fs::read_dir("scenes").unwrap() {
            let path = e.unwrap().path();
            if path.extension().is_none_or(|x| x != "toml") {
                continue;
            }
            let scene = Scene::load(&path).unwrap();
            verify(&scene, &SceneValues::of(&scene)).unwrap_or_else(|e| panic!("{path:?}: {e}"));
        }
    }

    #[test]
    fn a_normal_matrix_left_uninverted_is_found() {
        let scene =
            Scene::load(std::path::Path::new("scenes/fig-2.1-nonuniform-scale.toml")).unwrap();
        let mut values = SceneValues::of(&scene);
        values.matrices.normal = DMat3::from_mat4(values.matrices.view_model);
        let e = verify(&scene, &values).unwrap_err();
        assert!(e.contains("`normal_matrix`"), "{e}");
    }
}
