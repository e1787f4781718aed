//! The machine: statements and expressions of naga's IR, evaluated in
//! order. Each call has a frame of locals and of the values of its
//! expressions, written as `Emit` evaluates them (so a loop re-evaluates
//! its body's expressions each time round); expressions that are never
//! emitted (literals, constants, variables' pointers, arguments) are
//! evaluated where they are read.

use naga::{Expression as E, Function, Handle, Module, Statement as S};

use super::math;
use super::ops;
use super::value::{self, Ptr, Root, Sc, Value};
use super::{Flags, Stop, LOOP_CAP, STEP_CAP};
use crate::reference::num::{Bounded, Profile};
use crate::reference::texture::RefTexture;

struct Frame<'a> {
    fun: &'a Function,
    args: Vec<Value>,
    locals: Vec<Value>,
    exprs: Vec<Option<Value>>,
}

/// How a block ended.
enum Flow {
    Next,
    Break,
    Continue,
    Return(Option<Value>),
}

pub(super) struct Machine<'a> {
    pub module: &'a Module,
    pub profile: Profile,
    /// A frame's textures by binding; `None`: the probe's white ones.
    pub textures: Option<&'a [(u32, RefTexture)]>,
    /// Per global: its value (uniforms decoded, private ones initialised).
    pub globals: Vec<Option<Value>>,
    /// In a 2x2 quad: the derivatives' results known to this invocation.
    pub quad: Option<super::quad::Known>,
    frames: Vec<Frame<'a>>,
    steps: u64,
    pub flags: Flags,
}

impl<'a> Machine<'a> {
    pub fn new(module: &'a Module, profile: Profile, globals: Vec<Option<Value>>) -> Self {
        Machine {
            module,
            profile,
            textures: None,
            globals,
            quad: None,
            frames: Vec::new(),
            steps: 0,
            flags: Flags::default(),
        }
    }

    /// Calls `fun` with `args`: its return value.
    pub fn call(&mut self, fun: &'a Function, args: Vec<Value>) -> Result<Option<Value>, Stop> {
        if self.frames.len() > 64 {
            return Err(Stop::Unsupported("calls nested past 64 deep".into()));
        }
        let locals = fun
            .local_variables
            .iter()
            .map(|(_, l)| value::zero(self.module, l.ty))
            .collect::<Result<_, _>>()?;
        self.frames.push(Frame {
            fun,
            args,
            locals,
            exprs: vec![None; fun.expressions.len()],
        });
        let f = self.frames.len() - 1;
        for (i, (_, l)) in fun.local_variables.iter().enumerate() {
            if let Some(init) = l.init {
                let v = self.expr(init)?;
                self.frames[f].locals[i] = v;
            }
        }
        let flow = self.block(&fun.body);
        self.frames.pop();
        match flow? {
            Flow::Return(v) => Ok(v),
            _ => Ok(None),
        }
    }

