//! Uniforms and samplers, set through GL's own interface: loose ones by
//! location, block members at the offsets and strides the driver
//! reports, 2D samplers a texture unit each.

use glow::HasContext;

use super::draw::Made;
use super::{GlDraw, GlError, GlFrame, Texture};

/// What a GL uniform type holds: (columns, rows, kind); a vector has one
/// column.
fn shape(t: u32) -> Option<(usize, usize, Kind)> {
    use glow::*;
    Some(match t {
        FLOAT => (1, 1, Kind::Float),
        FLOAT_VEC2 => (1, 2, Kind::Float),
        FLOAT_VEC3 => (1, 3, Kind::Float),
        FLOAT_VEC4 => (1, 4, Kind::Float),
        INT => (1, 1, Kind::Int),
        INT_VEC2 => (1, 2, Kind::Int),
        INT_VEC3 => (1, 3, Kind::Int),
        INT_VEC4 => (1, 4, Kind::Int),
        UNSIGNED_INT => (1, 1, Kind::Uint),
        UNSIGNED_INT_VEC2 => (1, 2, Kind::Uint),
        UNSIGNED_INT_VEC3 => (1, 3, Kind::Uint),
        UNSIGNED_INT_VEC4 => (1, 4, Kind::Uint),
        BOOL => (1, 1, Kind::Bool),
        BOOL_VEC2 => (1, 2, Kind::Bool),
        BOOL_VEC3 => (1, 3, Kind::Bool),
        BOOL_VEC4 => (1, 4, Kind::Bool),
        FLOAT_MAT2 => (2, 2, Kind::Float),
        FLOAT_MAT3 => (3, 3, Kind::Float),
        FLOAT_MAT4 => (4, 4, Kind::Float),
        glow::FLOAT_MAT2x3 => (2, 3, Kind::Float),
        glow::FLOAT_MAT2x4 => (2, 4, Kind::Float),
        glow::FLOAT_MAT3x2 => (3, 2, Kind::Float),
        glow::FLOAT_MAT3x4 => (3, 4, Kind::Float),
        glow::FLOAT_MAT4x2 => (4, 2, Kind::Float),
        glow::FLOAT_MAT4x3 => (4, 3, Kind::Float),
        _ => return None,
    })
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Float,
    Int,
    Uint,
    Bool,
}

/// A uniform's name without its array suffix (`w[0]` is `w`).
fn base(name: &str) -> &str {
    name.strip_suffix("[0]").unwrap_or(name)
}

/// The value of a uniform GL names: a loose one by the keys of both
/// stages' gathered blocks, a block member by its block's name.
fn value_of<'a>(d: &'a GlDraw, block: Option<&str>, name: &str) -> Option<&'a Vec<f64>> {
    let name = base(name);
    match block {
        None => ["VertexUniforms", "FragmentUniforms"]
            .iter()
            .find_map(|b| d.values.get(&format!("{b}.{name}"))),
        Some(b) => {
            // A member of a block with an instance name is `Block.member`;
            // a struct member's leaves are named in full
            // (`Block.material.diffuse`).
            let member = name.strip_prefix(&format!("{b}.")).unwrap_or(name);
            let top = member.split(['.', '[']).next().unwrap_or(member);
            d.values
                .get(&format!("{b}.{member}"))
                .or_else(|| d.values.get(&format!("{b}.{top}")))
        }
    }
}

