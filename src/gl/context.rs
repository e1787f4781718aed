//! An OpenGL context with no window system: EGL's surfaceless platform
//! (`EGL_MESA_platform_surfaceless`), a context made without a config
//! (`EGL_KHR_no_config_context`) and current without a surface
//! (`EGL_KHR_surfaceless_context`); the frame is drawn into a framebuffer
//! object of our own. EGL is loaded at run time, so a machine without it
//! builds and runs everything else.
//!
//! `glow` covers the core profile; the compatibility profile's
//! fixed-function calls, and `glClipControl`, are loaded here from EGL's
//! proc addresses.

use std::ffi::c_void;

use khronos_egl as egl;

use super::GlError;

/// `EGL_PLATFORM_SURFACELESS_MESA`.
const PLATFORM_SURFACELESS: egl::Enum = 0x31DD;
/// `EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT` and `..._COMPATIBILITY_...`.
const CORE_BIT: egl::Int = 0x1;
const COMPATIBILITY_BIT: egl::Int = 0x2;

/// Which profile a context has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GlProfile {
    /// GLSL 1.10 to 1.40 and `#version ... compatibility`: every built-in
    /// of the fixed-function state.
    Compatibility,
    Core,
}

impl GlProfile {
    /// The profile a shader's `#version` asks for: compatibility below 1.50
    /// (and without a `#version`, 1.10) or for `... compatibility`, else core.
    pub fn of_source(text: &str) -> GlProfile {
        let version = text
            .lines()
            .map(str::trim)
            .find(|l| l.starts_with('#') && l[1..].trim_start().starts_with("version"));
        let Some(line) = version else {
            return GlProfile::Compatibility;
        };
        let words: Vec<&str> = line[1..].split_whitespace().skip(1).collect();
        let number: u32 = words.first().and_then(|w| w.parse().ok()).unwrap_or(110);
        if number < 150 || words.get(1) == Some(&"compatibility") {
            GlProfile::Compatibility
        } else {
            GlProfile::Core
        }
    }
}

/// The fixed-function calls of the compatibility profile (GL 2.1, chapter
/// 2).
#[allow(non_snake_case)]
pub(super) struct Compat {
    pub MatrixMode: unsafe extern "system" fn(u32),
    pub LoadMatrixf: unsafe extern "system" fn(*const f32),
    pub Lightfv: unsafe extern "system" fn(u32, u32, *const f32),
    pub Lightf: unsafe extern "system" fn(u32, u32, f32),
    pub Materialfv: unsafe extern "system" fn(u32, u32, *const f32),
    pub Materialf: unsafe extern "system" fn(u32, u32, f32),
    pub LightModelfv: unsafe extern "system" fn(u32, *const f32),
    pub EnableClientState: unsafe extern "system" fn(u32),
    pub VertexPointer: unsafe extern "system" fn(i32, u32, i32, *const c_void),
    pub NormalPointer: unsafe extern "system" fn(u32, i32, *const c_void),
    pub ColorPointer: unsafe extern "system" fn(i32, u32, i32, *const c_void),
    pub TexCoordPointer: unsafe extern "system" fn(i32, u32, i32, *const c_void),
    pub ClientActiveTexture: unsafe extern "system" fn(u32),
    pub LightModeli: unsafe extern "system" fn(u32, i32),
    pub ShadeModel: unsafe extern "system" fn(u32),
    pub Fogi: unsafe extern "system" fn(u32, i32),
    pub Fogf: unsafe extern "system" fn(u32, f32),
    pub Fogfv: unsafe extern "system" fn(u32, *const f32),
    pub AlphaFunc: unsafe extern "system" fn(u32, f32),
    pub Color4fv: unsafe extern "system" fn(*const f32),
    pub ColorMaterial: unsafe extern "system" fn(u32, u32),
    pub Disable: unsafe extern "system" fn(u32),
    pub ClampColor: unsafe extern "system" fn(u32, u32),
    pub TexEnvi: unsafe extern "system" fn(u32, u32, i32),
    pub TexEnvfv: unsafe extern "system" fn(u32, u32, *const f32),
    pub TexGeni: unsafe extern "system" fn(u32, u32, i32),
    pub TexGenfv: unsafe extern "system" fn(u32, u32, *const f32),
    pub PushMatrix: unsafe extern "system" fn(),
    pub PopMatrix: unsafe extern "system" fn(),
}

