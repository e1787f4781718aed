//! The OpenGL oracle: the original GLSL, as written, compiled and drawn by
//! the GL driver (Mesa's llvmpipe through EGL, headless), a leaf beside
//! [`crate::gpu`]: it knows GL draws, not the port, scenes or the manifest.
//!
//! Its inputs go in through GL's own interface, never through the port's
//! tables: attributes by `glGetAttribLocation`, loose uniforms by
//! `glGetUniformLocation`, uniform blocks at the offsets and strides the
//! driver reports, the fixed-function state through the compatibility
//! profile's calls. So a fault of the port, of our std140 rules or of the
//! packer shows as a difference between this frame and wgpu's.
//!
//! GL's conventions are made Vulkan's explicitly: `glClipControl(
//! GL_UPPER_LEFT, GL_ZERO_TO_ONE)` puts the window origin at the top left
//! (row 0 of the read-back is the top row, as wgpu's) and clip-space depth
//! in [0, 1] (the scenes' projection matrices are wgpu's).
//!
//! A driver can crash or hang on a hostile shader: the draw runs in a child
//! process ([`Worker`]: this binary's hidden `__gl-worker` command), so a
//! crash, a signal or a time-out is that draw's error, and the run goes on.

mod context;
mod draw;
mod fixed;
mod inputs;
mod log;
mod source;
mod uniforms;
mod worker;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

pub use context::GlProfile;
pub use log::{parse_log, Level, LogLine};
pub use source::{compose, Composed};
pub use worker::{worker_main, Worker, WORKER_COMMAND};

/// What the oracle needs of a machine, for the message where it lacks it.
pub const NEEDS: &str = "the OpenGL oracle needs an OpenGL 4.5 context through EGL's surfaceless \
    platform: on Debian, Mesa's `libegl1 libegl-mesa0 libgl1-mesa-dri` (scripts/setup.sh \
    installs them)";

/// Why the GL side drew nothing.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum GlError {
    /// No EGL library on the machine.
    NoDriver(String),
    /// No surfaceless display, or no context of the version needed.
    NoContext(String),
    /// A GL call failed while drawing.
    Draw(String),
    /// The worker crashed, was killed by a signal or ran past its limit.
    Crashed(String),
    /// The request or the result could not be passed to or from the worker.
    Io(String),
}

impl GlError {
    /// Whether the oracle cannot run at all here (rather than failing on
    /// one draw).
    pub fn unavailable(&self) -> bool {
        matches!(self, GlError::NoDriver(_) | GlError::NoContext(_))
    }
}

impl std::fmt::Display for GlError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GlError::NoDriver(e) => write!(f, "no OpenGL driver: {e}"),
            GlError::NoContext(e) => write!(f, "no OpenGL context: {e}"),
            GlError::Draw(e) => write!(f, "the OpenGL draw failed: {e}"),
            GlError::Crashed(e) => write!(f, "the OpenGL worker failed: {e}"),
            GlError::Io(e) => write!(f, "the OpenGL worker could not be reached: {e}"),
        }
    }
}

/// One draw of a vertex and a fragment shader, as plain data. With one of
/// the two texts empty it is a compile of the other alone: its log and
/// status, no link and no frame.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GlDraw {
    pub profile: Option<GlProfile>,
    /// The shaders' texts as GL compiles them ([`compose`]).
    pub vertex: String,
    pub fragment: String,
    /// Vertex inputs by their GLSL name (`aPos`, or `gl_Vertex` for a
    /// fixed-function array), four values a vertex.
    pub attributes: Vec<Attribute>,
    pub indices: Vec<u32>,
    /// Uniform values by the keys the manifest gives them (`Block.member`,
    /// a loose uniform `VertexUniforms.name` or `FragmentUniforms.name`),
    /// flat: a matrix column by column, an array element by element.
    pub values: BTreeMap<String, Vec<f64>>,
    /// The fixed-function state, for a compatibility context.
    pub fixed: Option<FixedState>,
    /// Draw with no program: GL's own fixed-function pipeline, with these
    /// enables over `fixed` (both shader texts empty).
    #[serde(default)]
    pub fixed_function: Option<FixedFunction>,
    pub textures: Vec<Texture>,
    pub width: u32,
    pub height: u32,
    pub clear: [f64; 4],
    /// Draw the vertices as points (a probe: one case a pixel), not the
    /// indices' triangles.
    #[serde(default)]
    pub points: bool,
    /// Per vertex, a 1x1 viewport `(x, y)` its point alone is drawn into
    /// (a vertex probe); empty: one draw over the whole target.
    #[serde(default)]
    pub viewports: Vec<(u32, u32)>,
    /// Read the depth buffer back ([`GlFrame::depth`]): every fragment
    /// writes its depth (`GL_ALWAYS`) over
    /// [`crate::scene::texture::DEPTH_SENTINEL`], the colour masked (a depth-only
    /// stage's probe).
    #[serde(default)]
    pub read_depth: bool,
}

/// One vertex input's values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Attribute {
    pub name: String,
    /// Four values a vertex.
    pub data: Vec<f32>,
}

/// OpenGL 2.1's fixed-function state: what `gl_ModelViewMatrix`,
/// `gl_LightSource[i]`, `gl_FrontMaterial` and `gl_LightModel` read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FixedState {
    /// Column-major.
    pub modelview: [f32; 16],
    pub projection: [f32; 16],
    /// GL's eight lights, in eye space as GL stores them (each set with the
    /// identity model-view current, so GL keeps them as given).
    pub lights: Vec<GlLight>,
    pub material: GlMaterial,
    pub light_model_ambient: [f32; 4],
}

