//! The program's vertex inputs and GL 2.1's fixed-function state, set
//! through GL's own calls: generic attributes at the locations the driver
//! assigns, `gl_Vertex` and its kin through their client arrays.

use glow::HasContext;

use super::context::{Compat, Context};
use super::draw::Made;
use super::{Attribute, FixedState, GlError, GlFrame};

/// GL 2.1's fixed-function state. The lights are set with the identity
/// model-view current (GL transforms a light's position and spot
/// direction by the model-view matrix of the moment), then the frame's
/// matrices are loaded.
pub(super) unsafe fn set_fixed(c: &Compat, f: &FixedState) {
    const MODELVIEW: u32 = 0x1700;
    const PROJECTION: u32 = 0x1701;
    const LIGHT0: u32 = 0x4000;
    const FRONT_AND_BACK: u32 = 0x0408;
    let identity: [f32; 16] = std::array::from_fn(|i| if i % 5 == 0 { 1.0 } else { 0.0 });
    (c.MatrixMode)(MODELVIEW);
    (c.LoadMatrixf)(identity.as_ptr());
    for (i, l) in f.lights.iter().enumerate().take(8) {
        let n = LIGHT0 + i as u32;
        (c.Lightfv)(n, 0x1200, l.ambient.as_ptr());
        (c.Lightfv)(n, 0x1201, l.diffuse.as_ptr());
        (c.Lightfv)(n, 0x1202, l.specular.as_ptr());
        (c.Lightfv)(n, 0x1203, l.position.as_ptr());
        (c.Lightfv)(n, 0x1204, l.spot_direction.as_ptr());
        (c.Lightf)(n, 0x1205, l.spot_exponent);
        (c.Lightf)(n, 0x1206, l.spot_cutoff);
        (c.Lightf)(n, 0x1207, l.attenuation[0]);
        (c.Lightf)(n, 0x1208, l.attenuation[1]);
        (c.Lightf)(n, 0x1209, l.attenuation[2]);
    }
    let m = &f.material;
    (c.Materialfv)(FRONT_AND_BACK, 0x1200, m.ambient.as_ptr());
    (c.Materialfv)(FRONT_AND_BACK, 0x1201, m.diffuse.as_ptr());
    (c.Materialfv)(FRONT_AND_BACK, 0x1202, m.specular.as_ptr());
    (c.Materialfv)(FRONT_AND_BACK, 0x1600, m.emission.as_ptr());
    (c.Materialf)(FRONT_AND_BACK, 0x1601, m.shininess);
    (c.LightModelfv)(0x0B53, f.light_model_ambient.as_ptr());
    (c.MatrixMode)(PROJECTION);
    (c.LoadMatrixf)(f.projection.as_ptr());
    (c.MatrixMode)(MODELVIEW);
    (c.LoadMatrixf)(f.modelview.as_ptr());
}

/// Every active vertex input of the program, from the attribute of its
/// name: a generic input at the location GL gives it, a fixed-function
/// one (`gl_Vertex`, `gl_Normal`, `gl_Color`, `gl_MultiTexCoordN`)
/// through its array pointer.
pub(super) unsafe fn set_attributes(
    ctx: &Context,
    program: glow::Program,
    attributes: &[Attribute],
    frame: &mut GlFrame,
    made: &mut Made,
) -> Result<(), GlError> {
    let gl = &ctx.gl;
    for i in 0..gl.get_active_attributes(program) {
        let Some(a) = gl.get_active_attribute(program, i) else {
            continue;
        };
        let Some(data) = attributes.iter().find(|x| x.name == a.name) else {
            frame.unset.push(a.name.clone());
            continue;
        };
        let buffer = gl
            .create_buffer()
            .map_err(|e| GlError::Draw(format!("glGenBuffers: {e}")))?;
        made.buffers.push(buffer);
        gl.bind_buffer(glow::ARRAY_BUFFER, Some(buffer));
        let integer = is_integer(a.atype);
        let bytes: Vec<u8> = if integer {
            data.data
                .iter()
                .flat_map(|x| (*x as i32).to_le_bytes())
                .collect()
        } else {
            data.data.iter().flat_map(|x| x.to_le_bytes()).collect()
        };
        gl.buffer_data_u8_slice(glow::ARRAY_BUFFER, &bytes, glow::STATIC_DRAW);
        if a.name.starts_with("gl_") {
            if !fixed_array(ctx, &a.name) {
                frame.unset.push(a.name.clone());
            }
            continue;
        }
        let Some(location) = gl.get_attrib_location(program, &a.name) else {
            continue;
        };
        if integer {
            gl.vertex_attrib_pointer_i32(location, 4, glow::INT, 16, 0);
        } else if let Some(columns) = matrix_columns(a.atype) {
            // A matrix takes a location a column, each four floats here.
            for c in 0..columns {
                let at = location + c;
                let stride = 16 * columns as i32;
                gl.vertex_attrib_pointer_f32(at, 4, glow::FLOAT, false, stride, 16 * c as i32);
                gl.enable_vertex_attrib_array(at);
            }
            continue;
        } else {
            gl.vertex_attrib_pointer_f32(location, 4, glow::FLOAT, false, 16, 0);
        }
        gl.enable_vertex_attrib_array(location);
    }
    Ok(())
}

/// The columns of a matrix attribute type, `None` for another.
fn matrix_columns(t: u32) -> Option<u32> {
    Some(match t {
        glow::FLOAT_MAT2 | glow::FLOAT_MAT2x3 | glow::FLOAT_MAT2x4 => 2,
        glow::FLOAT_MAT3 | glow::FLOAT_MAT3x2 | glow::FLOAT_MAT3x4 => 3,
        glow::FLOAT_MAT4 | glow::FLOAT_MAT4x2 | glow::FLOAT_MAT4x3 => 4,
        _ => return None,
    })
}

/// A fixed-function input from the bound buffer (four floats a vertex);
/// false for one the draw does not feed.
pub(super) unsafe fn fixed_array(ctx: &Context, name: &str) -> bool {
    let Some(c) = &ctx.compat else {
        return false;
    };
    match name {
        "gl_Vertex" => {
            (c.EnableClientState)(0x8074);
            (c.VertexPointer)(4, glow::FLOAT, 16, std::ptr::null());
        }
        "gl_Normal" => {
            (c.EnableClientState)(0x8075);
            (c.NormalPointer)(glow::FLOAT, 16, std::ptr::null());
        }
        "gl_Color" => {
            (c.EnableClientState)(0x8076);
            (c.ColorPointer)(4, glow::FLOAT, 16, std::ptr::null());
        }
        n => match n
            .strip_prefix("gl_MultiTexCoord")
            .and_then(|k| k.parse::<u32>().ok())
        {
            Some(k) if k < 8 => {
                (c.ClientActiveTexture)(glow::TEXTURE0 + k);
                (c.EnableClientState)(0x8078);
                (c.TexCoordPointer)(4, glow::FLOAT, 16, std::ptr::null());
                (c.ClientActiveTexture)(glow::TEXTURE0);
            }
            _ => return false,
        },
    }
    true
}

fn is_integer(t: u32) -> bool {
    matches!(
        t,
        glow::INT
            | glow::INT_VEC2
            | glow::INT_VEC3
            | glow::INT_VEC4
            | glow::UNSIGNED_INT
            | glow::UNSIGNED_INT_VEC2
            | glow::UNSIGNED_INT_VEC3
            | glow::UNSIGNED_INT_VEC4
    )
}