    fn frame(&self) -> &Frame<'a> {
        self.frames.last().expect("a call is running")
    }

    fn tick(&mut self) -> Result<(), Stop> {
        self.steps += 1;
        if self.steps > STEP_CAP {
            return Err(Stop::Unstable(format!(
                "the evaluation ran past {STEP_CAP} steps"
            )));
        }
        Ok(())
    }

    fn block(&mut self, b: &'a naga::Block) -> Result<Flow, Stop> {
        for s in b.iter() {
            self.tick()?;
            match self.statement(s)? {
                Flow::Next => {}
                other => return Ok(other),
            }
        }
        Ok(Flow::Next)
    }

    fn condition(&mut self, h: Handle<naga::Expression>) -> Result<bool, Stop> {
        self.expr(h)?.scalar()?.boolean()
    }

    fn statement(&mut self, s: &'a naga::Statement) -> Result<Flow, Stop> {
        match s {
            S::Emit(range) => {
                for h in range.clone() {
                    let v = self.compute(h)?;
                    self.frames.last_mut().expect("a call").exprs[h.index()] = Some(v);
                }
            }
            S::Block(b) => return self.block(b),
            S::If {
                condition,
                accept,
                reject,
            } => {
                let c = self.condition(*condition)?;
                return self.block(if c { accept } else { reject });
            }
            S::Switch { selector, cases } => return self.switch(*selector, cases),
            S::Loop {
                body,
                continuing,
                break_if,
            } => return self.looping(body, continuing, *break_if),
            S::Break => return Ok(Flow::Break),
            S::Continue => return Ok(Flow::Continue),
            S::Return { value } => {
                let v = value.map(|h| self.expr(h)).transpose()?;
                return Ok(Flow::Return(v));
            }
            S::Kill => return Err(Stop::Kill),
            S::Store { pointer, value } => {
                let p = self.expr(*pointer)?.pointer()?.clone();
                let v = self.expr(*value)?;
                self.store(&p, v)?;
            }
            S::Call {
                function,
                arguments,
                result,
            } => {
                let args = arguments
                    .iter()
                    .map(|a| self.expr(*a))
                    .collect::<Result<_, _>>()?;
                let fun = &self.module.functions[*function];
                let v = self.call(fun, args)?;
                if let (Some(r), Some(v)) = (result, v) {
                    self.frames.last_mut().expect("a call").exprs[r.index()] = Some(v);
                }
            }
            S::ControlBarrier(_) | S::MemoryBarrier(_) => {}
            other => {
                return Err(Stop::Unsupported(format!(
                    "the statement `{}`",
                    format!("{other:?}")
                        .split([' ', '(', '{'])
                        .next()
                        .unwrap_or("?")
                )))
            }
        }
        Ok(Flow::Next)
    }

    fn switch(
        &mut self,
        selector: Handle<naga::Expression>,
        cases: &'a [naga::SwitchCase],
    ) -> Result<Flow, Stop> {
        let sel = self.expr(selector)?.scalar()?.integer()?;
        let hit = |v: &naga::SwitchValue| match v {
            naga::SwitchValue::I32(i) => i64::from(*i) == sel,
            naga::SwitchValue::U32(u) => i64::from(*u) == sel,
            naga::SwitchValue::Default => false,
        };
        let start = cases.iter().position(|c| hit(&c.value)).or_else(|| {
            cases
                .iter()
                .position(|c| c.value == naga::SwitchValue::Default)
        });
        let Some(start) = start else {
            return Ok(Flow::Next);
        };
        for c in &cases[start..] {
            match self.block(&c.body)? {
                Flow::Next if c.fall_through => continue,
                Flow::Next | Flow::Break => return Ok(Flow::Next),
                other => return Ok(other),
            }
        }
        Ok(Flow::Next)
    }

    fn looping(
        &mut self,
        body: &'a naga::Block,
        continuing: &'a naga::Block,
        break_if: Option<Handle<naga::Expression>>,
    ) -> Result<Flow, Stop> {
        for _ in 0..LOOP_CAP {
            match self.block(body)? {
                Flow::Break => return Ok(Flow::Next),
                Flow::Return(v) => return Ok(Flow::Return(v)),
                Flow::Next | Flow::Continue => {}
            }
            match self.block(continuing)? {
                Flow::Return(v) => return Ok(Flow::Return(v)),
                Flow::Break => return Ok(Flow::Next),
                _ => {}
            }
            if let Some(b) = break_if {
                if self.condition(b)? {
                    return Ok(Flow::Next);
                }
            }
        }
        Err(Stop::Unstable(format!(
            "a loop ran past {LOOP_CAP} iterations"
        )))
    }

    /// An expression's value: computed by its `Emit`, or now for one that
    /// is never emitted.
    pub(super) fn expr(&mut self, h: Handle<naga::Expression>) -> Result<Value, Stop> {
        if let Some(v) = &self.frame().exprs[h.index()] {
            return Ok(v.clone());
        }
        let v = self.compute(h)?;
        if !matches!(self.frame().fun.expressions[h], E::CallResult(_)) {
            self.frames.last_mut().expect("a call").exprs[h.index()] = Some(v.clone());
        }
        Ok(v)
    }

    fn load(&self, p: &Ptr) -> Result<Value, Stop> {
        let root = match p.root {
            Root::Local { frame, var } => &self.frames[frame].locals[var.index()],
            Root::Global(g) => self.globals[g.index()].as_ref().ok_or_else(|| {
                Stop::Unsupported(format!("a global `{}` with no value", self.global_name(g)))
            })?,
        };
        root.get(&p.path)
    }

    fn store(&mut self, p: &Ptr, v: Value) -> Result<(), Stop> {
        let root = match p.root {
            Root::Local { frame, var } => &mut self.frames[frame].locals[var.index()],
            Root::Global(g) => self.globals[g.index()]
                .as_mut()
                .ok_or_else(|| Stop::Unsupported("a store to a global with no value".into()))?,
        };
        root.set(&p.path, v)
    }

    fn global_name(&self, g: Handle<naga::GlobalVariable>) -> String {
        self.module.global_variables[g]
            .name
            .clone()
            .unwrap_or_else(|| format!("#{}", g.index()))
    }

    fn index(&mut self, base: Value, i: usize) -> Result<Value, Stop> {
        match base {
            Value::Pointer(mut p) => {
                // Check the index against the pointee now, as a read would.
                self.load(&p)?.part(i)?;
                p.path.push(i);
                Ok(Value::Pointer(p))
            }
            v => v.part(i),
        }
    }

    fn compute(&mut self, h: Handle<naga::Expression>) -> Result<Value, Stop> {
        let fun = self.frame().fun;
        let v = match &fun.expressions[h] {
            E::FunctionArgument(i) => self.frame().args[*i as usize].clone(),
            E::LocalVariable(l) => Value::Pointer(Ptr {
                root: Root::Local {
                    frame: self.frames.len() - 1,
                    var: *l,
                },
                path: Vec::new(),
            }),
            E::GlobalVariable(g) => {
                let gv = &self.module.global_variables[*g];
                if gv.space == naga::AddressSpace::Handle {
                    Value::Resource(*g)
                } else {
                    Value::Pointer(Ptr {
                        root: Root::Global(*g),
                        path: Vec::new(),
                    })
                }
            }
            E::Load { pointer } => {
                let p = self.expr(*pointer)?;
                self.load(p.pointer()?)?
            }
            E::Access { base, index } => {
                let b = self.expr(*base)?;
                let i = self.expr(*index)?.scalar()?.integer()?;
                if i < 0 {
                    return Err(Stop::Unstable(format!("a negative index {i}")));
                }
                self.index(b, i as usize)?
            }
            E::AccessIndex { base, index } => {
                let b = self.expr(*base)?;
                self.index(b, *index as usize)?
            }
            E::CallResult(_) => {
                return Err(Stop::Unsupported(
                    "a call's result read before the call".into(),
                ))
            }
            E::ImageLoad { .. } if self.textures.is_some() => {
                return Err(Stop::Unsupported(
                    "a texel fetch from a scene's texture".into(),
                ))
            }
            E::ImageLoad {
                coordinate, level, ..
            } => {
                // The probe's textures are 1x1 with one level: a fetch
                // anywhere else is out of bounds, undefined in GLSL.
                let mut at = self.expr(*coordinate)?.components()?;
                if let Some(l) = level {
                    at.extend(self.expr(*l)?.components()?);
                }
                if at.iter().any(|c| !matches!(c.integer(), Ok(0))) {
                    return Err(Stop::Unstable(
                        "a texel fetch outside the probe's 1x1 texture".into(),
                    ));
                }
                return super::image::evaluate(self.module, &fun.expressions, h);
            }
            E::ImageSample {
                depth_ref: Some(r), ..
            } => {
                let r = self.expr(*r)?.components()?[0].float()?;
                return Ok(super::image::compare_depth(r, &mut self.flags));
            }
            E::ImageSample { .. } | E::ImageQuery { .. } if self.textures.is_some() => {
                let e = fun.expressions[h].clone();
                return self.scene_image(&e, &fun.expressions);
            }
            E::ImageSample { .. } | E::ImageQuery { .. } => {
                return super::image::evaluate(self.module, &fun.expressions, h)
            }
            E::Derivative { axis, ctrl, expr } => {
                let Some(known) = self.quad.as_mut() else {
                    return Err(Stop::Unstable(super::quad::NO_QUAD.into()));
                };
                match known.next() {
                    Some(v) => v,
                    None => {
                        let arg = self.expr(*expr)?;
                        return Err(Stop::Derivative(Box::new(super::quad::Need {
                            site: (std::ptr::from_ref(fun) as usize, h.index()),
                            axis: *axis,
                            ctrl: *ctrl,
                            arg,
                        })));
                    }
                }
            }
            other => {
                let other = other.clone();
                return self.operation(&other, &fun.expressions);
            }
        };
        Ok(v)
    }

    /// The expressions that compute from operands, shared by functions and
    /// the module's constant expressions.
    fn operation(
        &mut self,
        e: &naga::Expression,
        arena: &naga::Arena<naga::Expression>,
    ) -> Result<Value, Stop> {
        let sub = |m: &mut Self, h: Handle<naga::Expression>| -> Result<Value, Stop> {
            if std::ptr::eq(arena, &m.module.global_expressions) {
                m.constant_expr(h)
            } else {
                m.expr(h)
            }
        };
        let v = match e {
            E::Literal(l) => Value::Scalar(literal(l)?),
            E::Constant(c) => self.constant_expr(self.module.constants[*c].init)?,
            E::ZeroValue(ty) => value::zero(self.module, *ty)?,
            E::Compose { ty, components } => {
                let parts = components
                    .iter()
                    .map(|c| sub(self, *c))
                    .collect::<Result<Vec<_>, _>>()?;
                compose(self.module, *ty, parts)?
            }
            E::Splat { size, value } => {
                let s = sub(self, *value)?.scalar()?;
                Value::Vector(vec![s; *size as usize])
            }
            E::Swizzle {
                size,
                vector,
                pattern,
            } => {
                let c = sub(self, *vector)?.components()?;
                Value::Vector(
                    pattern[..*size as usize]
                        .iter()
                        .map(|p| {
                            c.get(*p as usize).copied().ok_or_else(|| {
                                Stop::Unsupported("a swizzle past the vector".into())
                            })
                        })
                        .collect::<Result<_, _>>()?,
                )
            }
            E::Unary { op, expr } => ops::unary(*op, &sub(self, *expr)?)?,
            E::Binary { op, left, right } => {
                let (l, r) = (sub(self, *left)?, sub(self, *right)?);
                ops::binary(*op, &l, &r, &mut self.flags)?
            }
            E::Select {
                condition,
                accept,
                reject,
            } => {
                let c = sub(self, *condition)?;
                let (a, r) = (sub(self, *accept)?, sub(self, *reject)?);
                select(&c, a, r)?
            }
            E::Relational { fun, argument } => relational(*fun, &sub(self, *argument)?)?,
            E::Math {
                fun,
                arg,
                arg1,
                arg2,
                arg3,
            } => {
                let mut args = vec![sub(self, *arg)?];
                for a in [arg1, arg2, arg3].into_iter().flatten() {
                    args.push(sub(self, *a)?);
                }
                matrix_math(*fun, &args)
                    .unwrap_or_else(|| math::apply(*fun, &args, &self.profile, &mut self.flags))?
            }
            E::As {
                expr,
                kind,
                convert,
            } => ops::convert(
                &sub(self, *expr)?,
                *kind,
                convert.is_none(),
                &mut self.flags,
            )?,
            other => {
                return Err(Stop::Unsupported(format!(
                    "the expression `{}`",
                    format!("{other:?}")
                        .split([' ', '(', '{'])
                        .next()
                        .unwrap_or("?")
                )))
            }
        };
        if let Some(bad) = non_finite(&v) {
            return Err(Stop::Unstable(bad));
        }
        Ok(v)
    }

    /// A constant expression of the module (a global's initialiser).
    pub fn constant_expr(&mut self, h: Handle<naga::Expression>) -> Result<Value, Stop> {
        let e = self.module.global_expressions[h].clone();
        self.operation(&e, &self.module.global_expressions)
    }
}

