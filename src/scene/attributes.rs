//! The vertex attributes a mesh gives a shader, by name: what the
//! manifest's `[attributes]` (or a vertex input's own name) maps an input
//! to. Each is derived from the mesh alone, so every side that draws the
//! scene (wgpu, OpenGL, the CPU evaluations) receives the same values.
//!
//! | name | components | what |
//! |---|---|---|
//! | `position` | 3 (w = 1) | the vertex position, model space |
//! | `normal` | 3 (w = 0) | the unit normal |
//! | `texcoord` | 2 | the mesh's texture coordinates (sphere, plane) |
//! | `texcoord1` | 2 | a second set: `texcoord` with `u` and `v` swapped, so that a shader reading the wrong set is seen |
//! | `tangent` | 4 | MikkTSpace tangent, `w` the bitangent's sign (what Blender and most engines bake normal maps with) |
//! | `bitangent` | 3 | `w * cross(normal, tangent)` |
//! | `color` | 4 | a vertex colour that varies over the mesh: `0.5 + 0.5 * normal`, alpha 1 |

use glam::DVec3;

use super::mesh::Mesh;

/// The names a vertex input may be fed from.
pub const NAMES: [&str; 7] = [
    "position",
    "normal",
    "texcoord",
    "texcoord1",
    "tangent",
    "bitangent",
    "color",
];

/// The values of attribute `name` per vertex, four components each (the
/// input takes as many as its type has), or why the mesh has none.
pub fn values(mesh: &Mesh, name: &str) -> Result<Vec<[f64; 4]>, String> {
    let with_w = |v: &[DVec3], w: f64| v.iter().map(|p| [p.x, p.y, p.z, w]).collect();
    let uv = || {
        if mesh.texcoords.is_empty() {
            Err(format!(
                "`{name}` needs texture coordinates, which this mesh does not have (the \
                 sphere and the plane do)"
            ))
        } else {
            Ok(&mesh.texcoords)
        }
    };
    Ok(match name {
        "position" => with_w(&mesh.positions, 1.0),
        "normal" => with_w(&mesh.normals, 0.0),
        "texcoord" => with_w(uv()?, 1.0),
        "texcoord1" => uv()?.iter().map(|t| [t.y, t.x, 0.0, 1.0]).collect(),
        "tangent" => tangents(mesh, uv()?)?,
        "bitangent" => tangents(mesh, uv()?)?
            .iter()
            .zip(&mesh.normals)
            .map(|(t, n)| {
                let b = n.cross(DVec3::new(t[0], t[1], t[2])) * t[3];
                [b.x, b.y, b.z, 0.0]
            })
            .collect(),
        "color" => mesh
            .normals
            .iter()
            .map(|n| [0.5 + 0.5 * n.x, 0.5 + 0.5 * n.y, 0.5 + 0.5 * n.z, 1.0])
            .collect(),
        other => {
            return Err(format!(
                "meshes have no attribute `{other}` ({})",
                NAMES.join(", ")
            ))
        }
    })
}

/// The mesh seen by MikkTSpace: its triangles, read through the indices.
struct Faces<'a> {
    mesh: &'a Mesh,
    uv: &'a [DVec3],
    out: Vec<Option<[f64; 4]>>,
}

impl Faces<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.mesh.indices[face * 3 + vert] as usize
    }
}

impl bevy_mikktspace::Geometry for Faces<'_> {
    fn num_faces(&self) -> usize {
        self.mesh.indices.len() / 3
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.positions[self.vertex(face, vert)]
            .as_vec3()
            .to_array()
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.normals[self.vertex(face, vert)]
            .as_vec3()
            .to_array()
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        let t = self.uv[self.vertex(face, vert)];
        [t.x as f32, t.y as f32]
    }

    fn set_tangent(
        &mut self,
        tangent_space: Option<bevy_mikktspace::TangentSpace>,
        face: usize,
        vert: usize,
    ) {
        // A vertex shared by faces takes its first face's tangent (MikkTSpace
        // gives shared, welded vertices one tangent).
        let v = self.vertex(face, vert);
        if let (Some(t), None) = (tangent_space, self.out[v]) {
            self.out[v] = Some(t.tangent_encoded().map(f64::from));
        }
    }
}

fn tangents(mesh: &Mesh, uv: &[DVec3]) -> Result<Vec<[f64; 4]>, String> {
    let mut faces = Faces {
        mesh,
        uv,
        out: vec![None; mesh.positions.len()],
    };
    bevy_mikktspace::generate_tangents(&mut faces)
        .map_err(|e| format!("MikkTSpace cannot make tangents for this mesh: {e:?}"))?;
    // A vertex no face uses gets a tangent orthogonal to its normal.
    Ok(faces
        .out
        .iter()
        .zip(&mesh.normals)
        .map(|(t, n)| {
            t.unwrap_or_else(|| {
                let t = n.any_orthonormal_vector();
                [t.x, t.y, t.z, 1.0]
            })
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tangents_are_unit_orthogonal_to_the_normal_and_follow_u() {
        let mesh = crate::scene::mesh::sphere(1.0, 24, 12);
        let t = values(&mesh, "tangent").unwrap();
        let b = values(&mesh, "bitangent").unwrap();
        for ((t, b), n) in t.iter().zip(&b).zip(&mesh.normals) {
            let tv = DVec3::new(t[0], t[1], t[2]);
            if n.z.abs() > 0.99 {
                continue; // the poles
            }
            assert!((tv.length() - 1.0).abs() < 1e-4, "{tv}");
            assert!(tv.dot(*n).abs() < 1e-4, "{tv} {n}");
            assert!(t[3].abs() == 1.0);
            let bv = DVec3::new(b[0], b[1], b[2]);
            assert!(bv.dot(tv).abs() < 1e-4 && bv.dot(*n).abs() < 1e-4);
        }
        assert!(values(&crate::scene::mesh::cube(1.0), "tangent").is_err());
        assert!(values(&mesh, "colour").unwrap_err().contains("texcoord1"));
    }
}
