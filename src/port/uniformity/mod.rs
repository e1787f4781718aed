//! Which implicit-level samples of a fragment shader run in non-uniform
//! control flow. GLSL lets `texture()` run anywhere, though it leaves the
//! implicit level undefined where the control flow is not uniform (GLSL
//! 4.60 section 8.9); WGSL refuses such a `textureSample` outright (Tint's
//! uniformity analysis), so the port rewrites those calls (`rewrite/`).
//!
//! The analysis is WGSL's, made conservative and flow-insensitive over
//! GLSL's syntax tree: a value is non-uniform where it depends on a stage
//! input, a fragment built-in, a sample or derivative, or a variable ever
//! assigned a non-uniform value or assigned in non-uniform control flow
//! (variables by name, whatever their scope); control flow is non-uniform
//! inside a branch, loop or `?:` arm on a non-uniform condition, in a loop
//! left or continued under non-uniform control flow, after a `return` under
//! it, and in every function called under it. Iterated to a fixed point
//! over the functions (their parameters, results and callers).

use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};
use std::ops::Range;

use glsl_lang::ast;

use super::scan::span;

/// What the analysis finds in one shader.
#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub struct NonUniform {
    /// Implicit-level sampling calls in non-uniform control flow, by
    /// each call's whole range.
    pub samples: BTreeMap<(usize, usize), Site>,
    /// Derivative calls (`dFdx`, `dFdy`, `fwidth`) there.
    pub derivatives: BTreeSet<(usize, usize)>,
}

impl NonUniform {
    pub fn sample_at(&self, call: &Range<usize>) -> bool {
        self.samples.contains_key(&(call.start, call.end))
    }

    /// The statement a sample in non-uniform control flow may be hoisted
    /// before, where it may be.
    pub fn hoist(&self, call: &Range<usize>) -> Option<&Range<usize>> {
        let site = self.samples.get(&(call.start, call.end))?;
        site.anchor.as_ref().filter(|_| site.fixed)
    }

    /// The statement before which the derivatives of a sample's
    /// coordinate may be taken, where they may be.
    pub fn gradient(&self, call: &Range<usize>) -> Option<&Range<usize>> {
        let site = self.samples.get(&(call.start, call.end))?;
        site.anchor.as_ref().filter(|_| site.coordinate_before)
    }
}

/// Where a sample in non-uniform control flow lies.
#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub struct Site {
    /// The innermost statement of a `{ }` list that runs in uniform
    /// control flow around it.
    pub anchor: Option<Range<usize>>,
    /// Its arguments are the same wherever in the function they are
    /// evaluated (stage inputs, uniforms and constants only): it may be
    /// hoisted before the anchor.
    pub fixed: bool,
    /// Its coordinate (the second argument) has no effect and reads only
    /// such names and variables the function declares at its top level
    /// before the anchor: its derivatives may be taken there.
    pub coordinate_before: bool,
}

/// The built-ins whose level comes from implicit derivatives.
pub const IMPLICIT_SAMPLES: &[&str] = &[
    "texture",
    "textureProj",
    "textureOffset",
    "textureProjOffset",
    "texture1D",
    "texture2D",
    "texture3D",
    "textureCube",
    "texture1DProj",
    "texture2DProj",
    "texture3DProj",
    "shadow1D",
    "shadow2D",
    "shadow1DProj",
    "shadow2DProj",
];

const DERIVATIVES: &[&str] = &[
    "dFdx",
    "dFdy",
    "fwidth",
    "dFdxFine",
    "dFdyFine",
    "fwidthFine",
    "dFdxCoarse",
    "dFdyCoarse",
    "fwidthCoarse",
];

/// Built-in inputs that differ between a fragment's invocations.
const VARYING_BUILTINS: &[&str] = &[
    "gl_FragCoord",
    "gl_FrontFacing",
    "gl_PointCoord",
    "gl_SampleID",
    "gl_SamplePosition",
    "gl_PrimitiveID",
    "gl_Color",
    "gl_SecondaryColor",
    "gl_TexCoord",
    "gl_FogFragCoord",
];

