//! One draw on a current context: the shaders compiled and linked as
//! written, every input set through GL's own interface (attribute and
//! uniform locations, the block offsets and strides the driver reports,
//! the fixed-function calls), the frame drawn into an RGBA32F framebuffer
//! with a 32-bit float depth buffer and read back. Every object made here
//! is deleted before it returns, so the context serves the next draw.

use std::sync::{Arc, Mutex};
use std::time::Instant;

use glow::HasContext;

use super::context::Context;
use super::fixed::{reset_fixed, set_fixed_arrays, set_fixed_function, set_fixed_textures};
use super::inputs::{set_attributes, set_fixed};
use super::uniforms::{set_textures, set_uniforms};
use super::{GlDraw, GlError, GlFrame};

/// `GL_UPPER_LEFT`, `GL_ZERO_TO_ONE` (glClipControl) and
/// `GL_FIRST_VERTEX_CONVENTION` (glProvokingVertex): Vulkan's conventions.
const UPPER_LEFT: u32 = 0x8CA2;
const ZERO_TO_ONE: u32 = 0x935F;
const FIRST_VERTEX_CONVENTION: u32 = 0x8E4D;

/// The debug-output messages of a context, as its callback receives them.
pub(super) type Messages = Arc<Mutex<Vec<String>>>;

/// Turns debug output on for `ctx`: every message is kept, in order.
pub(super) fn listen(ctx: &mut Context) -> Messages {
    let messages: Messages = Arc::default();
    let sink = messages.clone();
    // SAFETY: the context is current on this thread; the callback only
    // appends to a vector behind a mutex.
    unsafe {
        ctx.gl.enable(glow::DEBUG_OUTPUT);
        ctx.gl.enable(glow::DEBUG_OUTPUT_SYNCHRONOUS);
        ctx.gl
            .debug_message_callback(move |_, kind, id, severity, msg| {
                let level = match severity {
                    glow::DEBUG_SEVERITY_HIGH => "high",
                    glow::DEBUG_SEVERITY_MEDIUM => "medium",
                    glow::DEBUG_SEVERITY_LOW => "low",
                    _ => "notification",
                };
                if let Ok(mut v) = sink.lock() {
                    v.push(format!(
                        "debug output ({level}, type {kind:#x}, id {id}): {msg}"
                    ));
                }
            });
    }
    messages
}

/// Draws `d`. An `Err` is a draw that could not be made at all; shaders
/// the driver refuses are a frame with their logs and no pixels.
pub(super) fn draw(ctx: &Context, messages: &Messages, d: &GlDraw) -> Result<GlFrame, GlError> {
    let mut frame = GlFrame {
        version: ctx.version.clone(),
        renderer: ctx.renderer.clone(),
        width: d.width,
        height: d.height,
        ..GlFrame::default()
    };
    if let Ok(mut m) = messages.lock() {
        m.clear();
    }
    // SAFETY: the context is current on this thread, every object used is
    // made here and deleted before returning (a linked program is kept in
    // the context's `programs`, which deletes it when it lets it go), and
    // every slice passed has the length its call reads.
    let result = unsafe { draw_current(ctx, d, &mut frame) };
    // SAFETY: as above; glGetError only reads the context's error flag.
    unsafe {
        loop {
            match ctx.gl.get_error() {
                glow::NO_ERROR => break,
                e => frame.messages.push(format!("glGetError: {e:#x}")),
            }
        }
    }
    if let Ok(m) = messages.lock() {
        frame.messages.splice(0..0, m.iter().cloned());
    }
    result.map(|()| frame)
}

/// Programs that compiled and linked, by their shaders' texts, kept for
/// the draws after: a probe draws one stage batch after batch, and
/// llvmpipe compiling the program again for each is most of a draw's
/// time. Each draw sets every input again (attributes, uniforms,
/// textures), so a reused program keeps nothing of the draw before but
/// what GL's link made.
#[derive(Default)]
pub(crate) struct Programs {
    linked: Vec<(u64, Linked)>,
}

/// Programs kept at most: a run goes stage by stage.
const KEPT_PROGRAMS: usize = 8;

/// A linked program, its shaders and what compiling them said.
struct Linked {
    program: glow::Program,
    shaders: Vec<glow::Shader>,
    logs: [String; 3],
}

