//! Name resolution by GLSL's scoping rules (GLSL 4.60 section 4.2): every
//! variable a shader reads must be declared before it, in an enclosing
//! scope. naga's front end adds the members of an instance-named block to
//! the global scope, so an undeclared `dir` silently reads `Light.dir`, and
//! `vec4 pos = M * pos;` reads `Light.pos`; the port reports them instead, at
//! the line the user wrote.

use std::collections::HashMap;
use std::ops::Range;

use glsl_lang::ast;

use super::scan::span;
use crate::diag::{Code, Diagnostic, Location};
use crate::source::SourceFile;

/// A declared name: where, and whether it is part of the interface (an
/// input, output, uniform or block, whose repeats `scan` reports).
#[derive(Clone)]
struct Declared {
    range: Range<usize>,
    interface: bool,
}

struct Resolver<'a> {
    src: &'a SourceFile,
    scopes: Vec<HashMap<String, Declared>>,
    /// Member name to instance name, for instance-named blocks.
    members: HashMap<String, String>,
    errors: Vec<Diagnostic>,
}

/// Every read of a name no enclosing scope declares, as a located error.
pub fn undeclared(tu: &ast::TranslationUnit, src: &SourceFile) -> Vec<Diagnostic> {
    let mut r = Resolver {
        src,
        scopes: vec![HashMap::new()],
        members: HashMap::new(),
        errors: Vec::new(),
    };
    for d in &tu.0 {
        match &d.content {
            ast::ExternalDeclarationData::Declaration(d) => r.declaration(d),
            ast::ExternalDeclarationData::FunctionDefinition(f) => r.function(f),
            ast::ExternalDeclarationData::Preprocessor(_) => {}
        }
    }
    r.errors
}

