//! GL's own fixed-function pipeline for a draw with no program: the
//! enables, light model, shading, fog, alpha test and texture units an
//! application sets with `glEnable` and its kin, and the client arrays it
//! draws from; and what such a draw must not leave to the next.

use glow::HasContext;

use super::context::{Compat, Context};
use super::draw::Made;
use super::inputs::fixed_array;
use super::uniforms::upload;
use super::{Attribute, GlError, GlTexUnit, Texture};

const MODELVIEW: u32 = 0x1700;
const TEXTURE: u32 = 0x1702;
const TEXTURE_GEN_S: u32 = 0x0C60;
const TEXTURE_GEN_T: u32 = 0x0C61;
const IDENTITY: [f32; 16] = [
    1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
];

/// Undoes what a fixed-function draw leaves set that the next draw would
/// see: colour material on keeps the material calls from setting what it
/// tracks (a legacy shader's `gl_FrontMaterial` included), and fragment
/// colour clamping would clamp a shader's float outputs.
/// Texture units 0 and 1 are left as GL's defaults: no 2D texturing, no
/// coordinate generation, the identity texture matrix.
pub(super) unsafe fn reset_fixed(ctx: &Context, c: &Compat) {
    (c.Disable)(0x0B57);
    (c.ClampColor)(0x891B, 0x891D);
    for unit in 0..2 {
        ctx.gl.active_texture(glow::TEXTURE0 + unit);
        for cap in [glow::TEXTURE_2D, TEXTURE_GEN_S, TEXTURE_GEN_T] {
            (c.Disable)(cap);
        }
        (c.MatrixMode)(TEXTURE);
        (c.LoadMatrixf)(IDENTITY.as_ptr());
    }
    (c.MatrixMode)(MODELVIEW);
    ctx.gl.active_texture(glow::TEXTURE0);
}

/// Each texture unit of the draw: the scene's texture of sampler
/// `ffTexture<unit>` bound and enabled, its environment, matrix and
/// coordinate generation (planes given with the identity model-view
/// current, so that GL keeps eye planes as given).
pub(super) unsafe fn set_fixed_textures(
    ctx: &Context,
    c: &Compat,
    units: &[GlTexUnit],
    textures: &[Texture],
    made: &mut Made,
) -> Result<(), GlError> {
    let gl = &ctx.gl;
    for u in units {
        let name = format!("ffTexture{}", u.unit);
        let t = textures
            .iter()
            .find(|t| t.sampler == name)
            .ok_or_else(|| GlError::Draw(format!("no texture `{name}` for unit {}", u.unit)))?;
        let texture = gl
            .create_texture()
            .map_err(|e| GlError::Draw(format!("glGenTextures: {e}")))?;
        made.textures.push(texture);
        gl.active_texture(glow::TEXTURE0 + u.unit);
        gl.bind_texture(glow::TEXTURE_2D, Some(texture));
        gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
        upload(gl, glow::TEXTURE_2D, t);
        let filter = if t.linear {
            glow::LINEAR
        } else {
            glow::NEAREST
        } as i32;
        gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_MIN_FILTER, filter);
        gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_MAG_FILTER, filter);
        gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_WRAP_S, t.wrap as i32);
        gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_WRAP_T, t.wrap as i32);
        gl.enable(glow::TEXTURE_2D);
        (c.TexEnvi)(0x2300, 0x2200, u.env as i32);
        (c.TexEnvfv)(0x2300, 0x2201, u.color.as_ptr());
        (c.MatrixMode)(TEXTURE);
        (c.LoadMatrixf)(u.matrix.as_ref().unwrap_or(&IDENTITY).as_ptr());
        (c.MatrixMode)(MODELVIEW);
        if let Some(g) = &u.texgen {
            (c.PushMatrix)();
            (c.LoadMatrixf)(IDENTITY.as_ptr());
            for (coord, plane, cap) in
                [(0x2000, &g.s, TEXTURE_GEN_S), (0x2001, &g.t, TEXTURE_GEN_T)]
            {
                (c.TexGeni)(coord, 0x2500, g.mode as i32);
                if let Some(pname) = g.plane {
                    (c.TexGenfv)(coord, pname, plane.as_ptr());
                }
                gl.enable(cap);
            }
            (c.PopMatrix)();
        }
    }
    gl.active_texture(glow::TEXTURE0);
    Ok(())
}