impl Programs {
    fn key(d: &GlDraw) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        (&d.vertex, &d.fragment).hash(&mut h);
        h.finish()
    }

    /// The program of `d`'s shaders linked before, with its logs in
    /// `frame`.
    fn get(&self, d: &GlDraw, frame: &mut GlFrame) -> Option<glow::Program> {
        let key = Self::key(d);
        let (_, l) = self.linked.iter().find(|(k, _)| *k == key)?;
        [frame.vertex_log, frame.fragment_log, frame.link_log] = l.logs.clone();
        (frame.compiled, frame.linked) = (true, true);
        Some(l.program)
    }

    /// Keeps the program `made` linked for `d`, the oldest kept one
    /// deleted past [`KEPT_PROGRAMS`].
    unsafe fn keep(&mut self, gl: &glow::Context, d: &GlDraw, frame: &GlFrame, made: &mut Made) {
        let Some(program) = made.program.take() else {
            return;
        };
        if self.linked.len() >= KEPT_PROGRAMS {
            let (_, old) = self.linked.remove(0);
            gl.delete_program(old.program);
            for s in old.shaders {
                gl.delete_shader(s);
            }
        }
        let logs = [
            frame.vertex_log.clone(),
            frame.fragment_log.clone(),
            frame.link_log.clone(),
        ];
        let shaders = std::mem::take(&mut made.shaders);
        self.linked.push((
            Self::key(d),
            Linked {
                program,
                shaders,
                logs,
            },
        ));
    }
}

/// What a draw made, to delete.
#[derive(Default)]
pub(super) struct Made {
    shaders: Vec<glow::Shader>,
    program: Option<glow::Program>,
    pub(super) buffers: Vec<glow::Buffer>,
    pub(super) textures: Vec<glow::Texture>,
    vertex_array: Option<glow::VertexArray>,
    framebuffer: Option<glow::Framebuffer>,
    depth: Option<glow::Renderbuffer>,
}

impl Made {
    unsafe fn delete(self, gl: &glow::Context) {
        gl.use_program(None);
        gl.bind_framebuffer(glow::FRAMEBUFFER, None);
        for s in self.shaders {
            gl.delete_shader(s);
        }
        if let Some(p) = self.program {
            gl.delete_program(p);
        }
        for b in self.buffers {
            gl.delete_buffer(b);
        }
        for t in self.textures {
            gl.delete_texture(t);
        }
        if let Some(v) = self.vertex_array {
            gl.delete_vertex_array(v);
        }
        if let Some(f) = self.framebuffer {
            gl.delete_framebuffer(f);
        }
        if let Some(r) = self.depth {
            gl.delete_renderbuffer(r);
        }
    }
}

unsafe fn draw_current(ctx: &Context, d: &GlDraw, frame: &mut GlFrame) -> Result<(), GlError> {
    let mut made = Made::default();
    let r = draw_with(ctx, d, frame, &mut made);
    made.delete(&ctx.gl);
    r
}

/// Compiles and links `d`'s shaders (their logs in `frame`): the program,
/// kept for later draws, or `None` where a shader failed or one is
/// missing.
unsafe fn link(
    ctx: &Context,
    d: &GlDraw,
    frame: &mut GlFrame,
    made: &mut Made,
) -> Result<Option<glow::Program>, GlError> {
    let gl = &ctx.gl;
    let fail = |what: &str, e: String| GlError::Draw(format!("{what}: {e}"));
    let program = gl
        .create_program()
        .map_err(|e| fail("glCreateProgram", e))?;
    made.program = Some(program);
    let mut compiled = true;
    for (kind, text, log) in [
        (glow::VERTEX_SHADER, &d.vertex, &mut frame.vertex_log),
        (glow::FRAGMENT_SHADER, &d.fragment, &mut frame.fragment_log),
    ] {
        if text.is_empty() {
            continue;
        }
        let s = gl
            .create_shader(kind)
            .map_err(|e| fail("glCreateShader", e))?;
        made.shaders.push(s);
        gl.shader_source(s, text);
        gl.compile_shader(s);
        *log = gl.get_shader_info_log(s);
        compiled &= gl.get_shader_compile_status(s);
        gl.attach_shader(program, s);
    }
    frame.compiled = compiled;
    if !compiled || d.vertex.is_empty() || d.fragment.is_empty() {
        return Ok(None);
    }
    gl.link_program(program);
    frame.link_log = gl.get_program_info_log(program);
    frame.linked = gl.get_program_link_status(program);
    if !frame.linked {
        return Ok(None);
    }
    ctx.programs.borrow_mut().keep(gl, d, frame, made);
    Ok(Some(program))
}

