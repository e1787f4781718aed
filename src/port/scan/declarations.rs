//! Declarations: interface blocks, init-declarator lists (uniforms, I/O
//! variables, constants, samplers), their layouts and initialisers.

use super::*;

impl Scanner<'_> {
    pub(super) fn declaration(&mut self, d: &ast::Declaration, range: Range<usize>) {
        match &d.content {
            ast::DeclarationData::Block(b) => self.block(b, range),
            ast::DeclarationData::InitDeclaratorList(list) => self.init_list(list, range),
            ast::DeclarationData::FunctionPrototype(p) => {
                self.out.globals.insert(p.name.0.to_string());
            }
            _ => {}
        }
    }

    pub(super) fn block(&mut self, b: &ast::Block, range: Range<usize>) {
        let q = Qualifiers::read(&b.qualifier);
        let members = self.members(&b.fields);
        let instance = b.identifier.as_ref().map(|i| i.ident.0.to_string());
        if let Some(arr) = b.identifier.as_ref().and_then(|i| i.array_spec.as_ref()) {
            self.unsupported(
                span(arr),
                format!(
                    "arrays of block `{}` are not supported by the port",
                    b.name.0
                ),
                "",
            );
        }
        if let Some(i) = &instance {
            self.out.globals.insert(i.clone());
        }
        let qualifier_range = span(&b.qualifier);
        self.check_qualifiers(&q, qualifier_range.clone());
        match q.storage.as_deref() {
            Some("uniform") => {
                self.needs(140, qualifier_range.clone(), "a uniform block");
                self.check_uniform_layout(&q, &members, qualifier_range.clone(), &b.name.0);
                if instance.is_none() {
                    self.out
                        .globals
                        .extend(members.iter().map(|m| m.name.clone()));
                }
                self.out.uniform_blocks.push(UniformBlock {
                    name: b.name.0.to_string(),
                    instance,
                    packing: if q.layout.iter().any(|l| l == "std140") {
                        Packing::Std140
                    } else {
                        Packing::Shared
                    },
                    binding: q.binding,
                    members,
                    qualifier_range,
                    range,
                });
            }
            Some(dir @ ("in" | "out")) => {
                self.needs(150, qualifier_range.clone(), "an interface block");
                let direction = if dir == "in" {
                    Direction::In
                } else {
                    Direction::Out
                };
                self.check_io_direction(direction, range.clone(), &b.name.0);
                self.out.io_blocks.push(IoBlock {
                    name: b.name.0.to_string(),
                    instance,
                    direction,
                    qualifiers: q.interpolation,
                    members,
                    qualifier_range,
                    range,
                });
            }
            other => self.unsupported(
                qualifier_range,
                format!(
                    "`{}` blocks are not supported by the port",
                    other.unwrap_or("unqualified")
                ),
                "only uniform blocks and in/out interface blocks are ported",
            ),
        }
    }

    pub(super) fn check_io_direction(&mut self, dir: Direction, range: Range<usize>, name: &str) {
        let ok = dir == Direction::of_varyings(self.stage);
        if !ok {
            self.unsupported(
                range,
                format!(
                    "interface block `{name}` cannot be an {dir:?} block of a {} shader",
                    self.stage.name()
                ),
                "",
            );
        }
    }

    /// The checks of a uniform block that naga or WGSL cannot represent.
    pub(super) fn check_uniform_layout(
        &mut self,
        q: &Qualifiers,
        members: &[Member],
        range: Range<usize>,
        name: &str,
    ) {
        for l in &q.layout {
            match l.as_str() {
                "std140" | "column_major" | "binding" | "set" => {}
                "row_major" => self.unsupported(
                    range.clone(),
                    format!(
                        "`row_major` on block `{name}`: naga and WGSL only have \
                        column-major matrices"
                    ),
                    "transpose the matrices in the application and drop `row_major`",
                ),
                "shared" | "packed" => self.out.warnings.push(
                    Diagnostic::warning(
                        crate::diag::Code::PortPacking,
                        format!("block `{name}` is `{l}`; it is ported as std140"),
                        self.loc(range.clone()),
                    )
                    .with_note(
                        "a `shared`/`packed` layout is chosen by the GL driver: the \
                        application must query offsets; std140 is the layout it can rely on",
                    ),
                ),
                other => self.unsupported(
                    range.clone(),
                    format!(
                        "layout qualifier `{other}` on uniform block `{name}` is not \
                        supported"
                    ),
                    "",
                ),
            }
        }
        if !q
            .layout
            .iter()
            .any(|l| l == "std140" || l == "shared" || l == "packed")
        {
            self.out.warnings.push(Diagnostic::warning(
                crate::diag::Code::PortPacking,
                format!(
                    "block `{name}` declares no layout (GL's default is `shared`); it \
                        is ported as std140"
                ),
                self.loc(range.clone()),
            ));
        }
        for m in members {
            self.out.errors.extend(std140_member_errors(self.src, m));
        }
    }

    pub(super) fn members(&mut self, fields: &[ast::StructFieldSpecifier]) -> Vec<Member> {
        let mut out = Vec::new();
        for f in fields {
            let read = f.qualifier.as_ref().map(Qualifiers::read);
            // The layout rules here place members one after another: an
            // explicit placement would be laid out where it is not.
            if let Some(l) = read
                .iter()
                .flat_map(|q| &q.layout)
                .find(|l| *l == "offset" || *l == "align")
            {
                self.unsupported(
                    span(f),
                    format!("`layout({l} = ...)` on a block member is not supported"),
                    "declare the members in order, with padding members where the offsets leave gaps",
                );
            }
            let qualifiers = read.map(|q| q.all).unwrap_or_default();
            for id in &f.identifiers {
                let Some(ty) = self.ty(&f.ty, id.array_spec.as_ref()) else {
                    continue;
                };
                out.push(Member {
                    name: id.ident.0.to_string(),
                    ty,
                    name_range: span(&id.ident),
                    decl_range: span(f),
                    ty_range: span(&f.ty),
                    qualifiers: qualifiers.clone(),
                });
            }
        }
        out
    }

    pub(super) fn init_list(&mut self, list: &ast::InitDeclaratorList, range: Range<usize>) {
        let head = &list.head;
        let q = head
            .ty
            .qualifier
            .as_ref()
            .map(Qualifiers::read)
            .unwrap_or_default();
        if q.storage.as_deref() == Some("const") {
            let int = matches!(
                head.ty.ty.ty.content,
                ast::TypeSpecifierNonArrayData::Int | ast::TypeSpecifierNonArrayData::UInt
            );
            let value = match (&head.name, &head.initializer) {
                (Some(n), Some(i)) if int && head.array_specifier.is_none() => match &i.content {
                    ast::InitializerData::Simple(e) => self.const_int(e).map(|v| (n, v)),
                    _ => None,
                },
                _ => None,
            };
            if let Some((n, v)) = value {
                self.consts.insert(n.0.to_string(), v);
            }
        }
        if let Some(qr) = head.ty.qualifier.as_ref().map(span) {
            self.check_qualifiers(&q, qr.clone());
            if matches!(q.storage.as_deref(), Some("in" | "out")) {
                self.needs(130, qr, "`in` and `out` on a global");
            }
        }
        type Declared<'a> = (
            &'a ast::Identifier,
            Option<&'a ast::ArraySpecifier>,
            Option<&'a ast::Initializer>,
        );
        let names: Vec<Declared> = head
            .name
            .iter()
            .map(|n| (n, head.array_specifier.as_ref(), head.initializer.as_ref()))
            .chain(list.tail.iter().map(|t| {
                (
                    &t.ident.ident,
                    t.ident.array_spec.as_ref(),
                    t.initializer.as_ref(),
                )
            }))
            .collect();
        if let ast::TypeSpecifierNonArrayData::Struct(s) = &head.ty.ty.ty.content {
            if let Some(n) = &s.name {
                self.out.globals.insert(n.0.to_string());
                if let Ok(t) = self.non_array(&head.ty.ty.ty) {
                    self.out.structs.insert(n.0.to_string(), t);
                }
                let members = self.members(&s.fields);
                self.out
                    .struct_fields
                    .insert(n.0.to_string(), (range.clone(), members));
            }
        }
        for (ident, arr, init) in names {
            let name = ident.0.to_string();
            self.out.globals.insert(name.clone());
            let Some(ty) = self.ty(&head.ty.ty, arr) else {
                continue;
            };
            match q.storage.as_deref() {
                Some("uniform") => {
                    let kind = match &ty {
                        GlslType::Opaque { name } => sampler_kind(name).map(|k| (k, None)),
                        GlslType::Array { element, len } => match &**element {
                            GlslType::Opaque { name } => sampler_kind(name).map(|k| (k, *len)),
                            _ => None,
                        },
                        _ => None,
                    };
                    if let Some(((texture, combined, shadow), len)) = kind {
                        if matches!(ty, GlslType::Array { .. }) && len.is_none() {
                            self.unsupported(
                                range.clone(),
                                format!("sampler array `{name}` has no size"),
                                "give the array its size",
                            );
                            continue;
                        }
                        self.out.samplers.push(SamplerDecl {
                            name,
                            texture,
                            combined,
                            shadow,
                            array: len,
                            unit: q.binding,
                            range: range.clone(),
                            name_range: span(ident),
                            in_struct: false,
                        });
                        continue;
                    }
                    self.struct_samplers(&name, &ty, &range, span(ident));
                    if ty.is_opaque() {
                        self.unsupported(
                            range.clone(),
                            format!(
                                "opaque uniform `{name}` of type `{ty}` is not supported \
                                by the port yet"
                            ),
                            "naga's GLSL front end needs separate `texture2D` and `sampler` \
                                uniforms with explicit bindings",
                        );
                        continue;
                    }
                    if let Some(ast::InitializerData::Simple(e)) = init.map(|i| &i.content) {
                        self.initializer_type(&name, &ty, e);
                    }
                    let default = init.and_then(|i| self.const_values(i));
                    self.out.loose_uniforms.push(LooseUniform {
                        name,
                        ty,
                        has_initializer: init.is_some(),
                        default,
                        range: range.clone(),
                        name_range: span(ident),
                    });
                }
                Some(kw @ ("in" | "out" | "attribute" | "varying")) => {
                    let direction = match (kw, self.stage) {
                        ("in" | "attribute", _) | ("varying", Stage::Fragment) => Direction::In,
                        _ => Direction::Out,
                    };
                    if kw == "attribute" && self.stage != Stage::Vertex {
                        self.unsupported(
                            range.clone(),
                            "`attribute` is only valid in a vertex shader",
                            "",
                        );
                    }
                    self.out.io_vars.push(IoVar {
                        name,
                        ty,
                        direction,
                        location: q.location,
                        qualifiers: q.interpolation.clone(),
                        keyword: kw.to_string(),
                        keyword_range: q.storage_range.clone(),
                        range: range.clone(),
                    });
                }
                _ => {}
            }
        }
        if q.storage.as_deref() == Some("uniform")
            && q.layout.iter().any(|l| l != "location")
            && !q.layout.is_empty()
        {
            self.out.warnings.push(Diagnostic::warning(
                crate::diag::Code::PortLayout,
                "layout qualifiers on a loose uniform are dropped when it is gathered into a block",
                self.loc(range),
            ));
        }
    }
}