/// A NaN or an infinity in a computed float: the specifications leave what
/// follows undefined.
fn non_finite(v: &Value) -> Option<String> {
    let bad = |b: &Bounded| !b.v.is_finite();
    let found = match v {
        Value::Scalar(Sc::F(b)) => bad(b),
        Value::Vector(c) => c.iter().any(|s| matches!(s, Sc::F(b) if bad(b))),
        Value::Matrix(m) => m.iter().flatten().any(bad),
        _ => false,
    };
    found.then(|| "a NaN or an infinity was computed".to_string())
}

fn literal(l: &naga::Literal) -> Result<Sc, Stop> {
    Ok(match l {
        naga::Literal::F32(x) => Sc::F(Bounded::new(f64::from(*x), 0.0)),
        naga::Literal::I32(i) => Sc::I(*i),
        naga::Literal::U32(u) => Sc::U(*u),
        naga::Literal::Bool(b) => Sc::B(*b),
        other => return Err(Stop::Unsupported(format!("the literal `{other:?}`"))),
    })
}

fn compose(module: &Module, ty: Handle<naga::Type>, parts: Vec<Value>) -> Result<Value, Stop> {
    Ok(match module.types[ty].inner {
        naga::TypeInner::Vector { .. } => {
            let mut c = Vec::new();
            for p in &parts {
                c.extend(p.components()?);
            }
            Value::Vector(c)
        }
        naga::TypeInner::Matrix { .. } => Value::Matrix(
            parts
                .iter()
                .map(|p| p.components()?.into_iter().map(Sc::float).collect())
                .collect::<Result<_, _>>()?,
        ),
        _ => Value::Composite(parts),
    })
}

