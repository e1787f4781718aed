//! GL 2.1's fixed-function state (`gl_ModelViewMatrix`, `gl_LightSource[i]`,
//! ...) into std140 blocks of the members the program reads.

use super::*;

impl Porter<'_> {
    /// Fixed-function built-ins into explicit declarations ([`fixed`]).
    pub(super) fn fixed_function(&mut self) {
        // (Nothing to declare still checks the uses: a member GL's state
        // does not have is an error.)
        let mine = fixed::used(self.s, self.stage);
        let s = self.s;
        // Where a built-in is first read (`ftransform()` reads the
        // projection-model-view matrix and `gl_Vertex`).
        let first_use = |name: &str| -> usize {
            let names: Vec<&str> = match name {
                "gl_ModelViewMatrix" => fixed::MATRICES.iter().map(|(b, _, _)| *b).collect(),
                n => vec![n],
            };
            let via_ftransform = matches!(name, "gl_ModelViewMatrix" | "gl_Vertex");
            s.uses
                .iter()
                .filter_map(|u| match u {
                    Use::Var { name: n, range } if names.contains(&n.as_str()) => Some(range.start),
                    Use::Call { name: n, range, .. } if via_ftransform && n == "ftransform" => {
                        Some(range.start)
                    }
                    _ => None,
                })
                .min()
                .unwrap_or(s.prelude_end)
        };
        // Blocks: the ones this stage reads, with the program's members.
        let mut instance: BTreeMap<String, String> = BTreeMap::new();
        for block in mine.blocks.keys() {
            let read = self
                .plan
                .fixed
                .blocks
                .get(block)
                .cloned()
                .unwrap_or_default();
            let per_light = fixed::per_light(block);
            let inst = {
                let mut c = block.chars();
                let lower: String = c
                    .next()
                    .map(|f| f.to_ascii_lowercase().to_string() + c.as_str())
                    .unwrap_or_default();
                self.fresh(&lower)
            };
            let builtin = fixed::builtin_of(block);
            let at = first_use(builtin);
            let binding = self.binding(block, at);
            let mut decl =
                format!("\nlayout(std140, set = 0, binding = {binding}) uniform {block} {{");
            let mut members = Vec::new();
            for (m, t) in fixed::declared_members(block, &read) {
                let stored = match (per_light, t) {
                    (true, "float") => format!(" vec4 {m}[{}];", fixed::MAX_LIGHTS),
                    (true, t) => format!(" {t} {m}[{}];", fixed::MAX_LIGHTS),
                    (false, t) => format!(" {t} {m};"),
                };
                decl.push_str(&stored);
                members.push(PortedMember {
                    name: m.to_string(),
                    internal: m.to_string(),
                    ty: fixed::glsl_type(t, per_light),
                    location: self.loc(at..at + builtin.len()),
                    default: None,
                });
            }
            decl.push_str(&format!(" }} {inst};"));
            self.prelude.push_str(&decl);
            let what = if block == "FixedFunction" {
                "matrices".to_string()
            } else {
                format!("`{builtin}`")
            };
            self.log(
                at,
                format!(
                    "fixed-function {what} -> std140 block `{block}` (binding {binding}), \
                    the members the program reads"
                ),
            );
            self.blocks.push(PortedBlock {
                id: BlockId {
                    name: block.clone(),
                    instance: Some(inst.clone()),
                    binding,
                    gathered: false,
                },
                packing: Packing::Std140,
                members,
                location: self.loc(at..at + builtin.len()),
            });
            instance.insert(block.clone(), inst);
        }
        // Inputs and varyings.
        let mut internal: BTreeMap<String, String> = BTreeMap::new();
        let mut own = FreeNumbers::new(self.inputs.iter().map(|v| v.location));
        for a in &mine.attributes {
            let Some((_, base, ty)) = fixed::ATTRIBUTES.iter().find(|(b, _, _)| b == a) else {
                continue;
            };
            let name = self.fresh(base);
            let location = own.take();
            let at = first_use(a);
            self.prelude
                .push_str(&format!("\nlayout(location = {location}) in {ty} {name};"));
            self.log(
                at,
                format!("fixed-function `{a}` -> vertex input `{name}` (location {location})"),
            );
            self.inputs.push(PortedVar {
                key: a.clone(),
                name: a.clone(),
                internal: name.clone(),
                ty: fixed::glsl_type(ty, false),
                location,
                qualifiers: Vec::new(),
                source: self.loc(at..at + a.len()),
            });
            internal.insert(a.clone(), name);
        }
        for key in &mine.varyings {
            let name = self.fresh(&fixed::varying_internal(key));
            let at = first_use(if key.starts_with("gl_TexCoord") {
                "gl_TexCoord"
            } else if self.stage == Stage::Vertex {
                "gl_FrontColor"
            } else {
                "gl_Color"
            });
            let location = self.location(key, at);
            let (dir, written) = match self.stage {
                Stage::Vertex => ("out", key.clone()),
                Stage::Fragment if key == "gl_FrontColor" => ("in", "gl_Color".to_string()),
                Stage::Fragment => ("in", key.clone()),
            };
            self.prelude.push_str(&format!(
                "\nlayout(location = {location}) {dir} vec4 {name};"
            ));
            self.log(
                at,
                format!("fixed-function `{written}` -> `{dir} vec4 {name}` (location {location})"),
            );
            let var = PortedVar {
                key: key.clone(),
                name: written.clone(),
                internal: name.clone(),
                ty: fixed::glsl_type("vec4", false),
                location,
                qualifiers: Vec::new(),
                source: self.loc(at..at + 2),
            };
            if self.stage == Stage::Vertex && key == "gl_FrontColor" {
                // GL 2.1 (section 2.15.4, applying 2.14.6) clamps a vertex
                // shader's colours to [0, 1] before they are interpolated
                // (in 3.0 and later's compatibility profile, while
                // GL_CLAMP_VERTEX_COLOR is TRUE, as it starts).
                self.epilogue
                    .push(format!("{name} = clamp({name}, 0.0, 1.0);"));
                self.log(
                    at,
                    "`gl_FrontColor` clamped to [0, 1] after `main`, as GL clamps a vertex \
                     shader's colours"
                        .to_string(),
                );
            }
            match self.stage {
                Stage::Vertex => self.outputs.push(var),
                Stage::Fragment => self.inputs.push(var),
            }
            internal.insert(written, name);
        }
        self.fixed_uses(&instance, &internal);
    }

    /// Every use of a fixed-function built-in, as its declaration's name.
    pub(super) fn fixed_uses(
        &mut self,
        instance: &BTreeMap<String, String>,
        internal: &BTreeMap<String, String>,
    ) {
        let s = self.s;
        let inner: Vec<Range<usize>> = s
            .uses
            .iter()
            .filter_map(|u| match u {
                Use::IndexedThenMember { base, range, .. }
                    if fixed::state_block(base).is_some_and(|b| b.per_light) =>
                {
                    Some(range.clone())
                }
                Use::Indexed { name, range, .. } if name == "gl_TexCoord" => Some(range.clone()),
                _ => None,
            })
            .collect();
        // The base name of an indexed use is rewritten with it; a name
        // inside its index is a use of its own.
        let inside = |r: &Range<usize>| inner.iter().any(|o| o.start == r.start);
        for u in &s.uses {
            match u {
                Use::Var { name, range } if !inside(range) => {
                    if let Some((_, m, _)) = fixed::MATRICES.iter().find(|(b, _, _)| b == name) {
                        if let Some(i) = instance.get("FixedFunction") {
                            self.ed.replace(range.clone(), format!("{i}.{m}"));
                        }
                    } else if let Some(sb) = fixed::state_block(name) {
                        match (sb.per_light, instance.get(sb.block)) {
                            (false, Some(i)) => self.ed.replace(range.clone(), i.clone()),
                            _ => self.errors.push(Diagnostic::error(
                                crate::diag::Code::PortLegacyBuiltin,
                                format!(
                                    "`{name}` read other than as `{name}[i].member` (or a member \
                                     it does not have)"
                                ),
                                self.loc(range.clone()),
                            )),
                        }
                    } else if let Some(n) = internal.get(name) {
                        self.ed.replace(range.clone(), n.clone());
                    }
                }
                Use::IndexedThenMember {
                    base,
                    member,
                    index_range,
                    range,
                } => {
                    let Some(sb) = fixed::state_block(base).filter(|b| b.per_light) else {
                        continue;
                    };
                    let Some((_, ty)) = sb.members.iter().find(|(m, _)| m == member) else {
                        self.errors.push(Diagnostic::error(
                            crate::diag::Code::PortLegacyBuiltin,
                            format!("`{base}[i]` has no member `{member}`"),
                            self.loc(range.clone()),
                        ));
                        continue;
                    };
                    let Some(i) = instance.get(sb.block) else {
                        continue;
                    };
                    // The index is copied, not re-typed, so that a rewrite
                    // inside it (another light's member) applies there.
                    let x = match (*ty, self.opts.fault) {
                        ("float", Some(PortFault::ShiftSplitElement)) => ".y",
                        ("float", _) => ".x",
                        _ => "",
                    };
                    self.ed.replace_with(
                        range.clone(),
                        vec![
                            Piece::Text(format!("{i}.{member}["), range.start),
                            Piece::Copy(index_range.clone()),
                            Piece::Text(format!("]{x}"), range.start),
                        ],
                    );
                }
                Use::Indexed { name, index, range } if name == "gl_TexCoord" => {
                    match index.and_then(|i| internal.get(&format!("gl_TexCoord[{i}]"))) {
                        Some(n) => self.ed.replace(range.clone(), n.clone()),
                        None => self.errors.push(Diagnostic::error(
                            crate::diag::Code::PortLegacyBuiltin,
                            format!(
                                "`gl_TexCoord` indexed by other than a constant up to {}",
                                fixed::MAX_TEXCOORD
                            ),
                            self.loc(range.clone()),
                        )),
                    }
                }
                Use::Call { name, range, .. } if name == "ftransform" => {
                    let (Some(ff), Some(v)) =
                        (instance.get("FixedFunction"), internal.get("gl_Vertex"))
                    else {
                        continue;
                    };
                    self.ed.replace(
                        range.clone(),
                        format!("({ff}.modelViewProjectionMatrix * {v})"),
                    );
                    self.log(
                        range.start,
                        "`ftransform()` -> the projection-model-view product",
                    );
                }
                _ => {}
            }
        }
    }
}