unsafe fn draw_with(
    ctx: &Context,
    d: &GlDraw,
    frame: &mut GlFrame,
    made: &mut Made,
) -> Result<(), GlError> {
    let gl = &ctx.gl;
    let fail = |what: &str, e: String| GlError::Draw(format!("{what}: {e}"));
    let program = if d.fixed_function.is_some() {
        None
    } else {
        let kept = ctx.programs.borrow().get(d, frame);
        match kept {
            Some(p) => Some(p),
            None => match link(ctx, d, frame, made)? {
                Some(p) => Some(p),
                None => return Ok(()),
            },
        }
    };
    gl.use_program(program);
    if let Some(c) = &ctx.compat {
        reset_fixed(ctx, c);
    }
    if let (Some(c), Some(f)) = (&ctx.compat, &d.fixed) {
        set_fixed(c, f);
    }
    let vao = gl
        .create_vertex_array()
        .map_err(|e| fail("glGenVertexArrays", e))?;
    made.vertex_array = Some(vao);
    gl.bind_vertex_array(Some(vao));
    // The target first: making it binds a texture to unit 0, where the
    // program's first sampler then goes.
    target(gl, d.width, d.height, made)?;
    match (program, &d.fixed_function, &ctx.compat) {
        (Some(program), _, _) => {
            set_attributes(ctx, program, &d.attributes, frame, made)?;
            set_uniforms(gl, program, d, frame, made)?;
            set_textures(gl, program, &d.textures, frame, made)?;
        }
        (None, Some(f), Some(c)) => {
            set_fixed_function(ctx, c, f);
            set_fixed_textures(ctx, c, &f.textures, &d.textures, made)?;
            set_fixed_arrays(ctx, &d.attributes, made)?;
            frame.compiled = true;
            frame.linked = true;
        }
        (None, _, _) => {
            return Err(GlError::Draw(
                "a fixed-function draw needs a compatibility context".into(),
            ))
        }
    }
    let indices = gl.create_buffer().map_err(|e| fail("glGenBuffers", e))?;
    made.buffers.push(indices);
    gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(indices));
    let bytes: Vec<u8> = d.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
    gl.buffer_data_u8_slice(glow::ELEMENT_ARRAY_BUFFER, &bytes, glow::STATIC_DRAW);
    frame.written = program.map_or(4, |p| output_components(ctx, p));
    let w = frame.written;
    gl.color_mask(w > 0, w > 1, w > 2, w > 3);
    (ctx.clip_control)(UPPER_LEFT, ZERO_TO_ONE);
    (ctx.provoking_vertex)(FIRST_VERTEX_CONVENTION);
    gl.viewport(0, 0, d.width as i32, d.height as i32);
    // A probe's points each own a pixel, and a point at depth 1 (a
    // skybox's `pos.xyww`) is drawn, as on the device's probe.
    if d.read_depth {
        gl.enable(glow::DEPTH_TEST);
        gl.depth_func(glow::ALWAYS);
    } else if d.points {
        gl.disable(glow::DEPTH_TEST);
    } else {
        gl.enable(glow::DEPTH_TEST);
        gl.depth_func(glow::LESS);
    }
    gl.disable(glow::CULL_FACE);
    let start = Instant::now();
    let c = d.clear.map(|x| x as f32);
    gl.clear_color(c[0], c[1], c[2], c[3]);
    gl.clear_depth_f32(if d.read_depth {
        crate::scene::texture::DEPTH_SENTINEL
    } else {
        1.0
    });
    // The clear writes every channel (the mask applies to clears too).
    gl.color_mask(true, true, true, true);
    gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
    gl.color_mask(w > 0, w > 1, w > 2, w > 3);
    if d.viewports.is_empty() {
        gl.draw_elements(
            if d.points {
                glow::POINTS
            } else {
                glow::TRIANGLES
            },
            d.indices.len() as i32,
            glow::UNSIGNED_INT,
            0,
        );
    } else {
        // A vertex probe: vertex i alone, as a point, in its own 1x1
        // viewport (window y counts from the bottom, which glClipControl's
        // upper-left origin makes the read-back's first row).
        // The viewport does not bound rasterization: a point on its side
        // would reach the next case's pixel without the scissor.
        gl.enable(glow::SCISSOR_TEST);
        for (i, (x, y)) in d.viewports.iter().enumerate().take(d.indices.len()) {
            gl.viewport(*x as i32, *y as i32, 1, 1);
            gl.scissor(*x as i32, *y as i32, 1, 1);
            gl.draw_elements(glow::POINTS, 1, glow::UNSIGNED_INT, (4 * i) as i32);
        }
        gl.disable(glow::SCISSOR_TEST);
    }
    gl.color_mask(true, true, true, true);
    let mut raw = vec![0u8; d.width as usize * d.height as usize * 16];
    gl.read_pixels(
        0,
        0,
        d.width as i32,
        d.height as i32,
        glow::RGBA,
        glow::FLOAT,
        glow::PixelPackData::Slice(Some(&mut raw)),
    );
    if d.read_depth {
        let mut raw = vec![0u8; d.width as usize * d.height as usize * 4];
        gl.read_pixels(
            0,
            0,
            d.width as i32,
            d.height as i32,
            glow::DEPTH_COMPONENT,
            glow::FLOAT,
            glow::PixelPackData::Slice(Some(&mut raw)),
        );
        frame.depth = Some(
            raw.chunks_exact(4)
                .map(|z| f32::from_le_bytes(z.try_into().expect("4 bytes")))
                .collect(),
        );
    }
    frame.draw_ms = (start.elapsed().as_secs_f64() * 1e5).round() / 1e2;
    frame.pixels = raw
        .chunks_exact(16)
        .map(|p| {
            std::array::from_fn(|c| f32::from_le_bytes(p[4 * c..4 * c + 4].try_into().unwrap()))
        })
        .collect();
    Ok(())
}