/// The non-uniform samples and derivatives of a fragment shader whose
/// stage inputs are `inputs` (names, blocks' instance names included).
pub fn analyse(tu: &ast::TranslationUnit, inputs: &BTreeSet<String>) -> NonUniform {
    let mut functions: HashMap<String, Vec<&ast::FunctionDefinition>> = HashMap::new();
    for d in &tu.0 {
        if let ast::ExternalDeclarationData::FunctionDefinition(f) = &d.content {
            functions
                .entry(f.prototype.name.0.to_string())
                .or_default()
                .push(f);
        }
    }
    let mut fixed: HashSet<String> = inputs.iter().cloned().collect();
    fixed.extend(VARYING_BUILTINS.iter().map(|s| s.to_string()));
    fixed.extend(shared_globals(tu));
    let mut a = Analysis {
        functions: &functions,
        fixed,
        anchor: None,
        top_level: Vec::new(),
        depth: 0,
        locals: HashMap::new(),
        nonuniform: inputs.iter().cloned().collect(),
        returns_nonuniform: HashSet::new(),
        called_nonuniform: HashSet::new(),
        changed: true,
        found: NonUniform::default(),
        current: String::new(),
        after_return: false,
        jumped: false,
    };
    a.nonuniform
        .extend(VARYING_BUILTINS.iter().map(|s| s.to_string()));
    a.nonuniform.extend(private_globals(tu));
    // Each round only adds facts; there are finitely many to add.
    while a.changed {
        a.changed = false;
        for (name, defs) in &functions {
            for f in defs {
                a.current = name.clone();
                a.after_return = false;
                a.top_level = parameters(f);
                a.locals = locals(f);
                let flow = a.called_nonuniform.contains(name);
                a.compound(&f.statement, flow);
            }
        }
    }
    a.found
}

struct Analysis<'a> {
    functions: &'a HashMap<String, Vec<&'a ast::FunctionDefinition>>,
    /// Names whose value is the same throughout an invocation: inputs,
    /// uniforms, constants.
    fixed: HashSet<String>,
    /// The innermost statement of a `{ }` list walked in uniform control
    /// flow.
    anchor: Option<Range<usize>>,
    /// The walked function's parameters and top-level variables, with
    /// where each is declared; and how deep in `{ }` the walk is.
    top_level: Vec<(String, usize)>,
    depth: usize,
    /// How many times the walked function declares each name (its
    /// parameters and its variables in every scope).
    locals: HashMap<String, usize>,
    /// Names of non-uniform variables and parameters.
    nonuniform: HashSet<String>,
    returns_nonuniform: HashSet<String>,
    called_nonuniform: HashSet<String>,
    changed: bool,
    found: NonUniform,
    /// The function walked, and whether a `return` under non-uniform
    /// control flow has been passed in it.
    current: String,
    after_return: bool,
    /// A `break`, `continue` or `return` under non-uniform control flow
    /// was met (reset by each loop).
    jumped: bool,
}