/// GL's enables for a draw with no program: lighting with the first
/// `lights` lights, the light model, shading, fog, the alpha test and the
/// current colour, over the state [`set_fixed`] set.
pub(super) unsafe fn set_fixed_function(ctx: &Context, c: &Compat, f: &super::FixedFunction) {
    const LIGHTING: u32 = 0x0B50;
    const LIGHT0: u32 = 0x4000;
    const NORMALIZE: u32 = 0x0BA1;
    const LOCAL_VIEWER: u32 = 0x0B51;
    const FOG: u32 = 0x0B60;
    const ALPHA_TEST: u32 = 0x0BC0;
    const TWO_SIDE: u32 = 0x0B52;
    const COLOR_CONTROL: u32 = 0x81F8;
    const SINGLE_COLOR: i32 = 0x81F9;
    const SEPARATE_SPECULAR: i32 = 0x81FA;
    const RESCALE_NORMAL: u32 = 0x803A;
    const COLOR_MATERIAL: u32 = 0x0B57;
    const CLAMP_FRAGMENT_COLOR: u32 = 0x891B;
    let gl = &ctx.gl;
    let set = |cap: u32, on: bool| {
        if on {
            gl.enable(cap)
        } else {
            gl.disable(cap)
        }
    };
    set(LIGHTING, f.lights > 0);
    for i in 0..8 {
        set(LIGHT0 + i, i < f.lights);
    }
    (c.LightModeli)(LOCAL_VIEWER, i32::from(f.local_viewer));
    (c.LightModeli)(TWO_SIDE, i32::from(f.two_side));
    (c.LightModeli)(
        COLOR_CONTROL,
        if f.separate_specular {
            SEPARATE_SPECULAR
        } else {
            SINGLE_COLOR
        },
    );
    set(NORMALIZE, f.normalize);
    set(RESCALE_NORMAL, f.rescale_normal);
    set(COLOR_MATERIAL, f.color_material.is_some());
    if let Some((face, mode)) = f.color_material {
        (c.ColorMaterial)(face, mode);
    }
    (c.ShadeModel)(if f.flat { 0x1D00 } else { 0x1D01 });
    (c.Color4fv)(f.color.as_ptr());
    set(FOG, f.fog.is_some());
    if let Some(fog) = &f.fog {
        (c.Fogi)(0x0B65, fog.mode as i32);
        (c.Fogf)(0x0B63, fog.start);
        (c.Fogf)(0x0B64, fog.end);
        (c.Fogf)(0x0B62, fog.density);
        (c.Fogfv)(0x0B66, fog.color.as_ptr());
    }
    // GL 2.1 clamps the fragment's colour (the colour sum, then fog) to
    // [0, 1]; on a float target GL 3 leaves that to this switch.
    (c.ClampColor)(CLAMP_FRAGMENT_COLOR, 1);
    set(ALPHA_TEST, f.alpha_test.is_some());
    if let Some((func, reference)) = f.alpha_test {
        (c.AlphaFunc)(func, reference);
    }
}

/// The draw's fixed-function arrays (`gl_Vertex` and its kin), each from
/// a buffer of its own: there is no program whose inputs to ask.
pub(super) unsafe fn set_fixed_arrays(
    ctx: &Context,
    attributes: &[Attribute],
    made: &mut Made,
) -> Result<(), GlError> {
    let gl = &ctx.gl;
    for a in attributes {
        let buffer = gl
            .create_buffer()
            .map_err(|e| GlError::Draw(format!("glGenBuffers: {e}")))?;
        made.buffers.push(buffer);
        gl.bind_buffer(glow::ARRAY_BUFFER, Some(buffer));
        let bytes: Vec<u8> = a.data.iter().flat_map(|x| x.to_le_bytes()).collect();
        gl.buffer_data_u8_slice(glow::ARRAY_BUFFER, &bytes, glow::STATIC_DRAW);
        if !fixed_array(ctx, &a.name) {
            return Err(GlError::Draw(format!(
                "`{}` is no fixed-function array",
                a.name
            )));
        }
    }
    Ok(())
}