impl Resolver<'_> {
    fn declare(&mut self, name: &ast::Identifier) {
        self.declare_as(name, false);
    }

    /// Declares a name in the innermost scope; a second declaration of it
    /// there is an error (GLSL 4.60 section 4.2.7), unless both are part of
    /// the interface (`scan` reports those, pointing at both).
    fn declare_as(&mut self, name: &ast::Identifier, interface: bool) {
        self.reserved(name);
        let here = Declared {
            range: span(name),
            interface,
        };
        let Some(scope) = self.scopes.last_mut() else {
            return;
        };
        if let Some(first) = scope.get(name.0.as_str()).cloned() {
            if !(first.interface && interface) {
                self.errors.push(
                    Diagnostic::error(
                        Code::PortRedefinition,
                        format!("`{}` is declared twice in one scope", name.0),
                        Location::new(self.src, here.range.clone()),
                    )
                    .with_related(Location::new(self.src, first.range), "first declared here"),
                );
            }
            return;
        }
        scope.insert(name.0.to_string(), here);
    }

    /// Names beginning `gl_` are reserved (GLSL 4.60 section 3.7): a shader
    /// may declare only the built-ins GLSL lets it redeclare (a size for
    /// `gl_TexCoord`, qualifiers for `gl_FragCoord`, `gl_Color`, ...).
    fn reserved(&mut self, name: &ast::Identifier) {
        const REDECLARABLE: &[&str] = &[
            "gl_TexCoord",
            "gl_FragCoord",
            "gl_FragDepth",
            "gl_ClipDistance",
            "gl_CullDistance",
            "gl_Color",
            "gl_SecondaryColor",
            "gl_FrontColor",
            "gl_BackColor",
            "gl_FrontSecondaryColor",
            "gl_BackSecondaryColor",
            "gl_Position",
            "gl_PointSize",
            "gl_ClipVertex",
            "gl_Layer",
            "gl_ViewportIndex",
            "gl_SampleMask",
            "gl_in",
            "gl_out",
        ];
        let n = name.0.as_str();
        if n.starts_with("gl_") && !REDECLARABLE.contains(&n) {
            self.errors.push(
                Diagnostic::error(
                    Code::PortSyntax,
                    format!("`{n}` begins with `gl_`, which GLSL reserves for its built-ins"),
                    Location::new(self.src, span(name)),
                )
                .with_note(
                    "rename it; a shader may redeclare only the built-ins GLSL allows \
                     (`gl_TexCoord`, `gl_FragCoord`, `gl_FragDepth`, `gl_Color`, ...)",
                ),
            );
        }
    }

    fn known(&self, name: &str) -> bool {
        // Built-ins (`gl_Position`, ...) are naga's to check.
        name.starts_with("gl_") || self.scopes.iter().rev().any(|s| s.contains_key(name))
    }

    fn scoped(&mut self, f: impl FnOnce(&mut Self)) {
        self.scopes.push(HashMap::new());
        f(self);
        self.scopes.pop();
    }

    fn declaration(&mut self, d: &ast::Declaration) {
        match &d.content {
            ast::DeclarationData::InitDeclaratorList(list) => {
                let head = &list.head;
                let interface = head
                    .ty
                    .qualifier
                    .as_ref()
                    .is_some_and(super::scan::is_interface);
                self.array(head.array_specifier.as_ref());
                self.array(head.ty.ty.array_specifier.as_ref());
                // A name is in scope after its initializer (section 4.2.2).
                if let Some(i) = &head.initializer {
                    self.initializer(i);
                }
                if let Some(n) = &head.name {
                    self.declare_as(n, interface);
                }
                for t in &list.tail {
                    self.array(t.ident.array_spec.as_ref());
                    if let Some(i) = &t.initializer {
                        self.initializer(i);
                    }
                    self.declare_as(&t.ident.ident, interface);
                }
            }
            ast::DeclarationData::Block(b) => match &b.identifier {
                Some(instance) => {
                    self.declare_as(&instance.ident, true);
                    for f in &b.fields {
                        for i in &f.identifiers {
                            self.members
                                .insert(i.ident.0.to_string(), instance.ident.0.to_string());
                        }
                    }
                }
                // The members of a block without an instance name are globals.
                None => {
                    for f in &b.fields {
                        for i in &f.identifiers {
                            self.declare_as(&i.ident, true);
                        }
                    }
                }
            },
            ast::DeclarationData::FunctionPrototype(_)
            | ast::DeclarationData::Precision(..)
            | ast::DeclarationData::Invariant(_)
            | ast::DeclarationData::TypeOnly(_) => {}
        }
    }

    fn array(&mut self, a: Option<&ast::ArraySpecifier>) {
        for d in a.iter().flat_map(|a| &a.dimensions) {
            if let ast::ArraySpecifierDimensionData::ExplicitlySized(e) = &d.content {
                self.expr(e);
            }
        }
    }

    fn initializer(&mut self, i: &ast::Initializer) {
        match &i.content {
            ast::InitializerData::Simple(e) => self.expr(e),
            ast::InitializerData::List(l) => l.iter().for_each(|i| self.initializer(i)),
        }
    }

    fn function(&mut self, f: &ast::FunctionDefinition) {
        self.reserved(&f.prototype.name);
        self.scoped(|r| {
            for p in &f.prototype.parameters {
                if let ast::FunctionParameterDeclarationData::Named(_, d) = &p.content {
                    r.declare(&d.ident.ident);
                }
            }
            // The body shares the parameters' scope (section 4.2.3).
            for s in &f.statement.statement_list {
                r.statement(s);
            }
        });
    }

    fn condition(&mut self, c: &ast::Condition) {
        match &c.content {
            ast::ConditionData::Expr(e) => self.expr(e),
            ast::ConditionData::Assignment(_, name, init) => {
                self.initializer(init);
                self.declare(name);
            }
        }
    }

    fn statement(&mut self, s: &ast::Statement) {
        match &s.content {
            ast::StatementData::Declaration(d) => {
                if let ast::DeclarationData::Invariant(_) = &d.content {
                    self.errors.push(Diagnostic::error(
                        Code::PortSyntax,
                        "`invariant` on its own declares an output invariant at global scope \
                         only (GLSL 4.60 section 4.8.1), not inside a function"
                            .to_string(),
                        Location::new(self.src, span(d)),
                    ));
                }
                self.declaration(d)
            }
            ast::StatementData::Expression(e) => {
                if let Some(e) = &e.0 {
                    self.expr(e);
                }
            }
            ast::StatementData::Selection(sel) => {
                self.expr(&sel.cond);
                match &sel.rest.content {
                    ast::SelectionRestStatementData::Statement(t) => {
                        self.scoped(|r| r.statement(t))
                    }
                    ast::SelectionRestStatementData::Else(t, e) => {
                        self.scoped(|r| r.statement(t));
                        self.scoped(|r| r.statement(e));
                    }
                }
            }
            ast::StatementData::Switch(sw) => {
                self.expr(&sw.head);
                self.scoped(|r| sw.body.iter().for_each(|s| r.statement(s)));
            }
            ast::StatementData::CaseLabel(c) => {
                if let ast::CaseLabelData::Case(e) = &c.content {
                    self.expr(e);
                }
            }
            ast::StatementData::Iteration(it) => self.scoped(|r| match &it.content {
                ast::IterationStatementData::While(c, body) => {
                    r.condition(c);
                    r.scoped(|r| r.statement(body));
                }
                ast::IterationStatementData::DoWhile(body, e) => {
                    r.scoped(|r| r.statement(body));
                    r.expr(e);
                }
                ast::IterationStatementData::For(init, rest, body) => {
                    match &init.content {
                        ast::ForInitStatementData::Expression(Some(e)) => r.expr(e),
                        ast::ForInitStatementData::Expression(None) => {}
                        ast::ForInitStatementData::Declaration(d) => r.declaration(d),
                    }
                    if let Some(c) = &rest.condition {
                        r.condition(c);
                    }
                    if let Some(e) = &rest.post_expr {
                        r.expr(e);
                    }
                    r.scoped(|r| r.statement(body));
                }
            }),
            ast::StatementData::Jump(j) => {
                if let ast::JumpStatementData::Return(Some(e)) = &j.content {
                    self.expr(e);
                }
            }
            ast::StatementData::Compound(c) => {
                self.scoped(|r| c.statement_list.iter().for_each(|s| r.statement(s)))
            }
        }
    }

    fn expr(&mut self, e: &ast::Expr) {
        use ast::ExprData as E;
        match &e.content {
            E::Variable(id) => {
                if !self.known(&id.0) {
                    let note = match self.members.get(id.0.as_str()) {
                        Some(instance) => format!(
                            "`{0}` is a member of the block instance `{instance}`: read it \
                            as `{instance}.{0}`",
                            id.0
                        ),
                        None => "a variable is in scope only after its declaration (and \
                            after its own initializer)"
                            .to_string(),
                    };
                    self.errors.push(
                        Diagnostic::error(
                            Code::PortUndeclared,
                            format!("`{}` is not declared here", id.0),
                            Location::new(self.src, span(e)),
                        )
                        .with_note(note),
                    );
                }
            }
            E::IntConst(_)
            | E::UIntConst(_)
            | E::BoolConst(_)
            | E::FloatConst(_)
            | E::DoubleConst(_) => {}
            E::Unary(_, a) | E::PostInc(a) | E::PostDec(a) | E::Dot(a, _) => self.expr(a),
            E::Binary(_, a, b) | E::Assignment(a, _, b) | E::Bracket(a, b) | E::Comma(a, b) => {
                self.expr(a);
                self.expr(b);
            }
            E::Ternary(a, b, c) => {
                self.expr(a);
                self.expr(b);
                self.expr(c);
            }
            // The callee is a function or a type, not a variable.
            E::FunCall(_, args) => args.iter().for_each(|a| self.expr(a)),
        }
    }
}