impl Analysis<'_> {
    fn mark(&mut self, name: &str) {
        if self.nonuniform.insert(name.to_string()) {
            self.changed = true;
        }
    }

    fn compound(&mut self, c: &ast::CompoundStatement, flow: bool) {
        self.depth += 1;
        self.statements(c, flow);
        self.depth -= 1;
    }

    fn statements(&mut self, c: &ast::CompoundStatement, flow: bool) {
        for s in &c.statement_list {
            if flow || self.after_return {
                self.statement(s, flow);
            } else {
                let outer = self.anchor.replace(span(s));
                self.statement(s, flow);
                self.anchor = outer;
            }
        }
    }

    fn statement(&mut self, s: &ast::Statement, flow: bool) {
        use ast::StatementData as S;
        let flow = flow || self.after_return;
        match &s.content {
            S::Declaration(d) => self.declaration(d, flow),
            S::Expression(e) => {
                if let Some(e) = &e.0 {
                    self.expr(e, flow);
                }
            }
            S::Selection(sel) => {
                let branch = flow || self.expr(&sel.cond, flow);
                match &sel.rest.content {
                    ast::SelectionRestStatementData::Statement(t) => self.statement(t, branch),
                    ast::SelectionRestStatementData::Else(t, e) => {
                        self.statement(t, branch);
                        self.statement(e, branch);
                    }
                }
            }
            S::Switch(sw) => {
                let branch = flow || self.expr(&sw.head, flow);
                for s in &sw.body {
                    self.statement(s, branch);
                }
            }
            S::CaseLabel(_) => {}
            S::Iteration(it) => self.iteration(it, flow),
            S::Jump(j) => self.jump(j, flow),
            S::Compound(c) => self.compound(c, flow),
        }
    }

    fn iteration(&mut self, it: &ast::IterationStatement, flow: bool) {
        use ast::IterationStatementData as I;
        let outer = self.jumped;
        let returned = self.after_return;
        // Twice where the first walk finds a jump under non-uniform
        // control flow: then every iteration after it is non-uniform.
        let mut body_flow = flow;
        for _ in 0..2 {
            self.jumped = false;
            let cond = match &it.content {
                I::While(c, body) => {
                    let c = self.condition(c, body_flow);
                    self.statement(body, body_flow || c);
                    c
                }
                I::DoWhile(body, c) => {
                    self.statement(body, body_flow);
                    self.expr(c, body_flow)
                }
                I::For(init, rest, body) => {
                    match &init.content {
                        ast::ForInitStatementData::Expression(Some(e)) => {
                            self.expr(e, flow);
                        }
                        ast::ForInitStatementData::Expression(None) => {}
                        ast::ForInitStatementData::Declaration(d) => self.declaration(d, flow),
                    }
                    let c = rest
                        .condition
                        .as_ref()
                        .is_some_and(|c| self.condition(c, body_flow));
                    self.statement(body, body_flow || c);
                    if let Some(p) = &rest.post_expr {
                        self.expr(p, body_flow || c);
                    }
                    c
                }
            };
            let jumped = self.jumped || (self.after_return && !returned);
            let again = (cond || jumped) && !body_flow;
            body_flow = body_flow || cond || jumped;
            if !again {
                break;
            }
        }
        // A return under non-uniform control flow leaves enclosing loops
        // too.
        self.jumped = outer || (self.after_return && !returned);
    }

    fn condition(&mut self, c: &ast::Condition, flow: bool) -> bool {
        match &c.content {
            ast::ConditionData::Expr(e) => self.expr(e, flow),
            ast::ConditionData::Assignment(_, name, init) => {
                let v = self.initializer(init, flow);
                if v || flow {
                    self.mark(&name.0);
                }
                v
            }
        }
    }

    fn jump(&mut self, j: &ast::JumpStatement, flow: bool) {
        use ast::JumpStatementData as J;
        match &j.content {
            J::Return(e) => {
                let value = e.as_ref().is_some_and(|e| self.expr(e, flow));
                if (value || flow) && self.returns_nonuniform.insert(self.current.clone()) {
                    self.changed = true;
                }
                if flow {
                    self.after_return = true;
                    self.jumped = true;
                }
            }
            J::Break | J::Continue => self.jumped |= flow,
            J::Discard => {}
        }
    }

    fn declaration(&mut self, d: &ast::Declaration, flow: bool) {
        let ast::DeclarationData::InitDeclaratorList(list) = &d.content else {
            return;
        };
        let head = &list.head;
        if self.depth == 1 {
            let at = span(d).start;
            let names = head.name.iter().map(|n| n.0.to_string());
            let tail = list.tail.iter().map(|t| t.ident.ident.0.to_string());
            self.top_level.extend(names.chain(tail).map(|n| (n, at)));
        }
        if let (Some(name), Some(init)) = (&head.name, &head.initializer) {
            if self.initializer(init, flow) || flow {
                self.mark(&name.0);
            }
        }
        for t in &list.tail {
            if let Some(init) = &t.initializer {
                if self.initializer(init, flow) || flow {
                    self.mark(&t.ident.ident.0);
                }
            }
        }
    }

    fn initializer(&mut self, i: &ast::Initializer, flow: bool) -> bool {
        match &i.content {
            ast::InitializerData::Simple(e) => self.expr(e, flow),
            ast::InitializerData::List(l) => {
                l.iter().fold(false, |nu, i| self.initializer(i, flow) | nu)
            }
        }
    }

    /// Whether `e` is non-uniform, evaluated under `flow`.
    fn expr(&mut self, e: &ast::Expr, flow: bool) -> bool {
        use ast::ExprData as E;
        match &e.content {
            E::Variable(v) => self.nonuniform.contains(v.0.as_str()),
            E::IntConst(_)
            | E::UIntConst(_)
            | E::BoolConst(_)
            | E::FloatConst(_)
            | E::DoubleConst(_) => false,
            E::Unary(op, x) => {
                let v = self.expr(x, flow);
                if matches!(op.content, ast::UnaryOpData::Inc | ast::UnaryOpData::Dec) {
                    self.assign(x, v || flow);
                }
                v
            }
            E::Binary(op, l, r) => {
                let lv = self.expr(l, flow);
                // `&&` and `||` evaluate their right side only sometimes.
                let short = matches!(op.content, ast::BinaryOpData::And | ast::BinaryOpData::Or);
                let rv = self.expr(r, flow || (short && lv));
                lv || rv
            }
            E::Ternary(c, a, b) => {
                // naga makes `?:` an `if`: its arms are control flow.
                let cv = self.expr(c, flow);
                let av = self.expr(a, flow || cv);
                let bv = self.expr(b, flow || cv);
                cv || av || bv
            }
            E::Assignment(l, op, r) => {
                let rv = self.expr(r, flow);
                let compound = !matches!(op.content, ast::AssignmentOpData::Equal);
                let lv = self.expr(l, flow);
                let v = rv || (compound && lv);
                self.assign(l, v || flow);
                v
            }
            E::Bracket(b, i) => self.expr(b, flow) | self.expr(i, flow),
            E::FunCall(id, args) => self.call(e, id, args, flow),
            E::Dot(b, _) => self.expr(b, flow),
            E::PostInc(x) | E::PostDec(x) => {
                let v = self.expr(x, flow);
                self.assign(x, v || flow);
                v
            }
            E::Comma(a, b) => self.expr(a, flow) | self.expr(b, flow),
        }
    }

    /// An assignment to `target` (its root variable) of a value that is
    /// non-uniform if `nonuniform`.
    fn assign(&mut self, target: &ast::Expr, nonuniform: bool) {
        if nonuniform {
            if let Some(root) = root(target) {
                self.mark(root);
            }
        }
    }

    fn call(
        &mut self,
        e: &ast::Expr,
        id: &ast::FunIdentifier,
        args: &[ast::Expr],
        flow: bool,
    ) -> bool {
        let values: Vec<bool> = args.iter().map(|a| self.expr(a, flow)).collect();
        let any = values.iter().any(|v| *v);
        let name = match &id.content {
            ast::FunIdentifierData::Expr(x) => match &x.content {
                ast::ExprData::Variable(v) => v.0.to_string(),
                _ => return any,
            },
            ast::FunIdentifierData::TypeSpecifier(_) => return any,
        };
        if let Some(defs) = self.functions.get(&name) {
            return self.user_call(&name, defs, args, &values, flow);
        }
        let at = span(e);
        if IMPLICIT_SAMPLES.contains(&name.as_str()) {
            if flow {
                let site = Site {
                    anchor: self.anchor.clone(),
                    fixed: args.iter().all(|a| self.is_fixed(a, None)),
                    coordinate_before: match (&self.anchor, args.get(1)) {
                        (Some(a), Some(c)) => self.is_fixed(c, Some(a.start)),
                        _ => false,
                    },
                };
                self.found.samples.insert((at.start, at.end), site);
            }
            return true;
        }
        if DERIVATIVES.contains(&name.as_str()) {
            if flow {
                self.found.derivatives.insert((at.start, at.end));
            }
            return true;
        }
        any
    }

    /// A call of the shader's own function: its parameters take the
    /// arguments' uniformity, `out` arguments its result's, and a call
    /// under non-uniform control flow makes its whole body so.
    fn user_call(
        &mut self,
        name: &str,
        defs: &[&ast::FunctionDefinition],
        args: &[ast::Expr],
        values: &[bool],
        flow: bool,
    ) -> bool {
        if flow && self.called_nonuniform.insert(name.to_string()) {
            self.changed = true;
        }
        let result = self.returns_nonuniform.contains(name) || values.iter().any(|v| *v);
        for f in defs {
            for (i, p) in f.prototype.parameters.iter().enumerate() {
                let (qualifier, param) = parameter(p);
                if let Some(param) = param.filter(|_| values.get(i) == Some(&true)) {
                    self.mark(param);
                }
                let out = qualifier.is_some_and(|q| q != "in");
                if out && (result || flow) {
                    if let Some(a) = args.get(i) {
                        self.assign(a, true);
                    }
                }
            }
        }
        result
    }
}