/// Every active uniform: loose ones by location, block members into a
/// buffer per block at the offsets and strides GL reports. Samplers are
/// [`set_textures`]'s; built-in state (`gl_...`) is the fixed-function
/// state's.
pub(super) unsafe fn set_uniforms(
    gl: &glow::Context,
    program: glow::Program,
    d: &GlDraw,
    frame: &mut GlFrame,
    made: &mut Made,
) -> Result<(), GlError> {
    let n = gl.get_active_uniforms(program);
    let all: Vec<u32> = (0..n).collect();
    let param = |p: u32| gl.get_active_uniforms_parameter(program, &all, p);
    let (blocks, offsets, array_strides, matrix_strides) = (
        param(glow::UNIFORM_BLOCK_INDEX),
        param(glow::UNIFORM_OFFSET),
        param(glow::UNIFORM_ARRAY_STRIDE),
        param(glow::UNIFORM_MATRIX_STRIDE),
    );
    let mut buffers: Vec<(u32, Vec<u8>)> = Vec::new();
    for i in 0..n as usize {
        let Some(u) = gl.get_active_uniform(program, i as u32) else {
            continue;
        };
        if u.name.starts_with("gl_") {
            continue;
        }
        let Some((cols, rows, kind)) = shape(u.utype) else {
            // A sampler (or another opaque type): bound with the textures.
            continue;
        };
        let block = (blocks[i] >= 0).then(|| blocks[i] as u32);
        let block_name = block.map(|b| gl.get_active_uniform_block_name(program, b));
        let Some(v) = value_of(d, block_name.as_deref(), &u.name) else {
            frame.unset.push(u.name.clone());
            continue;
        };
        let count = u.size.max(1) as usize;
        let per = cols * rows;
        if v.len() < per * count {
            frame.unset.push(format!(
                "{} ({} values for {})",
                u.name,
                v.len(),
                per * count
            ));
            continue;
        }
        match block {
            None => {
                let location = gl.get_uniform_location(program, &u.name);
                set_loose(gl, location.as_ref(), (cols, rows, kind), &v[..per * count]);
            }
            Some(b) => {
                let at = match buffers.iter().position(|(k, _)| *k == b) {
                    Some(at) => at,
                    None => {
                        let size = gl.get_active_uniform_block_parameter_i32(
                            program,
                            b,
                            glow::UNIFORM_BLOCK_DATA_SIZE,
                        );
                        buffers.push((b, vec![0u8; size.max(0) as usize]));
                        buffers.len() - 1
                    }
                };
                let place = Place {
                    offset: offsets[i].max(0) as usize,
                    array_stride: array_strides[i].max(0) as usize,
                    matrix_stride: matrix_strides[i].max(0) as usize,
                };
                if !put_member(&mut buffers[at].1, place, (cols, rows, kind), count, v) {
                    frame.unset.push(format!("{} (outside its block)", u.name));
                }
            }
        }
    }
    for (b, bytes) in buffers {
        let buffer = gl
            .create_buffer()
            .map_err(|e| GlError::Draw(format!("glGenBuffers: {e}")))?;
        made.buffers.push(buffer);
        gl.bind_buffer(glow::UNIFORM_BUFFER, Some(buffer));
        gl.buffer_data_u8_slice(glow::UNIFORM_BUFFER, &bytes, glow::STATIC_DRAW);
        gl.uniform_block_binding(program, b, b);
        gl.bind_buffer_base(glow::UNIFORM_BUFFER, b, Some(buffer));
    }
    Ok(())
}

/// Where a block member's elements and columns lie, as GL reports.
#[derive(Clone, Copy)]
struct Place {
    offset: usize,
    array_stride: usize,
    matrix_stride: usize,
}

/// Writes `count` elements of a member into a block's bytes; false when a
/// byte would fall outside the block.
fn put_member(
    buf: &mut [u8],
    p: Place,
    (cols, rows, kind): (usize, usize, Kind),
    count: usize,
    v: &[f64],
) -> bool {
    for e in 0..count {
        for c in 0..cols {
            for r in 0..rows {
                let x = v[(e * cols + c) * rows + r];
                let at = p.offset + e * p.array_stride + c * p.matrix_stride + 4 * r;
                let Some(slot) = buf.get_mut(at..at + 4) else {
                    return false;
                };
                let bytes = match kind {
                    Kind::Float => (x as f32).to_le_bytes(),
                    Kind::Int => (x as i32).to_le_bytes(),
                    Kind::Uint | Kind::Bool => (x as u32).to_le_bytes(),
                };
                slot.copy_from_slice(&bytes);
            }
        }
    }
    true
}