/// What an application enables for GL's fixed-function pipeline to draw
/// with no shader (`glEnable`, `glLightModel`, `glShadeModel`, `glFog`,
/// `glAlphaFunc`, `glColor`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FixedFunction {
    /// `GL_LIGHT0` to this one less enabled; 0: `GL_LIGHTING` disabled.
    pub lights: u32,
    pub local_viewer: bool,
    pub normalize: bool,
    pub rescale_normal: bool,
    pub two_side: bool,
    pub separate_specular: bool,
    /// `glColorMaterial(face, mode)`, `GL_COLOR_MATERIAL` enabled.
    pub color_material: Option<(u32, u32)>,
    pub flat: bool,
    /// The current colour.
    pub color: [f32; 4],
    pub fog: Option<GlFog>,
    /// `glAlphaFunc(func, ref)`, `GL_ALPHA_TEST` enabled.
    pub alpha_test: Option<(u32, f32)>,
    /// The enabled texture units, each sampling the draw's texture of
    /// sampler `ffTexture<unit>`.
    pub textures: Vec<GlTexUnit>,
}

/// One texture unit of a fixed-function draw.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlTexUnit {
    pub unit: u32,
    /// `GL_TEXTURE_ENV_MODE`.
    pub env: u32,
    /// `GL_TEXTURE_ENV_COLOR`.
    pub color: [f32; 4],
    /// The texture matrix, column-major.
    pub matrix: Option<[f32; 16]>,
    pub texgen: Option<GlTexGen>,
}

/// `glTexGen` of s and t.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlTexGen {
    /// `GL_TEXTURE_GEN_MODE`.
    pub mode: u32,
    /// `GL_OBJECT_PLANE` or `GL_EYE_PLANE` (none for a sphere map).
    pub plane: Option<u32>,
    pub s: [f32; 4],
    pub t: [f32; 4],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlFog {
    /// `GL_LINEAR`, `GL_EXP` or `GL_EXP2`.
    pub mode: u32,
    pub start: f32,
    pub end: f32,
    pub density: f32,
    pub color: [f32; 4],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlLight {
    pub ambient: [f32; 4],
    pub diffuse: [f32; 4],
    pub specular: [f32; 4],
    pub position: [f32; 4],
    pub spot_direction: [f32; 3],
    pub spot_exponent: f32,
    pub spot_cutoff: f32,
    /// Constant, linear and quadratic.
    pub attenuation: [f32; 3],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlMaterial {
    pub ambient: [f32; 4],
    pub diffuse: [f32; 4],
    pub specular: [f32; 4],
    pub emission: [f32; 4],
    pub shininess: f32,
}

const IDENTITY: [f32; 16] = [
    1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
];

/// GL's initial state (the OpenGL 2.1 specification, tables 6.9 to 6.11),
/// with no light set.
impl Default for FixedState {
    fn default() -> Self {
        FixedState {
            modelview: IDENTITY,
            projection: IDENTITY,
            lights: Vec::new(),
            material: GlMaterial::default(),
            light_model_ambient: [0.2, 0.2, 0.2, 1.0],
        }
    }
}

/// The initial state of a light other than `GL_LIGHT0`.
impl Default for GlLight {
    fn default() -> Self {
        GlLight {
            ambient: [0.0, 0.0, 0.0, 1.0],
            diffuse: [0.0, 0.0, 0.0, 1.0],
            specular: [0.0, 0.0, 0.0, 1.0],
            position: [0.0, 0.0, 1.0, 0.0],
            spot_direction: [0.0, 0.0, -1.0],
            spot_exponent: 0.0,
            spot_cutoff: 180.0,
            attenuation: [1.0, 0.0, 0.0],
        }
    }
}

impl Default for GlMaterial {
    fn default() -> Self {
        GlMaterial {
            ambient: [0.2, 0.2, 0.2, 1.0],
            diffuse: [0.8, 0.8, 0.8, 1.0],
            specular: [0.0, 0.0, 0.0, 1.0],
            emission: [0.0, 0.0, 0.0, 1.0],
            shininess: 0.0,
        }
    }
}

/// A 2D texture bound to the sampler the shader names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Texture {
    /// The sampler uniform as the shader writes it (`texUnit`,
    /// `material.diffuse`, `shadows[1]`).
    pub sampler: String,
    pub width: u32,
    pub height: u32,
    /// RGBA8, row 0 first (as the texels a GL application uploads).
    pub texels: Vec<u8>,
    pub linear: bool,
    /// `GL_REPEAT`, `GL_CLAMP_TO_EDGE` or `GL_MIRRORED_REPEAT`.
    pub wrap: u32,
}

/// What the driver made of a draw.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GlFrame {
    /// `GL_VERSION` and `GL_RENDERER`.
    pub version: String,
    pub renderer: String,
    /// The info logs of the two compiles and the link.
    pub vertex_log: String,
    pub fragment_log: String,
    pub link_log: String,
    /// Whether every shader given compiled.
    pub compiled: bool,
    /// Whether the shaders compiled and linked.
    pub linked: bool,
    /// Every debug-output message and `glGetError` of the draw, in order.
    pub messages: Vec<String>,
    /// Active uniforms of the program that no value was given for, by
    /// GL's name (an error of the request).
    pub unset: Vec<String>,
    /// Row 0 the top row; empty when nothing was drawn.
    pub pixels: Vec<[f32; 4]>,
    /// The depth buffer, row 0 the top row, where the draw asked for it.
    #[serde(default)]
    pub depth: Option<Vec<f32>>,
    /// How many channels the program's colour output (location 0) has
    /// (`out vec3` writes 3): the others are masked, keeping the clear
    /// colour, since GL leaves them undefined.
    pub written: u32,
    pub width: u32,
    pub height: u32,
    /// The draw and read-back, in milliseconds (the program's compile and
    /// link, and the context, excluded).
    pub draw_ms: f64,
}