/// The global variables that are neither constant nor uniform: WGSL's
/// `var<private>`, which each invocation may write, so that WGSL holds
/// every read of one non-uniform (`int kernelSize = 64;`).
fn private_globals(tu: &ast::TranslationUnit) -> Vec<String> {
    let mut out = Vec::new();
    for d in &tu.0 {
        let ast::ExternalDeclarationData::Declaration(d) = &d.content else {
            continue;
        };
        let ast::DeclarationData::InitDeclaratorList(list) = &d.content else {
            continue;
        };
        let head = &list.head;
        if shared(&head.ty.qualifier) {
            continue;
        }
        out.extend(head.name.iter().map(|n| n.0.to_string()));
        out.extend(list.tail.iter().map(|t| t.ident.ident.0.to_string()));
    }
    out
}

impl Analysis<'_> {
    /// Whether `e` has one value throughout an invocation and no effect:
    /// inputs, uniforms, constants, and built-in functions (samples
    /// excepted) and operators of those; with `before`, also the
    /// function's top-level variables declared before that offset.
    fn is_fixed(&self, e: &ast::Expr, before: Option<usize>) -> bool {
        use ast::ExprData as E;
        let fixed = |e: &ast::Expr| self.is_fixed(e, before);
        match &e.content {
            E::Variable(v) => {
                // A local may shadow a global of its name, and a name
                // declared twice in the function may be either: by name
                // alone, only a global no local shares, or the one
                // top-level declaration before `before`.
                let n = v.0.as_str();
                match self.locals.get(n) {
                    None => self.fixed.contains(n),
                    Some(&count) => {
                        count == 1
                            && before.is_some_and(|b| {
                                self.top_level.iter().any(|(t, at)| t == n && *at < b)
                            })
                    }
                }
            }
            E::IntConst(_)
            | E::UIntConst(_)
            | E::BoolConst(_)
            | E::FloatConst(_)
            | E::DoubleConst(_) => true,
            E::Unary(op, x) => {
                !matches!(op.content, ast::UnaryOpData::Inc | ast::UnaryOpData::Dec) && fixed(x)
            }
            E::Binary(_, l, r) => fixed(l) && fixed(r),
            E::Ternary(c, a, b) => fixed(c) && fixed(a) && fixed(b),
            E::Bracket(b, i) => fixed(b) && fixed(i),
            E::Dot(b, _) => fixed(b),
            E::FunCall(id, args) => {
                let builtin = match &id.content {
                    ast::FunIdentifierData::TypeSpecifier(_) => true,
                    ast::FunIdentifierData::Expr(x) => match &x.content {
                        ast::ExprData::Variable(v) => {
                            let n = v.0.as_str();
                            !self.functions.contains_key(n)
                                && !IMPLICIT_SAMPLES.contains(&n)
                                && !DERIVATIVES.contains(&n)
                                && !n.starts_with("texture")
                        }
                        _ => false,
                    },
                };
                builtin && args.iter().all(fixed)
            }
            E::Assignment(..) | E::PostInc(_) | E::PostDec(_) | E::Comma(..) => false,
        }
    }
}