/// The components of the program's output at location 0 (4 for a
/// built-in `gl_FragColor`, which is no program resource, or where GL
/// reports none).
unsafe fn output_components(ctx: &Context, program: glow::Program) -> u32 {
    const PROGRAM_OUTPUT: u32 = 0x92E4;
    const ACTIVE_RESOURCES: u32 = 0x92F5;
    const TYPE: u32 = 0x92FA;
    const LOCATION: u32 = 0x930E;
    let id = program.0.get();
    let mut count = 0;
    (ctx.program_interface)(id, PROGRAM_OUTPUT, ACTIVE_RESOURCES, &mut count);
    for i in 0..count.max(0) as u32 {
        let props = [TYPE, LOCATION];
        let mut v = [0i32; 2];
        let mut n = 0;
        (ctx.program_resource)(
            id,
            PROGRAM_OUTPUT,
            i,
            2,
            props.as_ptr(),
            2,
            &mut n,
            v.as_mut_ptr(),
        );
        if n == 2 && v[1] == 0 {
            return match v[0] as u32 {
                glow::FLOAT | glow::INT | glow::UNSIGNED_INT => 1,
                glow::FLOAT_VEC2 | glow::INT_VEC2 | glow::UNSIGNED_INT_VEC2 => 2,
                glow::FLOAT_VEC3 | glow::INT_VEC3 | glow::UNSIGNED_INT_VEC3 => 3,
                _ => 4,
            };
        }
    }
    4
}

/// The colour and depth targets, bound.
unsafe fn target(gl: &glow::Context, w: u32, h: u32, made: &mut Made) -> Result<(), GlError> {
    let fail = |what: &str, e: String| GlError::Draw(format!("{what}: {e}"));
    let colour = gl.create_texture().map_err(|e| fail("glGenTextures", e))?;
    made.textures.push(colour);
    gl.bind_texture(glow::TEXTURE_2D, Some(colour));
    gl.tex_image_2d(
        glow::TEXTURE_2D,
        0,
        glow::RGBA32F as i32,
        w as i32,
        h as i32,
        0,
        glow::RGBA,
        glow::FLOAT,
        glow::PixelUnpackData::Slice(None),
    );
    gl.tex_parameter_i32(
        glow::TEXTURE_2D,
        glow::TEXTURE_MIN_FILTER,
        glow::NEAREST as i32,
    );
    gl.tex_parameter_i32(
        glow::TEXTURE_2D,
        glow::TEXTURE_MAG_FILTER,
        glow::NEAREST as i32,
    );
    let depth = gl
        .create_renderbuffer()
        .map_err(|e| fail("glGenRenderbuffers", e))?;
    made.depth = Some(depth);
    gl.bind_renderbuffer(glow::RENDERBUFFER, Some(depth));
    gl.renderbuffer_storage(
        glow::RENDERBUFFER,
        glow::DEPTH_COMPONENT32F,
        w as i32,
        h as i32,
    );
    let fb = gl
        .create_framebuffer()
        .map_err(|e| fail("glGenFramebuffers", e))?;
    made.framebuffer = Some(fb);
    gl.bind_framebuffer(glow::FRAMEBUFFER, Some(fb));
    gl.framebuffer_texture_2d(
        glow::FRAMEBUFFER,
        glow::COLOR_ATTACHMENT0,
        glow::TEXTURE_2D,
        Some(colour),
        0,
    );
    gl.framebuffer_renderbuffer(
        glow::FRAMEBUFFER,
        glow::DEPTH_ATTACHMENT,
        glow::RENDERBUFFER,
        Some(depth),
    );
    match gl.check_framebuffer_status(glow::FRAMEBUFFER) {
        glow::FRAMEBUFFER_COMPLETE => Ok(()),
        s => Err(GlError::Draw(format!(
            "the RGBA32F framebuffer is incomplete ({s:#x})"
        ))),
    }
}
