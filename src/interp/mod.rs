//! A CPU evaluation of any program: the ported stage's naga IR `Module`
//! interpreted over [`Bounded`] numbers, an f64 value beside the error an
//! f32 device may make computing it (the reference's number type, with the
//! same per-operation rules and the device family's [`Profile`]).
//!
//! It is the oracle for a shader no lighting model describes: each output
//! comes with its bound, and a correct device's value lies within it. It
//! evaluates the port, so a device away from it points at naga's back end
//! or the driver, and OpenGL away from it at the port (or GL's driver).
//!
//! An evaluation ends in one of four ways ([`Outcome`]): values; the
//! fragment discarded; `unstable`, where the specifications leave the
//! result undefined (NaN, division by zero, `normalize(0)`, `pow` of a
//! negative base, a loop past [`LOOP_CAP`]); `unsupported`, an IR construct
//! this evaluator does not know (never a pass). A branch or a step whose
//! margin lies inside its bound leaves the values but names the ambiguity:
//! the device may have gone the other way.

mod eval;
mod image;
mod math;
mod ops;
mod quad;
mod scene;
mod value;

use std::borrow::Cow;

use naga::{AddressSpace, Binding, BuiltIn, Module, ShaderStage, TypeInner};

use crate::reference::num::Num;
pub use crate::reference::num::{Bounded, Profile};
use crate::reference::texture::RefTexture;
use crate::scene::texture::TexImage;
pub use image::DEPTH;
pub use scene::{flat_locations, vertices, SceneFragment};
use value::{Sc, Value};

/// Iterations one loop may run before the case is `unstable`.
pub const LOOP_CAP: usize = 4096;

/// Statements one case may execute in all.
pub const STEP_CAP: u64 = 2_000_000;

/// Why an evaluation stopped early.
#[derive(Debug, Clone, PartialEq)]
enum Stop {
    Unsupported(String),
    Unstable(String),
    Kill,
    /// A derivative whose result the quad's other invocations decide
    /// ([`quad`]): where it was met, and its operand here.
    Derivative(Box<quad::Need>),
}

/// What an evaluation noticed without stopping.
#[derive(Debug, Default)]
struct Flags {
    ambiguous: Option<String>,
}

impl Flags {
    fn ambiguous(&mut self, why: String) {
        self.ambiguous.get_or_insert(why);
    }
}

/// One output of a stage: its location and components (integers and
/// booleans as exact floats).
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    pub location: u32,
    pub value: Vec<Bounded>,
}

/// How the evaluation of one case ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Values {
        outputs: Vec<Output>,
        /// A vertex stage's clip-space position.
        position: Option<Vec<Bounded>>,
        /// A fragment stage's `gl_FragDepth`, where it writes one.
        depth: Option<Bounded>,
        /// A comparison or step inside its bound: the first one met.
        ambiguous: Option<String>,
    },
    Discarded,
    Unstable(String),
    Unsupported(String),
}

/// Why a stage cannot be evaluated at all.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    NoEntryPoint(ShaderStage),
    Unsupported(String),
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Error::NoEntryPoint(s) => write!(f, "the module has no {s:?} entry point"),
            Error::Unsupported(w) => write!(f, "cannot evaluate {w}"),
        }
    }
}

impl std::error::Error for Error {}

/// A stage with its uniform values: evaluate it case by case. It borrows
/// its module, or owns it (`Stage<'static>`, [`Stage::owned`]) where it
/// outlives the caller's (a scene's fragment stage, kept by the frame's
/// reference).
pub struct Stage<'a> {
    module: Cow<'a, Module>,
    entry: usize,
    globals: Vec<Option<Value>>,
    profile: Profile,
    /// A frame's textures by binding; `None`: the probe's white ones.
    textures: Option<Vec<(u32, RefTexture)>>,
    /// Whether the stage takes derivatives: a fragment is then evaluated
    /// in its 2x2 quad.
    derivatives: bool,
}

/// The inputs of one fragment case: values by location (the probe draws
/// a point, so nothing is interpolated), and the fragment's position.
#[derive(Debug, Clone)]
pub struct FragmentCase<'a> {
    pub inputs: &'a [(u32, Vec<f32>)],
    pub frag_coord: [f32; 4],
}

/// The inputs of one vertex case: attributes by location, and the
/// vertex's index in its draw.
#[derive(Debug, Clone)]
pub struct VertexCase<'a> {
    pub inputs: &'a [(u32, Vec<f32>)],
    pub vertex_index: u32,
}