/// The names of the globals that are constant or uniform: `const` and
/// `uniform` variables, and uniform blocks (by instance, or by member
/// where there is none).
fn shared_globals(tu: &ast::TranslationUnit) -> Vec<String> {
    let mut out = Vec::new();
    for d in &tu.0 {
        let ast::ExternalDeclarationData::Declaration(d) = &d.content else {
            continue;
        };
        match &d.content {
            ast::DeclarationData::InitDeclaratorList(list) if shared(&list.head.ty.qualifier) => {
                out.extend(list.head.name.iter().map(|n| n.0.to_string()));
                out.extend(list.tail.iter().map(|t| t.ident.ident.0.to_string()));
            }
            ast::DeclarationData::Block(b) if shared(&Some(b.qualifier.clone())) => {
                match &b.identifier {
                    Some(i) => out.push(i.ident.0.to_string()),
                    None => out.extend(
                        b.fields
                            .iter()
                            .flat_map(|f| f.identifiers.iter().map(|i| i.ident.0.to_string())),
                    ),
                }
            }
            _ => {}
        }
    }
    out
}

/// Whether a global's qualifier makes it one value for every invocation
/// (`const`, `uniform`).
fn shared(q: &Option<ast::TypeQualifier>) -> bool {
    q.as_ref().is_some_and(|q| {
        q.qualifiers.iter().any(|x| {
            matches!(
                &x.content,
                ast::TypeQualifierSpecData::Storage(s) if matches!(
                    s.content,
                    ast::StorageQualifierData::Const | ast::StorageQualifierData::Uniform
                )
            )
        })
    })
}