/// A current GL context, with what it reports of itself.
pub struct Context {
    pub gl: glow::Context,
    pub(super) compat: Option<Compat>,
    /// `glClipControl` (core in 4.5) and `glProvokingVertex` (3.2), which
    /// glow does not have.
    pub(super) clip_control: unsafe extern "system" fn(u32, u32),
    pub(super) provoking_vertex: unsafe extern "system" fn(u32),
    /// `glGetProgramInterfaceiv` and `glGetProgramResourceiv` (4.3), which
    /// glow's wrapper of the latter reads back empty.
    pub(super) program_interface: unsafe extern "system" fn(u32, u32, u32, *mut i32),
    pub(super) program_resource:
        unsafe extern "system" fn(u32, u32, u32, i32, *const u32, i32, *mut i32, *mut i32),
    pub version: String,
    pub renderer: String,
    /// Programs linked by earlier draws ([`super::draw::Programs`]).
    pub(super) programs: std::cell::RefCell<super::draw::Programs>,
    /// Kept alive with the context (dropping them would unload EGL), and
    /// used to make it current again.
    egl: egl::DynamicInstance<egl::EGL1_5>,
    display: egl::Display,
    context: egl::Context,
}

impl Context {
    /// Makes this context current on this thread again (the worker keeps
    /// one per profile).
    pub(super) fn make_current(&self) -> Result<(), GlError> {
        self.egl
            .make_current(self.display, None, None, Some(self.context))
            .map_err(|e| GlError::NoContext(format!("eglMakeCurrent: {e}")))
    }

    /// Opens EGL's surfaceless display and makes a GL 4.5 context of
    /// `profile` current on this thread.
    pub fn new(profile: GlProfile) -> Result<Context, GlError> {
        // SAFETY: the library loaded is the system's libEGL, whose symbols
        // are the EGL 1.5 API the instance type declares (checked by
        // `load_required`).
        let egl = unsafe { egl::DynamicInstance::<egl::EGL1_5>::load_required() }
            .map_err(|e| GlError::NoDriver(format!("cannot load libEGL.so.1: {e}")))?;
        let no_context = |what: &str, e: egl::Error| GlError::NoContext(format!("{what}: {e}"));
        // SAFETY: the default display of the surfaceless platform takes no
        // native display; the attribute list is the empty, terminated one.
        let display = unsafe {
            egl.get_platform_display(
                PLATFORM_SURFACELESS,
                egl::DEFAULT_DISPLAY,
                &[egl::ATTRIB_NONE],
            )
        }
        .map_err(|e| {
            no_context(
                "no surfaceless EGL display (EGL_MESA_platform_surfaceless)",
                e,
            )
        })?;
        egl.initialize(display)
            .map_err(|e| no_context("eglInitialize", e))?;
        egl.bind_api(egl::OPENGL_API)
            .map_err(|e| no_context("eglBindAPI(EGL_OPENGL_API)", e))?;
        let mask = match profile {
            GlProfile::Compatibility => COMPATIBILITY_BIT,
            GlProfile::Core => CORE_BIT,
        };
        let attributes = [
            egl::CONTEXT_MAJOR_VERSION,
            4,
            egl::CONTEXT_MINOR_VERSION,
            5,
            egl::CONTEXT_OPENGL_PROFILE_MASK,
            mask,
            egl::CONTEXT_OPENGL_DEBUG,
            egl::TRUE as egl::Int,
            egl::NONE,
        ];
        // SAFETY: EGL_NO_CONFIG_KHR is the null config, which
        // EGL_KHR_no_config_context accepts.
        let no_config = unsafe { egl::Config::from_ptr(std::ptr::null_mut()) };
        let context = egl
            .create_context(display, no_config, None, &attributes)
            .map_err(|e| no_context(&format!("no GL 4.5 {profile:?} context"), e))?;
        egl.make_current(display, None, None, Some(context))
            .map_err(|e| no_context("eglMakeCurrent without a surface", e))?;
        let load = |name: &str| -> *const c_void {
            egl.get_proc_address(name)
                .map_or(std::ptr::null(), |f| f as *const c_void)
        };
        // SAFETY: the context is current on this thread, and every pointer
        // comes from eglGetProcAddress for the name glow asks.
        let gl = unsafe { glow::Context::from_loader_function(load) };
        let compat = match profile {
            GlProfile::Compatibility => Some(load_compat(&load)?),
            GlProfile::Core => None,
        };
        let required = |name: &str| {
            let p = load(name);
            if p.is_null() {
                Err(GlError::NoContext(format!("the GL driver has no `{name}`")))
            } else {
                Ok(p)
            }
        };
        // SAFETY: non-null proc addresses of glClipControl(GLenum, GLenum),
        // glProvokingVertex(GLenum), glGetProgramInterfaceiv(GLuint,
        // GLenum, GLenum, GLint*) and glGetProgramResourceiv(GLuint, GLenum,
        // GLuint, GLsizei, const GLenum*, GLsizei, GLsizei*, GLint*).
        let (clip_control, provoking_vertex, program_interface, program_resource) = unsafe {
            (
                std::mem::transmute::<*const c_void, unsafe extern "system" fn(u32, u32)>(
                    required("glClipControl")?,
                ),
                std::mem::transmute::<*const c_void, unsafe extern "system" fn(u32)>(required(
                    "glProvokingVertex",
                )?),
                std::mem::transmute::<
                    *const c_void,
                    unsafe extern "system" fn(u32, u32, u32, *mut i32),
                >(required("glGetProgramInterfaceiv")?),
                std::mem::transmute::<
                    *const c_void,
                    unsafe extern "system" fn(
                        u32,
                        u32,
                        u32,
                        i32,
                        *const u32,
                        i32,
                        *mut i32,
                        *mut i32,
                    ),
                >(required("glGetProgramResourceiv")?),
            )
        };
        use glow::HasContext;
        // SAFETY: a current context answers glGetString.
        let (version, renderer) = unsafe {
            (
                gl.get_parameter_string(glow::VERSION),
                gl.get_parameter_string(glow::RENDERER),
            )
        };
        Ok(Context {
            gl,
            compat,
            clip_control,
            provoking_vertex,
            program_interface,
            program_resource,
            version,
            renderer,
            programs: Default::default(),
            egl,
            display,
            context,
        })
    }
}