/// A stage's inputs at their locations: exact f32 values (a probe's
/// case), or values with bounds (interpolated in a frame).
#[derive(Debug, Clone, Copy)]
enum Inputs<'a> {
    Exact(&'a [(u32, Vec<f32>)]),
    Bounded(&'a [(u32, Vec<Bounded>)]),
}

/// What an entry point's inputs and built-in inputs read.
#[derive(Clone)]
struct Case<'a> {
    inputs: Inputs<'a>,
    frag_coord: [Bounded; 4],
    front_facing: bool,
    vertex_index: u32,
}

impl<'a> Stage<'a> {
    /// The `stage` entry point of `module`, its uniform blocks read from
    /// `uniforms` (bytes by binding, group 0, at the IR's layout).
    pub fn new(
        module: &'a Module,
        stage: ShaderStage,
        uniforms: &[(u32, &[u8])],
        profile: Profile,
    ) -> Result<Self, Error> {
        Self::of(Cow::Borrowed(module), stage, uniforms, profile)
    }

    fn of(
        module: Cow<'a, Module>,
        stage: ShaderStage,
        uniforms: &[(u32, &[u8])],
        profile: Profile,
    ) -> Result<Self, Error> {
        let entry = module
            .entry_points
            .iter()
            .position(|e| e.stage == stage)
            .ok_or(Error::NoEntryPoint(stage))?;
        if let Some(why) = image::unsupported(&module) {
            return Err(Error::Unsupported(why));
        }
        let globals = module
            .global_variables
            .iter()
            .map(|(_, g)| global(&module, g, uniforms))
            .collect::<Result<_, _>>()?;
        Ok(Stage {
            derivatives: quad::takes_derivatives(&module),
            module,
            entry,
            globals,
            profile,
            textures: None,
        })
    }

    /// The same stage sampling a frame's textures (each at its binding,
    /// group 0) as the reference samples them, instead of the probe's
    /// white ones. A texture the stage declares and the frame does not
    /// bind is not evaluated.
    pub fn with_textures(mut self, textures: Vec<(u32, TexImage)>) -> Self {
        self.textures = Some(
            textures
                .into_iter()
                .map(|(b, image)| {
                    let uv = Vec::new();
                    (b, RefTexture { image, uv })
                })
                .collect(),
        );
        self
    }

    /// The module the stage evaluates.
    pub fn module(&self) -> &Module {
        &self.module
    }

    /// Whether the stage takes derivatives (`dFdx`, `dFdy`, `fwidth`).
    pub fn takes_derivatives(&self) -> bool {
        self.derivatives
    }

    fn entry(&self) -> &naga::EntryPoint {
        &self.module.entry_points[self.entry]
    }

    /// Evaluates the fragment stage on one case: a point one pixel wide
    /// (its 2x2 quad's helpers beside it where the stage takes
    /// derivatives).
    pub fn fragment(&self, case: &FragmentCase) -> Outcome {
        let case = Case {
            inputs: Inputs::Exact(case.inputs),
            frag_coord: case.frag_coord.map(|x| Bounded::new(f64::from(x), 0.0)),
            // A point is front-facing.
            front_facing: true,
            vertex_index: 0,
        };
        if self.derivatives {
            self.point_quad(&case)
        } else {
            self.run(&case)
        }
    }

    /// Evaluates the fragment stage on one fragment of a frame.
    pub fn frame_fragment(&self, f: &crate::reference::FragmentIn) -> Outcome {
        self.run(&Case {
            inputs: Inputs::Bounded(f.inputs),
            frag_coord: f.frag_coord,
            front_facing: f.front_facing,
            vertex_index: 0,
        })
    }

    /// Evaluates the vertex stage on one case.
    pub fn vertex(&self, case: &VertexCase) -> Outcome {
        self.run(&Case {
            inputs: Inputs::Exact(case.inputs),
            frag_coord: [Bounded::default(); 4],
            front_facing: true,
            vertex_index: case.vertex_index,
        })
    }

    fn run(&self, case: &Case) -> Outcome {
        match self.execute(case, None) {
            quad::Ran::Done(o) => o,
            quad::Ran::Need(..) => Outcome::Unstable(quad::NO_QUAD.into()),
        }
    }