fn select(c: &Value, a: Value, r: Value) -> Result<Value, Stop> {
    match c {
        Value::Scalar(s) => Ok(if s.boolean()? { a } else { r }),
        Value::Vector(m) => {
            let (x, y) = (a.components()?, r.components()?);
            let c = m
                .iter()
                .zip(x.into_iter().zip(y))
                .map(|(m, (x, y))| Ok(if m.boolean()? { x } else { y }))
                .collect::<Result<_, Stop>>()?;
            Ok(Value::Vector(c))
        }
        other => Err(Stop::Unsupported(format!("a select on {}", other.kind()))),
    }
}

fn relational(fun: naga::RelationalFunction, v: &Value) -> Result<Value, Stop> {
    use naga::RelationalFunction as R;
    let c = v.components()?;
    Ok(match fun {
        R::All => Value::Scalar(Sc::B(
            c.iter()
                .map(|s| s.boolean())
                .collect::<Result<Vec<_>, _>>()?
                .iter()
                .all(|b| *b),
        )),
        R::Any => Value::Scalar(Sc::B(
            c.iter()
                .map(|s| s.boolean())
                .collect::<Result<Vec<_>, _>>()?
                .iter()
                .any(|b| *b),
        )),
        // Every value computed is finite (a non-finite one stops the
        // evaluation as unstable).
        R::IsNan | R::IsInf => Value::of(
            c.iter().map(|_| Sc::B(false)).collect(),
            matches!(v, Value::Vector(_)),
        ),
    })
}

