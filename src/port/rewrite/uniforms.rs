//! Uniforms: blocks (bindings, padded arrays, matrices as columns, `bool`
//! members), loose uniforms gathered into one std140 block, and `bool`
//! struct members.

use super::*;

impl Porter<'_> {
    pub(super) fn uniform_blocks(&mut self) {
        // Member names that naga would put in the global scope next to ours.
        let mut others: BTreeMap<&str, usize> = BTreeMap::new();
        for b in &self.s.uniform_blocks {
            for m in &b.members {
                *others.entry(m.name.as_str()).or_default() += 1;
            }
        }
        for b in &self.s.uniform_blocks {
            let binding = self.binding(&b.name, b.qualifier_range.start);
            let qualifier = format!("layout(std140, set = 0, binding = {binding}) uniform");
            self.ed.replace(b.qualifier_range.clone(), qualifier);
            self.log(
                b.range.start,
                format!("uniform block `{}`: set = 0, binding = {binding}", b.name),
            );
            let mut members = Vec::new();
            let mut retyped: Vec<Range<usize>> = Vec::new();
            let pads = struct_pads(b.members.iter().map(|m| m.ty.clone()));
            for (m, pad) in b.members.iter().zip(pads) {
                if pad > 0 {
                    let names: Vec<String> = (0..pad)
                        .map(|k| self.fresh(&format!("shadercheck_pad{k}_")))
                        .collect();
                    let text: String = names.iter().map(|n| format!("float {n}; ")).collect();
                    self.ed.insert(m.decl_range.start, text, m.decl_range.start);
                    self.log(
                        m.decl_range.start,
                        format!(
                            "member `{}.{}`: {pad} padding float(s) before it, so naga places \
                            it where std140 does (naga does not round a struct's alignment \
                            to 16)",
                            b.name, m.name
                        ),
                    );
                }
                let boolean = uint_for_bool(&m.ty);
                let columns = two_row_columns(&m.ty);
                if let Some((uint, _)) = &boolean {
                    if !retyped.contains(&m.ty_range) {
                        self.ed.replace(m.ty_range.clone(), uint.clone());
                        retyped.push(m.ty_range.clone());
                    }
                    self.log(
                        m.decl_range.start,
                        format!(
                            "member `{}.{}`: `{}` stored as `{uint}` (std140 gives a bool 4 \
                            bytes; WGSL has no bool in a uniform buffer), each read compared \
                            with 0",
                            b.name, m.name, m.ty
                        ),
                    );
                }
                let collides = b.instance.is_some()
                    && (self.s.globals.contains(&m.name) || others.get(m.name.as_str()) > Some(&1));
                let internal = if collides {
                    let new = self.fresh(&format!("{}_{}", b.name, m.name));
                    self.ed.replace(m.name_range.clone(), new.clone());
                    self.log(
                        m.name_range.start,
                        format!(
                        "member `{}.{}` renamed `{new}`: naga puts block members in the global \
                            scope, where `{}` would shadow or be shadowed by another global",
                        b.name, m.name, m.name
                    ),
                    );
                    if boolean.is_none() && columns.is_none() {
                        self.rewrite_member_uses(
                            b.instance.as_deref().unwrap_or_default(),
                            &m.name,
                            &new,
                            false,
                        );
                    }
                    new
                } else {
                    m.name.clone()
                };
                if let Some((_, size)) = boolean {
                    self.rewrite_bool_reads(b.instance.as_deref(), &m.name, &internal, size);
                }
                if let Some(c) = columns {
                    let shared = b
                        .members
                        .iter()
                        .filter(|o| o.ty_range == m.ty_range)
                        .count();
                    self.columns_as_array(b, m, &internal, c, shared > 1);
                }
                if let GlslType::Array { element, .. } = &m.ty {
                    if let Some((padded, swizzle)) = scan::padded_element(element) {
                        let shared = b
                            .members
                            .iter()
                            .filter(|o| o.ty_range == m.ty_range)
                            .count();
                        self.pad_array(b, m, padded, swizzle, shared > 1);
                    }
                }
                members.push(PortedMember {
                    name: m.name.clone(),
                    internal,
                    ty: m.ty.clone(),
                    location: self.loc(m.decl_range.clone()),
                    default: None,
                });
            }
            self.blocks.push(PortedBlock {
                id: BlockId {
                    name: b.name.clone(),
                    instance: b.instance.clone(),
                    binding,
                    gathered: false,
                },
                packing: b.packing,
                members,
                location: self.loc(b.range.clone()),
            });
        }
    }

    /// A `float[N]` (`int`, `uint`, `vec2`...) member becomes `vec4[N]`, the
    /// bytes std140 gives it (16 per element), each element read through
    /// `.x` / `.xy`; a use of the whole array cannot be rewritten.
    pub(super) fn pad_array(
        &mut self,
        b: &scan::UniformBlock,
        m: &scan::Member,
        padded: &str,
        swizzle: &str,
        shared: bool,
    ) {
        if shared {
            self.errors.push(Diagnostic::error(
                crate::diag::Code::PortUnsupported,
                format!(
                    "array member `{}` shares its type with another member: declare it on \
                    its own so it can be stored as `{padded}` elements",
                    m.name
                ),
                self.loc(m.decl_range.clone()),
            ));
            return;
        }
        // The type's base keyword (`float` of `float` or `float[4]`).
        let ty_text = &self.src.text[m.ty_range.clone()];
        let word = ty_text
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(ty_text.len());
        self.ed.replace(
            m.ty_range.start..m.ty_range.start + word,
            padded.to_string(),
        );
        self.log(
            m.decl_range.start,
            format!(
                "member `{}.{}`: `{}` stored as `{padded}` elements (std140's 16-byte \
                stride), each element read as `{swizzle}`",
                b.name, m.name, m.ty
            ),
        );
        self.pad_array_reads(b.instance.as_deref(), &m.name, padded, swizzle);
    }

    /// A `mat2` / `matCx2` member becomes `vec4 m[C]` (std140 pads each
    /// 2-row column to 16 bytes, which WGSL's `matCx2` cannot express), and
    /// every read rebuilds the matrix: `matCx2(m[0].xy, ...)`.
    pub(super) fn columns_as_array(
        &mut self,
        b: &scan::UniformBlock,
        m: &scan::Member,
        internal: &str,
        columns: u32,
        shared: bool,
    ) {
        if shared {
            self.errors.push(Diagnostic::error(
                crate::diag::Code::PortUnsupported,
                format!(
                    "matrix member `{}` shares its type with another member: declare it on \
                    its own so its columns can be stored as `vec4`",
                    m.name
                ),
                self.loc(m.decl_range.clone()),
            ));
            return;
        }
        self.ed.replace(m.ty_range.clone(), "vec4");
        self.ed
            .insert(m.name_range.end, format!("[{columns}]"), m.name_range.end);
        self.log(
            m.decl_range.start,
            format!(
                "member `{}.{}`: `{}` stored as `vec4 {}[{columns}]` (std140's 16-byte \
                columns), each read rebuilt as `{}(...)`",
                b.name, m.name, m.ty, m.name, m.ty
            ),
        );
        self.rebuild_matrix_reads(
            b.instance.as_deref(),
            &m.name,
            internal,
            &m.ty.to_string(),
            columns,
        );
    }

    pub(super) fn rebuild_matrix_reads(
        &mut self,
        instance: Option<&str>,
        name: &str,
        internal: &str,
        ty: &str,
        columns: u32,
    ) {
        let whole = |e: &str| {
            let cols: Vec<String> = (0..columns).map(|c| format!("{e}[{c}].xy")).collect();
            format!("{ty}({})", cols.join(", "))
        };
        let read = match instance {
            Some(i) => whole(&format!("{i}.{internal}")),
            None => whole(internal),
        };
        for range in self.member_reads(instance, name) {
            self.ed.replace(range, read.clone());
        }
    }

    /// Every element read of a padded array gets its swizzle; a use of the
    /// whole array is an error at its line.
    pub(super) fn pad_array_reads(
        &mut self,
        instance: Option<&str>,
        name: &str,
        padded: &str,
        swizzle: &str,
    ) {
        let mut inserts = Vec::new();
        let mut indexed_starts = Vec::new();
        for u in &self.s.uses {
            match (u, instance) {
                (
                    Use::IndexedMember {
                        base,
                        member,
                        range,
                    },
                    Some(i),
                ) if base == i && member == name => {
                    inserts.push(range.end);
                    indexed_starts.push(range.start);
                }
                (Use::Indexed { name: n, range, .. }, None) if n == name => {
                    inserts.push(range.end);
                    indexed_starts.push(range.start);
                }
                _ => {}
            }
        }
        let whole: Vec<Range<usize>> = self
            .member_reads(instance, name)
            .into_iter()
            .filter(|r| !indexed_starts.contains(&r.start))
            .collect();
        for r in whole {
            self.errors.push(
                Diagnostic::error(
                    crate::diag::Code::PortUnsupported,
                    format!(
                        "`{name}` is used as a whole array; it is stored as `{padded}` elements, \
                        so only its elements can be read"
                    ),
                    self.loc(r),
                )
                .with_note("index it (`a[i]`) where it is read"),
            );
        }
        // A boolean element is the boolean again: `(b[i].x != 0u)`,
        // `notEqual(b[i].xy, uvec2(0u))`.
        let width = swizzle.len() - 1;
        let boolean = padded == "uvec4" && self.is_bool_array(instance, name);
        for (at, start) in inserts.into_iter().zip(indexed_starts) {
            if !boolean {
                self.ed.insert(at, swizzle.to_string(), at);
            } else if width == 1 {
                self.ed.insert(start, "(", start);
                self.ed.insert(at, format!("{swizzle} != 0u)"), at);
            } else {
                self.ed.insert(start, "notEqual(", start);
                self.ed
                    .insert(at, format!("{swizzle}, uvec{width}(0u))"), at);
            }
        }
    }

    /// Whether a uniform (a block member, or a loose uniform) is an array
    /// of `bool`/`bvecN`.
    pub(super) fn is_bool_array(&self, instance: Option<&str>, name: &str) -> bool {
        let bool_array = |t: &GlslType| matches!(t, GlslType::Array { element, .. } if uint_for_bool(element).is_some());
        let in_block = self.s.uniform_blocks.iter().any(|b| {
            b.instance.as_deref() == instance
                && b.members
                    .iter()
                    .any(|m| m.name == name && bool_array(&m.ty))
        });
        let loose = instance.is_none()
            && self
                .s
                .loose_uniforms
                .iter()
                .any(|u| u.name == name && bool_array(&u.ty));
        in_block || loose
    }

    /// Every read of a boolean stored as `uint`: `instance.member` (or the
    /// bare name of an instance-less block's member) becomes the boolean
    /// again, `(x != 0u)` or `notEqual(x, uvecN(0u))`.
    pub(super) fn rewrite_bool_reads(
        &mut self,
        instance: Option<&str>,
        member: &str,
        internal: &str,
        size: Option<u32>,
    ) {
        let read = |e: String| match size {
            None => format!("({e} != 0u)"),
            Some(n) => format!("notEqual({e}, uvec{n}(0u))"),
        };
        let text = match instance {
            Some(i) => read(format!("{i}.{internal}")),
            None => read(internal.to_string()),
        };
        for range in self.member_reads(instance, member) {
            self.ed.replace(range, text.clone());
        }
    }

    /// The ranges of every read of a uniform block member: `instance.member`,
    /// or the bare name of an instance-less block's member.
    pub(super) fn member_reads(&self, instance: Option<&str>, member: &str) -> Vec<Range<usize>> {
        self.s
            .uses
            .iter()
            .filter_map(|u| match (u, instance) {
                (
                    Use::Member {
                        base,
                        member: m,
                        range,
                        ..
                    },
                    Some(i),
                ) if base == i && m == member => Some(range.clone()),
                (Use::Var { name, range }, None) if name == member => Some(range.clone()),
                _ => None,
            })
            .collect()
    }

    /// Rewrites every use `instance.member`: the member's name alone
    /// (`whole == false`: a renamed block member) or the whole expression
    /// (a flattened I/O block member, now a variable of its own).
    pub(super) fn rewrite_member_uses(
        &mut self,
        instance: &str,
        member: &str,
        with: &str,
        whole: bool,
    ) {
        for u in &self.s.uses {
            if let Use::Member {
                base,
                member: m,
                range,
                member_range,
            } = u
            {
                if base == instance && m == member {
                    let at = if whole { range } else { member_range };
                    self.ed.replace(at.clone(), with.to_string());
                }
            }
        }
    }

    pub(super) fn loose_uniforms(&mut self) {
        // A struct uniform of samplers only has nothing left to gather.
        let (us, emptied): (Vec<&scan::LooseUniform>, Vec<&scan::LooseUniform>) =
            self.s.loose_uniforms.iter().partition(|u| {
                !matches!(scan::without_samplers(&u.ty), GlslType::Struct { fields, .. } if fields.is_empty())
            });
        for u in &emptied {
            if !us.iter().any(|o| o.range == u.range) {
                self.ed.replace(u.range.clone(), "");
            }
        }
        let Some(first) = us.first().copied() else {
            return;
        };
        let name = gathered_block_name(self.stage);
        let binding = self.binding(name, first.range.start);
        let mut pieces = vec![(
            format!("layout(std140, set = 0, binding = {binding}) uniform {name} {{"),
            first.range.start,
        )];
        let mut members = Vec::new();
        let pads = struct_pads(us.iter().map(|u| scan::without_samplers(&u.ty)));
        for (u, pad) in us.iter().zip(pads) {
            // (A struct's samplers are textures of their own.)
            let held = scan::without_samplers(&u.ty);
            let m = scan::Member {
                name: u.name.clone(),
                ty: held.clone(),
                name_range: u.name_range.clone(),
                decl_range: u.range.clone(),
                ty_range: u.range.clone(),
                qualifiers: Vec::new(),
            };
            self.errors.extend(scan::std140_member_errors(self.src, &m));
            let padded = match &u.ty {
                GlslType::Array { element, len } => {
                    scan::padded_element(element).map(|(p, sw)| (p, sw, *len))
                }
                _ => None,
            };
            let stored = match (uint_for_bool(&u.ty), padded) {
                _ if two_row_columns(&u.ty).is_some() => {
                    let c = two_row_columns(&u.ty).unwrap_or(2);
                    self.rebuild_matrix_reads(None, &u.name, &u.name, &u.ty.to_string(), c);
                    format!("vec4 {}[{c}]", u.name)
                }
                (Some((uint, size)), _) => {
                    self.rewrite_bool_reads(None, &u.name, &u.name, size);
                    format!("{uint} {}", u.name)
                }
                (None, Some((p, swizzle, len))) => {
                    self.pad_array_reads(None, &u.name, p, swizzle);
                    let n = len.map_or(String::new(), |n| n.to_string());
                    format!("{p} {}[{n}]", u.name)
                }
                (None, None) => format!("{} {}", u.ty, u.name),
            };
            for k in 0..pad {
                let name = self.fresh(&format!("shadercheck_pad{k}_"));
                pieces.push((format!(" float {name};"), u.name_range.start));
            }
            pieces.push((format!(" {stored};"), u.name_range.start));
            let default = u.default.as_ref().and_then(|d| default_value(d, &held));
            if let Some(d) = &default {
                self.log(
                    u.range.start,
                    format!(
                        "loose uniform `{}`: its initializer ({} value(s)) is the value the \
                        block holds until the application writes one",
                        u.name,
                        d.len()
                    ),
                );
            }
            if u.has_initializer && default.is_none() {
                self.errors.push(
                    Diagnostic::error(
                        crate::diag::Code::PortUnsupported,
                        format!(
                            "loose uniform `{}` has an initializer, which a uniform block \
                            cannot hold",
                            u.name
                        ),
                        self.loc(u.range.clone()),
                    )
                    .with_note(
                        "only a constant initializer (literals and constructors of them) \
                        is kept as the uniform's value; remove it and have the application \
                        write the value",
                    ),
                );
            }
            members.push(PortedMember {
                name: u.name.clone(),
                internal: u.name.clone(),
                ty: held,
                location: self.loc(u.range.clone()),
                default,
            });
        }
        pieces.push((" };".to_string(), first.range.start));
        let at = self.gathered_block_position(&us);
        let mut done = vec![];
        if at == first.range.start {
            self.ed.replace_pieces(first.range.clone(), pieces);
            done.push(first.range.clone());
        } else {
            // (Each member keeps its own line in the source map.)
            let mut pieces = pieces;
            pieces.insert(0, ("\n".to_string(), first.range.start));
            self.ed.replace_pieces(at..at, pieces);
        }
        for u in &us {
            if !done.contains(&u.range) {
                self.ed.replace(u.range.clone(), "");
                done.push(u.range.clone());
            }
        }
        for u in us {
            self.log(
                u.range.start,
                format!(
                    "loose uniform `{}` gathered into std140 block `{name}` (binding {binding})",
                    u.name
                ),
            );
        }
        self.blocks.push(PortedBlock {
            id: BlockId {
                name: name.to_string(),
                instance: None,
                binding,
                gathered: true,
            },
            packing: Packing::Std140,
            members,
            location: self.loc(first.range.clone()),
        });
    }

    /// Where the gathered block goes: at the first loose uniform, unless a
    /// member's struct type is declared after it (GLSL lets a struct follow
    /// the first uniform; a block member needs its type declared first),
    /// then right after the last such struct. A read of a gathered uniform
    /// before that point could not see the block: an error at the read.
    pub(super) fn gathered_block_position(&mut self, us: &[&scan::LooseUniform]) -> usize {
        let first = us[0].range.start;
        let at = us
            .iter()
            .flat_map(|u| struct_names(&u.ty))
            .filter_map(|n| self.s.struct_fields.get(&n).map(|(decl, _)| decl.end))
            .fold(first, usize::max);
        if at == first {
            return at;
        }
        let names: BTreeSet<&str> = us.iter().map(|u| u.name.as_str()).collect();
        for u in &self.s.uses {
            let (name, range) = match u {
                Use::Var { name, range } => (name.as_str(), range),
                Use::Member { base, range, .. } => (base.as_str(), range),
                _ => continue,
            };
            if names.contains(name) && range.start < at {
                self.errors.push(Diagnostic::error(
                    crate::diag::Code::PortUnsupported,
                    format!(
                        "loose uniform `{name}` is read before the struct declarations its \
                        block needs: the gathered block cannot be placed before this read"
                    ),
                    self.loc(range.clone()),
                ));
                break;
            }
        }
        at
    }

    /// A struct that a uniform holds stores its `bool` fields as `uint`
    /// (std140's 4 bytes; naga's uniforms cannot hold a bool): the field's
    /// type changes in the declaration and each read `u.flag` /
    /// `u[i].flag` of a loose uniform becomes `(u.flag != 0u)`. The struct
    /// must serve only as the uniform's type: any other use of its name (a
    /// local, a parameter, a constructor) would read a `uint` as a `bool`,
    /// so it is refused at that use.
    pub(super) fn struct_bools(&mut self) {
        let s = self.s;
        // The loose uniforms each global struct is the type of.
        let mut held: BTreeMap<&str, Vec<&scan::LooseUniform>> = BTreeMap::new();
        for u in &s.loose_uniforms {
            for n in struct_names(&u.ty) {
                if let Some((k, _)) = s.struct_fields.get_key_value(&n) {
                    held.entry(k.as_str()).or_default().push(u);
                }
            }
        }
        for (name, uniforms) in held {
            let (decl, fields) = &s.struct_fields[name];
            let bools: Vec<(&scan::Member, String, Option<u32>)> = fields
                .iter()
                .filter_map(|f| uint_for_bool(&f.ty).map(|(u, n)| (f, u, n)))
                .collect();
            if bools.is_empty() {
                continue;
            }
            let mut ok_ranges: Vec<Range<usize>> =
                uniforms.iter().map(|u| u.range.clone()).collect();
            ok_ranges.push(decl.clone());
            if let Some(at) = other_use(&self.src.text, name, &ok_ranges) {
                self.errors.push(
                    Diagnostic::error(
                        crate::diag::Code::PortUnsupported,
                        format!(
                            "struct `{name}` holds a `bool` and is the type of a uniform, which \
                        stores it as a `uint`: it cannot also serve here"
                        ),
                        self.loc(at..at + name.len()),
                    )
                    .with_note("declare a struct of its own for the uniform"),
                );
                continue;
            }
            let users: Vec<&str> = uniforms.iter().map(|u| u.name.as_str()).collect();
            for (f, uint, size) in bools {
                self.ed.replace(f.ty_range.clone(), uint.clone());
                self.log(
                    f.decl_range.start,
                    format!(
                        "struct `{name}`: `{}` stored as `{uint}` (a uniform holds it; std140 \
                        stores a bool in 4 bytes), each read compared with 0",
                        f.name
                    ),
                );
                let test = match size {
                    None => (String::from("("), String::from(" != 0u)")),
                    Some(n) => (String::from("notEqual("), format!(", uvec{n}(0u))")),
                };
                for u in &s.uses {
                    let (base, member, range) = match u {
                        Use::Member {
                            base,
                            member,
                            range,
                            ..
                        }
                        | Use::IndexedThenMember {
                            base,
                            member,
                            range,
                            ..
                        } => (base, member, range),
                        _ => continue,
                    };
                    if users.contains(&base.as_str()) && *member == f.name {
                        self.ed.insert(range.start, test.0.clone(), range.start);
                        self.ed.insert(range.end, test.1.clone(), range.end);
                    }
                }
            }
        }
    }
}