    /// Runs the entry point on `case`. `derivatives`: in a 2x2 quad, the
    /// results of the derivatives this invocation has met so far, in the
    /// order it met them; a further one stops it ([`quad::Ran::Need`]).
    fn execute(&self, case: &Case, derivatives: Option<Vec<Value>>) -> quad::Ran {
        use quad::Ran::Done;
        let module: &Module = &self.module;
        let entry = self.entry();
        let args = match entry
            .function
            .arguments
            .iter()
            .map(|a| argument(module, a.ty, a.binding.as_ref(), case))
            .collect::<Result<Vec<_>, _>>()
        {
            Ok(a) => a,
            Err(s) => return Done(stopped(s)),
        };
        let mut m = eval::Machine::new(module, self.profile, self.globals.clone());
        m.textures = self.textures.as_deref();
        m.quad = derivatives.map(quad::Known::new);
        let result = match m.call(&entry.function, args) {
            Ok(r) => r,
            Err(Stop::Derivative(need)) => return quad::Ran::Need(need, m.flags.ambiguous),
            Err(s) => return Done(stopped(s)),
        };
        let Written {
            outputs,
            position,
            depth,
        } = match outputs(module, entry, result) {
            Ok(o) => o,
            Err(s) => return Done(stopped(s)),
        };
        Done(Outcome::Values {
            outputs,
            position,
            depth,
            ambiguous: m.flags.ambiguous,
        })
    }
}

impl Stage<'static> {
    /// [`Stage::new`] owning its module.
    pub fn owned(
        module: Module,
        stage: ShaderStage,
        uniforms: &[(u32, &[u8])],
        profile: Profile,
    ) -> Result<Self, Error> {
        Self::of(Cow::Owned(module), stage, uniforms, profile)
    }
}

fn stopped(s: Stop) -> Outcome {
    match s {
        Stop::Kill => Outcome::Discarded,
        Stop::Unstable(w) => Outcome::Unstable(w),
        Stop::Derivative(_) => Outcome::Unstable(quad::NO_QUAD.into()),
        Stop::Unsupported(w) => Outcome::Unsupported(w),
    }
}

fn global(
    module: &Module,
    g: &naga::GlobalVariable,
    uniforms: &[(u32, &[u8])],
) -> Result<Option<Value>, Error> {
    let err = |s: Stop| match s {
        Stop::Unsupported(w) | Stop::Unstable(w) => Error::Unsupported(w),
        Stop::Kill => Error::Unsupported("a discard in a global".into()),
        Stop::Derivative(_) => Error::Unsupported("a derivative in a global".into()),
    };
    match g.space {
        AddressSpace::Uniform => {
            let b = g
                .binding
                .as_ref()
                .ok_or_else(|| Error::Unsupported("a uniform block without a binding".into()))?;
            let bytes = uniforms
                .iter()
                .find(|(binding, _)| b.group == 0 && *binding == b.binding)
                .map(|(_, bytes)| *bytes)
                .ok_or_else(|| {
                    Error::Unsupported(format!(
                        "the uniform block `{}`: no bytes for binding {}",
                        g.name.as_deref().unwrap_or("?"),
                        b.binding
                    ))
                })?;
            value::decode(module, g.ty, bytes, 0).map(Some).map_err(err)
        }
        AddressSpace::Private | AddressSpace::Function => match g.init {
            Some(init) => eval::Machine::new(module, Profile::LAVAPIPE, Vec::new())
                .constant_expr(init)
                .map(Some)
                .map_err(err),
            None => value::zero(module, g.ty).map(Some).map_err(err),
        },
        AddressSpace::Handle => Ok(None),
        other => Err(Error::Unsupported(format!(
            "a global in the `{other:?}` address space"
        ))),
    }
}

/// An entry point argument's value for a case.
fn argument(
    module: &Module,
    ty: naga::Handle<naga::Type>,
    binding: Option<&Binding>,
    case: &Case,
) -> Result<Value, Stop> {
    match binding {
        Some(Binding::Location { location, .. }) => {
            let missing = || Stop::Unsupported(format!("no input at location {location}"));
            match case.inputs {
                Inputs::Exact(inputs) => {
                    let (_, x) = inputs
                        .iter()
                        .find(|(l, _)| l == location)
                        .ok_or_else(missing)?;
                    let x: Vec<Bounded> = x.iter().map(|v| Num::input(*v)).collect();
                    typed(module, ty, &x)
                }
                Inputs::Bounded(inputs) => {
                    let (_, x) = inputs
                        .iter()
                        .find(|(l, _)| l == location)
                        .ok_or_else(missing)?;
                    typed(module, ty, x)
                }
            }
        }
        Some(Binding::BuiltIn(b)) => builtin(*b, case),
        None => match &module.types[ty].inner {
            TypeInner::Struct { members, .. } => Ok(Value::Composite(
                members
                    .iter()
                    .map(|m| argument(module, m.ty, m.binding.as_ref(), case))
                    .collect::<Result<_, _>>()?,
            )),
            _ => Err(Stop::Unsupported("an argument without a binding".into())),
        },
    }
}