/// A loose uniform (or array of them) by its location.
unsafe fn set_loose(
    gl: &glow::Context,
    at: Option<&glow::UniformLocation>,
    (cols, rows, kind): (usize, usize, Kind),
    v: &[f64],
) {
    let f: Vec<f32> = v.iter().map(|x| *x as f32).collect();
    let i: Vec<i32> = v.iter().map(|x| *x as i32).collect();
    let u: Vec<u32> = v.iter().map(|x| *x as u32).collect();
    match (cols, rows, kind) {
        (1, 1, Kind::Float) => gl.uniform_1_f32_slice(at, &f),
        (1, 2, Kind::Float) => gl.uniform_2_f32_slice(at, &f),
        (1, 3, Kind::Float) => gl.uniform_3_f32_slice(at, &f),
        (1, 4, Kind::Float) => gl.uniform_4_f32_slice(at, &f),
        (1, 1, Kind::Int | Kind::Bool) => gl.uniform_1_i32_slice(at, &i),
        (1, 2, Kind::Int | Kind::Bool) => gl.uniform_2_i32_slice(at, &i),
        (1, 3, Kind::Int | Kind::Bool) => gl.uniform_3_i32_slice(at, &i),
        (1, 4, Kind::Int | Kind::Bool) => gl.uniform_4_i32_slice(at, &i),
        (1, 1, Kind::Uint) => gl.uniform_1_u32_slice(at, &u),
        (1, 2, Kind::Uint) => gl.uniform_2_u32_slice(at, &u),
        (1, 3, Kind::Uint) => gl.uniform_3_u32_slice(at, &u),
        (1, 4, Kind::Uint) => gl.uniform_4_u32_slice(at, &u),
        (2, 2, _) => gl.uniform_matrix_2_f32_slice(at, false, &f),
        (3, 3, _) => gl.uniform_matrix_3_f32_slice(at, false, &f),
        (4, 4, _) => gl.uniform_matrix_4_f32_slice(at, false, &f),
        (2, 3, _) => gl.uniform_matrix_2x3_f32_slice(at, false, &f),
        (2, 4, _) => gl.uniform_matrix_2x4_f32_slice(at, false, &f),
        (3, 2, _) => gl.uniform_matrix_3x2_f32_slice(at, false, &f),
        (3, 4, _) => gl.uniform_matrix_3x4_f32_slice(at, false, &f),
        (4, 2, _) => gl.uniform_matrix_4x2_f32_slice(at, false, &f),
        _ => gl.uniform_matrix_4x3_f32_slice(at, false, &f),
    }
}

/// The texture's image as a 2D texture, the one layer of a 2D array, or
/// each face of a cube (as the device side uploads it).
pub(super) unsafe fn upload(gl: &glow::Context, target: u32, t: &Texture) {
    let (w, h) = (t.width as i32, t.height as i32);
    let data = || glow::PixelUnpackData::Slice(Some(&t.texels));
    let format = (glow::RGBA, glow::UNSIGNED_BYTE);
    match target {
        glow::TEXTURE_2D_ARRAY | glow::TEXTURE_3D => gl.tex_image_3d(
            target,
            0,
            glow::RGBA8 as i32,
            w,
            h,
            1,
            0,
            format.0,
            format.1,
            data(),
        ),
        // One cube: its six faces are the array's first six layers.
        glow::TEXTURE_CUBE_MAP_ARRAY => {
            let texels = t.texels.repeat(6);
            gl.tex_image_3d(
                target,
                0,
                glow::RGBA8 as i32,
                w,
                h,
                6,
                0,
                format.0,
                format.1,
                glow::PixelUnpackData::Slice(Some(&texels)),
            )
        }
        glow::TEXTURE_CUBE_MAP => {
            for face in 0..6 {
                gl.tex_image_2d(
                    glow::TEXTURE_CUBE_MAP_POSITIVE_X + face,
                    0,
                    glow::RGBA8 as i32,
                    w,
                    h,
                    0,
                    format.0,
                    format.1,
                    data(),
                );
            }
        }
        _ => gl.tex_image_2d(
            target,
            0,
            glow::RGBA8 as i32,
            w,
            h,
            0,
            format.0,
            format.1,
            data(),
        ),
    }
}