/// The math functions of matrices (`None`: not one of them).
fn matrix_math(fun: naga::MathFunction, args: &[Value]) -> Option<Result<Value, Stop>> {
    use naga::MathFunction as M;
    let floats = |v: &Value| -> Result<Vec<Bounded>, Stop> {
        v.components()?.into_iter().map(Sc::float).collect()
    };
    match (fun, &args[0]) {
        (M::Transpose, Value::Matrix(m)) => Some(Ok(Value::Matrix(
            (0..m[0].len())
                .map(|r| m.iter().map(|c| c[r]).collect())
                .collect(),
        ))),
        (M::Determinant, Value::Matrix(m)) => Some(determinant(m)),
        (M::Inverse, Value::Matrix(m)) => Some(inverse(m)),
        (M::Outer, _) => Some((|| {
            let (a, b) = (floats(&args[0])?, floats(&args[1])?);
            Ok(Value::Matrix(
                b.iter()
                    .map(|y| a.iter().map(|x| *x * *y).collect())
                    .collect(),
            ))
        })()),
        (_, Value::Matrix(_)) => Some(Err(Stop::Unsupported(format!("`{fun:?}` of a matrix")))),
        _ => None,
    }
}

/// The determinant of a square matrix given as columns, by cofactor
/// expansion down the first column (each product and sum rounded, as the
/// formula the specifications' "inherited" bounds name).
fn det(m: &[Vec<Bounded>]) -> Bounded {
    match m.len() {
        1 => m[0][0],
        2 => m[0][0] * m[1][1] - m[1][0] * m[0][1],
        n => {
            let mut d: Option<Bounded> = None;
            for r in 0..n {
                let term = m[0][r] * det(&minor(m, 0, r));
                d = Some(match d {
                    None => term,
                    Some(d) if r % 2 == 1 => d - term,
                    Some(d) => d + term,
                });
            }
            d.unwrap_or_default()
        }
    }
}

/// `m` without column `c` and row `r`.
fn minor(m: &[Vec<Bounded>], c: usize, r: usize) -> Vec<Vec<Bounded>> {
    m.iter()
        .enumerate()
        .filter(|(j, _)| *j != c)
        .map(|(_, col)| {
            col.iter()
                .enumerate()
                .filter(|(i, _)| *i != r)
                .map(|(_, x)| *x)
                .collect()
        })
        .collect()
}

fn square(m: &[Vec<Bounded>]) -> Result<usize, Stop> {
    let n = m.len();
    if (2..=4).contains(&n) && m.iter().all(|c| c.len() == n) {
        Ok(n)
    } else {
        Err(Stop::Unsupported(
            "a matrix function of a non-square matrix".into(),
        ))
    }
}

fn determinant(m: &[Vec<Bounded>]) -> Result<Value, Stop> {
    square(m)?;
    Ok(Value::Scalar(Sc::F(det(m))))
}

/// The adjugate over the determinant: entry (row r, column c) is the
/// cofactor of (c, r) divided by the determinant.
fn inverse(m: &[Vec<Bounded>]) -> Result<Value, Stop> {
    let n = square(m)?;
    let d = det(m);
    if d.v.abs() <= d.e {
        return Err(Stop::Unstable(format!(
            "`inverse` of a matrix whose determinant {} is within its bound of 0",
            d.v
        )));
    }
    let inv = (0..n)
        .map(|c| {
            (0..n)
                .map(|r| {
                    let cof = det(&minor(m, r, c));
                    let cof = if (r + c) % 2 == 1 { -cof } else { cof };
                    cof / d
                })
                .collect()
        })
        .collect();
    Ok(Value::Matrix(inv))
}