fn builtin(b: BuiltIn, case: &Case) -> Result<Value, Stop> {
    let f = |x: f32| Sc::F(Bounded::new(f64::from(x), 0.0));
    Ok(match b {
        BuiltIn::Position { .. } => {
            Value::Vector(case.frag_coord.iter().map(|x| Sc::F(*x)).collect())
        }
        BuiltIn::FrontFacing => Value::Scalar(Sc::B(case.front_facing)),
        // A point one pixel wide, sampled at its centre.
        BuiltIn::PointCoord => Value::Vector(vec![f(0.5), f(0.5)]),
        BuiltIn::VertexIndex => Value::Scalar(Sc::U(case.vertex_index)),
        BuiltIn::InstanceIndex => Value::Scalar(Sc::U(0)),
        other => return Err(Stop::Unsupported(format!("the built-in input `{other:?}`"))),
    })
}

/// An input's components as a value of the IR type `ty` (an integer
/// input's are exact: flat, never interpolated).
fn typed(module: &Module, ty: naga::Handle<naga::Type>, x: &[Bounded]) -> Result<Value, Stop> {
    let sc = |s: naga::Scalar, v: Bounded| -> Result<Sc, Stop> {
        Ok(match s.kind {
            naga::ScalarKind::Float => Sc::F(v),
            naga::ScalarKind::Sint => Sc::I(v.v as i32),
            naga::ScalarKind::Uint => Sc::U(v.v as u32),
            _ => return Err(Stop::Unsupported(format!("an input of type `{s:?}`"))),
        })
    };
    match module.types[ty].inner {
        TypeInner::Scalar(s) => Ok(Value::Scalar(sc(
            s,
            x.first().copied().unwrap_or_default(),
        )?)),
        TypeInner::Vector { size, scalar } => Ok(Value::Vector(
            (0..size as usize)
                .map(|i| sc(scalar, x.get(i).copied().unwrap_or_default()))
                .collect::<Result<_, _>>()?,
        )),
        ref other => Err(Stop::Unsupported(format!("an input of type `{other:?}`"))),
    }
}

/// What an entry point wrote.
#[derive(Default)]
struct Written {
    outputs: Vec<Output>,
    /// A vertex stage's position.
    position: Option<Vec<Bounded>>,
    /// A fragment stage's depth.
    depth: Option<Bounded>,
}

/// The outputs at locations, a vertex stage's position and a fragment
/// stage's depth.
fn outputs(
    module: &Module,
    entry: &naga::EntryPoint,
    result: Option<Value>,
) -> Result<Written, Stop> {
    let (Some(r), Some(v)) = (&entry.function.result, result) else {
        return Ok(Written::default());
    };
    let mut w = Written::default();
    let mut push = |binding: Option<&Binding>, v: &Value| -> Result<(), Stop> {
        match binding {
            Some(Binding::Location { location, .. }) => w.outputs.push(Output {
                location: *location,
                value: floats(v)?,
            }),
            Some(Binding::BuiltIn(BuiltIn::Position { .. })) => w.position = Some(floats(v)?),
            Some(Binding::BuiltIn(BuiltIn::FragDepth)) => {
                w.depth = floats(v)?.first().copied();
            }
            _ => {}
        }
        Ok(())
    };
    match (&module.types[r.ty].inner, &v) {
        (TypeInner::Struct { members, .. }, Value::Composite(parts)) => {
            for (m, p) in members.iter().zip(parts) {
                push(m.binding.as_ref(), p)?;
            }
        }
        _ => push(r.binding.as_ref(), &v)?,
    }
    Ok(w)
}

fn floats(v: &Value) -> Result<Vec<Bounded>, Stop> {
    v.components()?
        .into_iter()
        .map(|s| {
            Ok(match s {
                Sc::F(b) => b,
                Sc::I(i) => Bounded::new(f64::from(i), 0.0),
                Sc::U(u) => Bounded::new(f64::from(u), 0.0),
                Sc::B(b) => Bounded::new(f64::from(u8::from(b)), 0.0),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests;