/// How many times a function declares each name: its parameters and its
/// variables in every scope (`for` and condition declarations included).
fn locals(f: &ast::FunctionDefinition) -> HashMap<String, usize> {
    #[derive(Default)]
    struct Names(HashMap<String, usize>);
    impl Names {
        fn add(&mut self, n: &str) {
            *self.0.entry(n.to_string()).or_default() += 1;
        }
    }
    impl glsl_lang::visitor::Visitor for Names {
        fn visit_init_declarator_list(
            &mut self,
            l: &ast::InitDeclaratorList,
        ) -> glsl_lang::visitor::Visit {
            if let Some(n) = &l.head.name {
                self.add(&n.0);
            }
            for t in &l.tail {
                self.add(&t.ident.ident.0);
            }
            glsl_lang::visitor::Visit::Children
        }

        fn visit_condition(&mut self, c: &ast::Condition) -> glsl_lang::visitor::Visit {
            if let ast::ConditionData::Assignment(_, n, _) = &c.content {
                self.add(&n.0);
            }
            glsl_lang::visitor::Visit::Children
        }
    }
    use glsl_lang::visitor::Host;
    let mut names = Names::default();
    for (p, _) in parameters(f) {
        names.add(&p);
    }
    f.statement.visit(&mut names);
    names.0
}

/// A function's parameter names, each declared where the function starts.
fn parameters(f: &ast::FunctionDefinition) -> Vec<(String, usize)> {
    let at = span(f).start;
    let params = f.prototype.parameters.iter().filter_map(|p| parameter(p).1);
    params.map(|n| (n.to_string(), at)).collect()
}

/// The variable an assignment's target writes (`v`, `v.x`, `v[i]`).
fn root(e: &ast::Expr) -> Option<&str> {
    match &e.content {
        ast::ExprData::Variable(v) => Some(v.0.as_str()),
        ast::ExprData::Dot(b, _) | ast::ExprData::Bracket(b, _) => root(b),
        _ => None,
    }
}

/// A parameter's storage qualifier (`in`, `out`, `inout`) and name.
fn parameter(p: &ast::FunctionParameterDeclaration) -> (Option<String>, Option<&str>) {
    use ast::FunctionParameterDeclarationData as P;
    let storage = |q: &Option<ast::TypeQualifier>| {
        q.as_ref().and_then(|q| {
            q.qualifiers.iter().find_map(|x| match &x.content {
                ast::TypeQualifierSpecData::Storage(s) => Some(match &s.content {
                    ast::StorageQualifierData::In => "in",
                    ast::StorageQualifierData::Out => "out",
                    ast::StorageQualifierData::InOut => "inout",
                    _ => "other",
                }),
                _ => None,
            })
        })
    };
    match &p.content {
        P::Named(q, d) => (
            storage(q).map(str::to_string),
            Some(d.ident.ident.0.as_str()),
        ),
        P::Unnamed(q, _) => (storage(q).map(str::to_string), None),
    }
}

#[cfg(test)]
mod tests;
