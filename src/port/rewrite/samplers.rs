//! Samplers: combined samplers split into a texture and a sampler, their
//! uses, and the legacy texture functions and float tests naga lacks.

use super::*;

impl Porter<'_> {
    /// Combined samplers become a texture and a sampler (naga's GLSL
    /// front end takes only Vulkan GLSL's separate ones), each use the
    /// combined constructor `sampler2D(tex, tex_sampler)`, which every
    /// texture function takes. An array becomes one pair per element
    /// (WGSL has no arrays of textures without `binding_array`), indexed
    /// by constants only.
    pub(super) fn samplers(&mut self) {
        let s = self.s;
        // One replacement per declaration statement (`uniform sampler2D a, b;`).
        let mut decls: BTreeMap<usize, (Range<usize>, Pieces)> = BTreeMap::new();
        for d in &s.samplers {
            let mut pairs = Vec::new();
            for (i, element) in d.elements().iter().enumerate() {
                let base = match d.array {
                    Some(_) => format!("{}_{i}", d.name),
                    None => d.name.replace('.', "_"),
                };
                let texture = if d.array.is_some() || d.in_struct {
                    self.fresh(&base)
                } else {
                    base.clone()
                };
                let sampler = self.fresh(&format!("{base}_sampler"));
                let at = d.name_range.start;
                let tb = self.binding(&super::plan::texture_key(element), at);
                let sb = self.binding(&super::plan::sampler_key(element), at);
                let kind = if d.shadow { "samplerShadow" } else { "sampler" };
                pairs.push((
                    format!(
                        "layout(set = 0, binding = {tb}) uniform {} {texture}; \
                        layout(set = 0, binding = {sb}) uniform {kind} {sampler};",
                        d.texture
                    ),
                    at,
                ));
                self.log(
                    at,
                    format!(
                        "`{} {element}` split into `{} {texture}` (binding {tb}) and `{kind} \
                        {sampler}` (binding {sb})",
                        d.combined, d.texture
                    ),
                );
                self.textures.push(PortedTexture {
                    name: element.clone(),
                    texture: texture.clone(),
                    sampler: sampler.clone(),
                    ty: d.texture.clone(),
                    combined: d.combined.clone(),
                    shadow: d.shadow,
                    texture_binding: tb,
                    sampler_binding: sb,
                    unit: d.unit,
                    location: self.loc(d.range.clone()),
                });
            }
            if d.in_struct {
                // The struct uniform's own statement is the gathered
                // block's; its samplers are declared after `#version`.
                for (text, _) in pairs {
                    self.prelude.push('\n');
                    self.prelude.push_str(&text);
                }
                continue;
            }
            let entry = decls
                .entry(d.range.start)
                .or_insert_with(|| (d.range.clone(), Vec::new()));
            entry.1.extend(pairs.join_pieces(" "));
        }
        for (range, pieces) in decls.into_values() {
            self.ed.replace_pieces(range, pieces);
        }
        self.struct_sampler_members();
        self.sampler_uses();
    }

    /// A struct's sampler members leave its declaration (they are
    /// textures and samplers of their own); a struct of samplers only
    /// leaves its whole statement, as a comment.
    pub(super) fn struct_sampler_members(&mut self) {
        for (name, (range, members)) in &self.s.struct_fields {
            let samplers: Vec<&scan::Member> = members
                .iter()
                .filter(|m| scan::sampler_of(&m.ty).is_some())
                .collect();
            if samplers.is_empty() {
                continue;
            }
            if samplers.len() == members.len() {
                self.ed.replace(
                    range.clone(),
                    format!(
                        "/* struct {name}: its samplers are textures and samplers of their own */"
                    ),
                );
            } else {
                let mut done: Vec<Range<usize>> = Vec::new();
                for m in &samplers {
                    if !done.contains(&m.decl_range) {
                        self.ed.replace(m.decl_range.clone(), "");
                        done.push(m.decl_range.clone());
                    }
                }
            }
            self.log(
                range.start,
                format!("struct `{name}`: its sampler members moved out (naga holds no sampler in a struct)"),
            );
        }
    }

    /// Every use of a combined sampler, as the combined constructor.
    pub(super) fn sampler_uses(&mut self) {
        let by_name: BTreeMap<&str, &scan::SamplerDecl> = self
            .s
            .samplers
            .iter()
            .map(|d| (d.name.as_str(), d))
            .collect();
        let pair = |p: &Porter, element: &str| {
            p.textures
                .iter()
                .find(|t| t.name == element)
                .map(|t| format!("{}({}, {})", t.combined, t.texture, t.sampler))
        };
        let indexed: Vec<Range<usize>> = self
            .s
            .uses
            .iter()
            .filter_map(|u| match u {
                Use::Indexed { name, range, .. } if by_name.contains_key(name.as_str()) => {
                    Some(range.clone())
                }
                _ => None,
            })
            .collect();
        for u in &self.s.uses {
            match u {
                Use::Indexed { name, index, range } => {
                    let Some(d) = by_name.get(name.as_str()) else {
                        continue;
                    };
                    let element = index
                        .filter(|i| d.array.is_some_and(|n| *i < n))
                        .and_then(|i| pair(self, &format!("{name}[{i}]")));
                    if element.is_some() {
                        self.round_array_layer(d, range);
                    }
                    match element {
                        Some(with) => self.ed.replace(range.clone(), with),
                        None => self.errors.push(
                            Diagnostic::error(
                                crate::diag::Code::PortUnsupported,
                                format!(
                                    "sampler array `{name}` indexed by other than a constant \
                                    in range"
                                ),
                                self.loc(range.clone()),
                            )
                            .with_note(
                                "WGSL has no arrays of textures (without `binding_array`): \
                                the port splits the array into one texture per element, \
                                so each use needs a constant index",
                            ),
                        ),
                    }
                }
                Use::Member {
                    base,
                    member,
                    range,
                    ..
                } => {
                    let element = format!("{base}.{member}");
                    if !by_name.get(element.as_str()).is_some_and(|d| d.in_struct) {
                        continue;
                    }
                    if let Some(with) = pair(self, &element) {
                        self.ed.replace(range.clone(), with);
                    }
                }
                Use::Var { name, range } => {
                    let Some(d) = by_name.get(name.as_str()) else {
                        continue;
                    };
                    if indexed
                        .iter()
                        .any(|r| r.start <= range.start && range.end <= r.end)
                    {
                        continue;
                    }
                    if let Some(f) = self.filtered_integer_sampling(d, range) {
                        self.errors.push(
                            Diagnostic::error(
                                crate::diag::Code::PortUnsupported,
                                format!(
                                    "`{f}` of the integer texture `{name}`: WGSL samples \
                                    only float textures"
                                ),
                                self.loc(range.clone()),
                            )
                            .with_note(
                                "read it with `texelFetch` (GL samples integer textures \
                                with nearest filtering only)",
                            ),
                        );
                        continue;
                    }
                    self.round_array_layer(d, range);
                    match (d.array, pair(self, name)) {
                        (None, Some(with)) => self.ed.replace(range.clone(), with),
                        _ => self.errors.push(Diagnostic::error(
                            crate::diag::Code::PortUnsupported,
                            format!("sampler array `{name}` used whole: index it by a constant"),
                            self.loc(range.clone()),
                        )),
                    }
                }
                _ => {}
            }
        }
    }

    /// The sampling function (not `texelFetch`, `textureSize`) an integer
    /// sampler at `at` is the first argument of, if any.
    pub(super) fn filtered_integer_sampling(
        &self,
        d: &scan::SamplerDecl,
        at: &Range<usize>,
    ) -> Option<String> {
        if !(d.texture.starts_with('i') || d.texture.starts_with('u')) {
            return None;
        }
        self.sampling_call(at).map(|(name, _)| name.to_string())
    }

    /// The sampling call (not `texelFetch`, `textureSize`) whose first
    /// argument is at `at`: its name and argument ranges.
    pub(super) fn sampling_call(&self, at: &Range<usize>) -> Option<(&str, &[Range<usize>])> {
        self.s.uses.iter().find_map(|u| match u {
            Use::Call { name, args, .. } => {
                let first = args.first().is_some_and(|a| a == at);
                let lower = name.to_lowercase();
                let sampling = (lower.starts_with("texture") || lower.starts_with("shadow"))
                    && ![
                        "texturesize",
                        "texturequerylevels",
                        "texturesamples",
                        "texelfetch",
                    ]
                    .contains(&lower.as_str());
                (first && sampling).then_some((name.as_str(), args.as_slice()))
            }
            _ => None,
        })
    }

    /// GLSL picks an array texture's layer as `floor(layer + 0.5)` (GLSL
    /// 4.60 section 8.9); naga's `i32(layer)` truncates, so `0.7` would
    /// read layer 0 instead of 1. The coordinate is rounded first.
    pub(super) fn round_array_layer(&mut self, d: &scan::SamplerDecl, at: &Range<usize>) {
        let Some(size_and_layer) = (match (d.texture.trim_start_matches(['i', 'u']), d.shadow) {
            ("texture1DArray", false) => Some((2, 'y')),
            ("texture1DArray", true) | ("texture2DArray", false) => {
                Some((3, if d.shadow { 'y' } else { 'z' }))
            }
            ("texture2DArray", true) | ("textureCubeArray", false) => {
                Some((4, if d.shadow { 'z' } else { 'w' }))
            }
            _ => None,
        }) else {
            return;
        };
        let Some(coord) = self
            .sampling_call(at)
            .and_then(|(_, args)| args.get(1).cloned())
        else {
            return;
        };
        let (n, c) = size_and_layer;
        let key = format!("shadercheck_layer{n}{c}");
        let helper = match self.helpers.get(&key) {
            Some(h) => h.clone(),
            None => {
                let h = self.fresh(&key);
                self.prelude.push_str(&format!(
                    "\nvec{n} {h}(vec{n} p) {{ p.{c} = floor(p.{c} + 0.5); return p; }}"
                ));
                self.helpers.insert(key, h.clone());
                h
            }
        };
        self.ed
            .insert(coord.start, format!("{helper}("), coord.start);
        self.ed.insert(coord.end, ")", coord.start);
        self.log(
            coord.start,
            format!(
                "array layer of `{}` rounded as GLSL does (naga truncates it)",
                d.name
            ),
        );
    }

    /// `isnan` and `isinf` become tests of the bits (`floatBitsToUint`):
    /// naga's WGSL writer has no `isnan`/`isinf` (WGSL has none), and a
    /// driver may fold a float comparison that assumes no NaN, never a
    /// bit test. The same results for every float, overloaded for `float`
    /// and `vec2`-`vec4` as the built-ins are.
    pub(super) fn float_class_tests(&mut self) {
        for u in &self.s.uses {
            let Use::Call {
                name, name_range, ..
            } = u
            else {
                continue;
            };
            let (test, op, vop) = match name.as_str() {
                "isnan" => ("isnan", ">", "greaterThan"),
                "isinf" => ("isinf", "==", "equal"),
                _ => continue,
            };
            let key = format!("shadercheck_{test}");
            let helper = match self.helpers.get(&key) {
                Some(h) => h.clone(),
                None => {
                    let h = self.fresh(&key);
                    let mut defs = format!(
                        "\nbool {h}(float x) {{ return (floatBitsToUint(x) & 0x7fffffffu) {op} \
                         0x7f800000u; }}"
                    );
                    for n in 2..=4 {
                        defs.push_str(&format!(
                            "\nbvec{n} {h}(vec{n} x) {{ return {vop}(floatBitsToUint(x) & \
                             uvec{n}(0x7fffffffu), uvec{n}(0x7f800000u)); }}"
                        ));
                    }
                    self.prelude.push_str(&defs);
                    self.helpers.insert(key, h.clone());
                    h
                }
            };
            self.ed.replace(name_range.clone(), helper);
            self.log(
                name_range.start,
                format!("`{test}` -> a test of the float's bits (WGSL has no `{test}`)"),
            );
        }
    }

    /// `texture2D`, `textureCube`, `shadow2D`, ... (GLSL 1.x, removed from
    /// the core profile) become `texture`, `textureProj`, `textureLod`; a
    /// shadow function's `vec4` result is rebuilt from the core `float`
    /// (GL's default depth mode, luminance: `(r, r, r, 1)`).
    pub(super) fn legacy_texture_functions(&mut self) {
        for u in &self.s.uses {
            let Use::Call {
                name,
                name_range,
                range,
                args,
            } = u
            else {
                continue;
            };
            let lower = name.to_lowercase();
            let Some((_, core, shadow)) = LEGACY_TEXTURE_FUNCTIONS
                .iter()
                .find(|(legacy, _, _)| *legacy == lower)
            else {
                continue;
            };
            if self.s.globals.contains(name.as_str()) {
                continue; // the shader's own function of that name
            }
            let core = self.core_name(core, name, range, args);
            self.ed.replace(name_range.clone(), core);
            if *shadow {
                self.ed.insert(range.start, "vec4(vec3(", range.start);
                self.ed.insert(range.end, "), 1.0)", range.start);
            }
            let what = if *shadow {
                format!("`{name}` -> `vec4(vec3({core}(...)), 1.0)` (its GLSL 1.x result)")
            } else {
                format!("`{name}` -> `{core}`")
            };
            self.log(range.start, what);
        }
    }
}