/// A shadow sampler's texture: 32-bit float depth, every texel at the
/// device side's depth (`scene::texture::PROBE_DEPTH`), whatever the colour texels.
unsafe fn upload_depth(gl: &glow::Context, t: &Texture) {
    let depth = crate::scene::texture::PROBE_DEPTH as f32;
    let texels: Vec<u8> = (0..t.width * t.height)
        .flat_map(|_| depth.to_ne_bytes())
        .collect();
    gl.tex_image_2d(
        glow::TEXTURE_2D,
        0,
        glow::DEPTH_COMPONENT32F as i32,
        t.width as i32,
        t.height as i32,
        0,
        glow::DEPTH_COMPONENT,
        glow::FLOAT,
        glow::PixelUnpackData::Slice(Some(&texels)),
    );
}

/// Every active 2D, 2D array, cube and 2D shadow sampler from the texture
/// of its name, a texture unit each; a sampler without one (or of another
/// type) is unset.
pub(super) unsafe fn set_textures(
    gl: &glow::Context,
    program: glow::Program,
    textures: &[Texture],
    frame: &mut GlFrame,
    made: &mut Made,
) -> Result<(), GlError> {
    let mut unit = 0u32;
    for i in 0..gl.get_active_uniforms(program) {
        let Some(u) = gl.get_active_uniform(program, i) else {
            continue;
        };
        if shape(u.utype).is_some() || u.name.starts_with("gl_") {
            continue;
        }
        for k in 0..u.size.max(1) as usize {
            let name = if u.size > 1 {
                format!("{}[{k}]", base(&u.name))
            } else {
                u.name.clone()
            };
            let wanted = if u.size > 1 {
                name.clone()
            } else {
                base(&u.name).to_string()
            };
            let t = textures.iter().find(|t| t.sampler == wanted);
            let target = match u.utype {
                glow::SAMPLER_2D => glow::TEXTURE_2D,
                glow::SAMPLER_2D_ARRAY => glow::TEXTURE_2D_ARRAY,
                glow::SAMPLER_CUBE => glow::TEXTURE_CUBE_MAP,
                glow::SAMPLER_3D => glow::TEXTURE_3D,
                glow::SAMPLER_CUBE_MAP_ARRAY => glow::TEXTURE_CUBE_MAP_ARRAY,
                glow::SAMPLER_2D_SHADOW => glow::TEXTURE_2D,
                _ => 0,
            };
            let shadow = u.utype == glow::SAMPLER_2D_SHADOW;
            let Some(t) = t.filter(|_| target != 0) else {
                frame.unset.push(name);
                continue;
            };
            let texture = gl
                .create_texture()
                .map_err(|e| GlError::Draw(format!("glGenTextures: {e}")))?;
            made.textures.push(texture);
            gl.active_texture(glow::TEXTURE0 + unit);
            gl.bind_texture(target, Some(texture));
            gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
            if shadow {
                upload_depth(gl, t);
            } else {
                upload(gl, target, t);
            }
            let filter = if t.linear {
                glow::LINEAR
            } else {
                glow::NEAREST
            } as i32;
            gl.tex_parameter_i32(target, glow::TEXTURE_MIN_FILTER, filter);
            gl.tex_parameter_i32(target, glow::TEXTURE_MAG_FILTER, filter);
            for wrap in [
                glow::TEXTURE_WRAP_S,
                glow::TEXTURE_WRAP_T,
                glow::TEXTURE_WRAP_R,
            ] {
                gl.tex_parameter_i32(target, wrap, t.wrap as i32);
            }
            if shadow {
                let mode = glow::COMPARE_REF_TO_TEXTURE as i32;
                gl.tex_parameter_i32(target, glow::TEXTURE_COMPARE_MODE, mode);
                gl.tex_parameter_i32(target, glow::TEXTURE_COMPARE_FUNC, glow::LEQUAL as i32);
            }
            gl.uniform_1_i32(
                gl.get_uniform_location(program, &name).as_ref(),
                unit as i32,
            );
            unit += 1;
        }
    }
    gl.active_texture(glow::TEXTURE0);
    Ok(())
}