/// The compatibility profile's calls, by their proc addresses.
// Each transmute's target is the field's declared C signature, so an
// annotation at the call would only repeat it.
#[allow(clippy::missing_transmute_annotations)]
fn load_compat(load: &dyn Fn(&str) -> *const c_void) -> Result<Compat, GlError> {
    let get = |name: &str| -> Result<*const c_void, GlError> {
        let p = load(name);
        if p.is_null() {
            Err(GlError::NoContext(format!("the GL driver has no `{name}`")))
        } else {
            Ok(p)
        }
    };
    macro_rules! f {
        ($name:literal) => {
            // SAFETY: a non-null proc address of the named GL function,
            // whose C signature the field's type declares.
            unsafe { std::mem::transmute::<*const c_void, _>(get($name)?) }
        };
    }
    Ok(Compat {
        MatrixMode: f!("glMatrixMode"),
        LoadMatrixf: f!("glLoadMatrixf"),
        Lightfv: f!("glLightfv"),
        Lightf: f!("glLightf"),
        Materialfv: f!("glMaterialfv"),
        Materialf: f!("glMaterialf"),
        LightModelfv: f!("glLightModelfv"),
        EnableClientState: f!("glEnableClientState"),
        VertexPointer: f!("glVertexPointer"),
        NormalPointer: f!("glNormalPointer"),
        ColorPointer: f!("glColorPointer"),
        TexCoordPointer: f!("glTexCoordPointer"),
        ClientActiveTexture: f!("glClientActiveTexture"),
        LightModeli: f!("glLightModeli"),
        ShadeModel: f!("glShadeModel"),
        Fogi: f!("glFogi"),
        Fogf: f!("glFogf"),
        Fogfv: f!("glFogfv"),
        AlphaFunc: f!("glAlphaFunc"),
        Color4fv: f!("glColor4fv"),
        ColorMaterial: f!("glColorMaterial"),
        Disable: f!("glDisable"),
        ClampColor: f!("glClampColor"),
        TexEnvi: f!("glTexEnvi"),
        TexEnvfv: f!("glTexEnvfv"),
        TexGeni: f!("glTexGeni"),
        TexGenfv: f!("glTexGenfv"),
        PushMatrix: f!("glPushMatrix"),
        PopMatrix: f!("glPopMatrix"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_profile_follows_the_version() {
        assert_eq!(
            GlProfile::of_source("void main() {}"),
            GlProfile::Compatibility
        );
        assert_eq!(
            GlProfile::of_source("#version 120\n"),
            GlProfile::Compatibility
        );
        assert_eq!(
            GlProfile::of_source("// x\n#version 140\n"),
            GlProfile::Compatibility
        );
        assert_eq!(GlProfile::of_source("#version 150\n"), GlProfile::Core);
        assert_eq!(GlProfile::of_source("#version 330 core\n"), GlProfile::Core);
        assert_eq!(
            GlProfile::of_source("#version 330 compatibility\n"),
            GlProfile::Compatibility
        );
        assert_eq!(GlProfile::of_source("  #  version 420\n"), GlProfile::Core);
    }
}
