//! Stage inputs and outputs: locations, I/O blocks flattened, varyings
//! split or widened, matrix inputs, fragment outputs.

use super::*;

impl Porter<'_> {
    pub(super) fn is_varying(&self, dir: Direction) -> bool {
        dir == Direction::of_varyings(self.stage)
    }

    pub(super) fn io_vars(&mut self) {
        // Non-varying I/O (vertex inputs, fragment outputs): declaration order.
        // (A matrix input takes a location per column.)
        let mut own = FreeNumbers::new(
            self.s
                .io_vars
                .iter()
                .filter(|v| !self.is_varying(v.direction))
                .filter_map(|v| v.location.map(|l| (l, columns_of(&v.ty).unwrap_or(1))))
                .flat_map(|(l, c)| l..l + c),
        );
        let mut groups: BTreeMap<usize, Vec<&scan::IoVar>> = BTreeMap::new();
        for v in &self.s.io_vars {
            groups.entry(v.range.start).or_default().push(v);
        }
        for vars in groups.values() {
            if let ([v], true) = (vars.as_slice(), vars.iter().any(|v| self.split_varying(v))) {
                let columns = self.piece_locations(&v.name, &v.ty, v.range.start);
                let m = SplitVarying {
                    key: v.name.clone(),
                    shown: v.name.clone(),
                    internal: v.name.clone(),
                    ty: v.ty.clone(),
                    dir: v.direction,
                    qualifiers: v.qualifiers.clone(),
                    at: v.range.start,
                };
                let text = self.split_pieces(&m, &columns);
                self.ed.replace(v.range.clone(), text);
                continue;
            }
            let mut decls = Vec::new();
            for v in vars {
                if self.split_varying(v) {
                    self.errors.push(Diagnostic::error(
                        crate::diag::Code::PortUnsupported,
                        format!(
                            "matrix or array varying `{}` declared with others in one \
                            statement: declare it on its own so its pieces can become varyings",
                            v.name
                        ),
                        self.loc(v.range.clone()),
                    ));
                    continue;
                }
                if self.is_varying(v.direction) {
                    self.unsplittable_varying(&v.name, &v.ty, v.range.clone());
                }
                let varying = self.is_varying(v.direction);
                let location = match (v.location, varying) {
                    (Some(l), _) => l,
                    (None, true) => self.location(&v.name, v.range.start),
                    (None, false) => own.take(),
                };
                let dir = if v.direction == Direction::In {
                    "in"
                } else {
                    "out"
                };
                let var = PortedVar {
                    key: v.name.clone(),
                    name: v.name.clone(),
                    internal: v.name.clone(),
                    ty: v.ty.clone(),
                    location,
                    qualifiers: v.qualifiers.clone(),
                    source: self.loc(v.range.clone()),
                };
                match v.direction {
                    Direction::In => self.inputs.push(var),
                    Direction::Out => self.outputs.push(var),
                }
                let why = match v.keyword.as_str() {
                    "attribute" | "varying" => format!("`{}` -> `{dir}`, ", v.keyword),
                    _ => String::new(),
                };
                if v.location.is_none() {
                    self.log(
                        v.range.start,
                        format!("{why}`{}`: location = {location}", v.name),
                    );
                } else if !why.is_empty() {
                    self.log(v.range.start, why.trim_end_matches(", ").to_string());
                }
                decls.push((v, location, dir));
            }
            let (v0, loc0, dir0) = decls[0];
            let matrix_input = self.stage == Stage::Vertex && v0.direction == Direction::In;
            if decls.len() == 1 && self.widens(v0) {
                self.widen_output(v0, loc0);
            } else if let (1, true, Some(c)) = (decls.len(), matrix_input, columns_of(&v0.ty)) {
                let more: Vec<u32> = (1..c)
                    .map(|k| match v0.location {
                        Some(l) => l + k,
                        None => own.take(),
                    })
                    .collect();
                self.matrix_input(v0, loc0, &more);
            } else if decls.len() == 1 {
                let text = match v0.location {
                    Some(_) => dir0.to_string(),
                    None => format!("layout(location = {loc0}) {dir0}"),
                };
                self.ed.replace(v0.keyword_range.clone(), text);
            } else {
                // `in vec3 a, b;` needs one declaration per location.
                let pieces = decls
                    .iter()
                    .map(|(v, l, d)| {
                        let q = qualifier_prefix(&v.qualifiers);
                        (
                            format!("layout(location = {l}) {q}{d} {} {};", v.ty, v.name),
                            v.range.start,
                        )
                    })
                    .collect::<Vec<_>>()
                    .join_pieces(" ");
                self.ed.replace_pieces(v0.range.clone(), pieces);
            }
        }
    }

    pub(super) fn io_blocks(&mut self) {
        for b in &self.s.io_blocks {
            let dir = if b.direction == Direction::In {
                "in"
            } else {
                "out"
            };
            if !self.opts.flatten_io_blocks {
                let key = b.members.first().map(|m| format!("{}.{}", b.name, m.name));
                let first = match key {
                    Some(k) => self.location(&k, b.range.start),
                    None => 0,
                };
                self.ed.replace(
                    b.qualifier_range.clone(),
                    format!("layout(location = {first}) {dir}"),
                );
                self.log(
                    b.range.start,
                    format!(
                        "I/O block `{}` kept as a block (flattening off): location = {first}",
                        b.name
                    ),
                );
                continue;
            }
            let mut pieces = Vec::new();
            for m in &b.members {
                let key = format!("{}.{}", b.name, m.name);
                let internal = match &b.instance {
                    Some(_) => self.fresh(&format!("{}_{}", b.name, m.name)),
                    None => m.name.clone(),
                };
                let mut quals = b.qualifiers.clone();
                quals.extend(m.qualifiers.iter().cloned());
                let shown = match &b.instance {
                    Some(i) => format!("{i}.{}", m.name),
                    None => m.name.clone(),
                };
                if plan::varying_pieces(&m.ty).is_some() {
                    let columns = self.piece_locations(&key, &m.ty, m.decl_range.start);
                    let mv = SplitVarying {
                        key,
                        shown,
                        internal: internal.clone(),
                        ty: m.ty.clone(),
                        dir: b.direction,
                        qualifiers: quals,
                        at: m.decl_range.start,
                    };
                    pieces.push((self.split_pieces(&mv, &columns), m.decl_range.start));
                    if let Some(inst) = &b.instance {
                        self.rewrite_member_uses(inst, &m.name, &internal, true);
                    }
                    continue;
                }
                self.unsplittable_varying(&shown, &m.ty, m.decl_range.clone());
                let location = self.location(&key, b.range.start);
                let q = qualifier_prefix(&quals);
                pieces.push((
                    format!(
                        "layout(location = {location}) {q}{dir} {} {internal};",
                        m.ty
                    ),
                    m.decl_range.start,
                ));
                self.log(
                    m.decl_range.start,
                    format!(
                        "I/O block member `{shown}` flattened to `{dir} {internal}` at location \
                        {location} (naga mis-scopes block members)"
                    ),
                );
                if let Some(inst) = &b.instance {
                    self.rewrite_member_uses(inst, &m.name, &internal, true);
                }
                let var = PortedVar {
                    key,
                    name: shown,
                    internal,
                    ty: m.ty.clone(),
                    location,
                    qualifiers: quals,
                    source: self.loc(m.decl_range.clone()),
                };
                match b.direction {
                    Direction::In => self.inputs.push(var),
                    Direction::Out => self.outputs.push(var),
                }
            }
            self.ed
                .replace_pieces(b.range.clone(), pieces.join_pieces("\n"));
        }
    }

    /// A `vec3` fragment output cannot feed an RGBA target in WebGPU (an
    /// output needs every component of its target's format, and wgpu may
    /// silently write nothing). The output becomes a private variable, and a
    /// new `main` (see [`Self::finish_widening`]) calls the user's and writes
    /// `vec4(value, 1.0)`: GL leaves alpha undefined here, 1.0 is what an RGB
    /// framebuffer shows.
    pub(super) fn widens(&self, v: &scan::IoVar) -> bool {
        self.stage == Stage::Fragment
            && v.direction == Direction::Out
            && v.ty == GlslType::vector(crate::types::Scalar::Float, 3)
            && self.s.main_name.is_some()
    }

    pub(super) fn widen_output(&mut self, v: &scan::IoVar, location: u32) {
        let wide = self.fresh(&format!("{}_rgba", v.name));
        self.ed
            .replace(v.range.clone(), format!("vec3 {};", v.name));
        self.prelude
            .push_str(&format!("\nlayout(location = {location}) out vec4 {wide};"));
        self.log(
            v.range.start,
            format!(
                "`out vec3 {}` widened to `out vec4 {wide}` (alpha 1.0) at location {location}: \
                WebGPU needs every component of an RGBA target",
                v.name
            ),
        );
        if let Some(o) = self.outputs.iter_mut().find(|o| o.name == v.name) {
            o.internal = wide.clone();
            o.ty = GlslType::vector(crate::types::Scalar::Float, 4);
        }
        self.epilogue
            .push(format!("{wide} = vec4({}, 1.0);", v.name));
    }

    /// A varying the port cannot split (an array of matrices or structs, an
    /// unsized array, a struct): naga would refuse it without a line.
    pub(super) fn unsplittable_varying(&mut self, name: &str, ty: &GlslType, at: Range<usize>) {
        if !matches!(ty, GlslType::Array { .. } | GlslType::Struct { .. }) {
            return;
        }
        self.errors.push(
            Diagnostic::error(
                crate::diag::Code::PortUnsupported,
                format!(
                    "varying `{name}` of type `{ty}` cannot be ported: WGSL's stage \
                    interface holds only scalars and vectors"
                ),
                self.loc(at),
            )
            .with_note(
                "the port splits a matrix into its columns and a sized array of scalars or \
                vectors into its elements; declare this one's pieces as varyings of their own",
            ),
        );
    }

    /// A matrix or a sized array passed between the stages (`out mat3
    /// tbn;`, `varying vec3 l[2];`): WGSL's stage interface holds only
    /// scalars and vectors, so the port splits it.
    pub(super) fn split_varying(&self, v: &scan::IoVar) -> bool {
        self.is_varying(v.direction) && plan::varying_pieces(&v.ty).is_some()
    }

    /// The planned location of each piece (column, element) of split
    /// varying `key`.
    pub(super) fn piece_locations(&mut self, key: &str, ty: &GlslType, at: usize) -> Vec<u32> {
        let c = plan::varying_pieces(ty).map_or(1, |(n, _)| n);
        (0..c)
            .map(|i| self.location(&plan::piece_key(key, i), at))
            .collect()
    }

    /// The declarations of a split varying: one varying a piece (a column,
    /// an element) at `locations`; a vertex output keeps the whole as a
    /// private global the new `main` copies out piece by piece after the
    /// user's, a fragment input gets it rebuilt before. Records each piece
    /// as a ported variable, as the IR declares them.
    pub(super) fn split_pieces(&mut self, m: &SplitVarying, locations: &[u32]) -> String {
        let SplitVarying {
            key,
            shown,
            internal,
            ty,
            dir,
            qualifiers,
            at,
        } = m;
        let (dir, at) = (*dir, *at);
        let Some((_, piece)) = plan::varying_pieces(ty) else {
            return String::new();
        };
        let (what, whole) = match ty {
            GlslType::Matrix { .. } => ("column", "matrix"),
            _ => ("element", "array"),
        };
        let names: Vec<String> = (0..locations.len())
            .map(|c| self.fresh(&format!("{internal}_{what}{c}")))
            .collect();
        let word = if dir == Direction::In { "in" } else { "out" };
        let q = qualifier_prefix(qualifiers);
        let mut text = String::new();
        for (c, (n, l)) in names.iter().zip(locations).enumerate() {
            text.push_str(&format!("layout(location = {l}) {q}{word} {piece} {n}; "));
            let var = PortedVar {
                key: plan::piece_key(key, c as u32),
                name: format!("{shown}[{c}]"),
                internal: n.clone(),
                ty: piece.clone(),
                location: *l,
                qualifiers: qualifiers.clone(),
                source: self.loc(at..at + 1),
            };
            match dir {
                Direction::In => {
                    self.inputs.push(var);
                }
                Direction::Out => {
                    self.outputs.push(var);
                    self.epilogue.push(format!("{n} = {internal}[{c}];"));
                }
            }
        }
        // (`vec3[2] l;`: the array type first, as GLSL allows since 1.20.)
        text.push_str(&format!("{ty} {internal};"));
        if dir == Direction::In {
            self.prologue
                .push(format!("{internal} = {ty}({});", names.join(", ")));
        }
        let list = locations
            .iter()
            .map(|l| l.to_string())
            .collect::<Vec<_>>()
            .join(", ");
        self.log(
            at,
            format!(
                "`{word} {ty} {shown}`: one `{piece}` varying a{} {what} (locations {list}), {} \
                (WGSL's stage interface holds only scalars and vectors)",
                if what == "element" { "n" } else { "" },
                if dir == Direction::In {
                    format!("the {whole} rebuilt at the start of `main`")
                } else {
                    format!("written from the {whole} at the end of `main`")
                }
            ),
        );
        text
    }

    /// A matrix vertex input (`in mat4 m;` at location L, a column a
    /// location): WGSL takes only scalars and vectors as stage inputs, so
    /// each column is an input of its own and `main` first rebuilds the
    /// matrix (a private global of the same name).
    pub(super) fn matrix_input(&mut self, v: &scan::IoVar, first: u32, more: &[u32]) {
        let (GlslType::Matrix { rows, columns, .. }, Some(_)) = (&v.ty, self.s.main_name.as_ref())
        else {
            return;
        };
        let locations: Vec<u32> = std::iter::once(first).chain(more.iter().copied()).collect();
        let names: Vec<String> = (0..*columns)
            .map(|c| self.fresh(&format!("{}_column{c}", v.name)))
            .collect();
        let mut text = String::new();
        for (n, l) in names.iter().zip(&locations) {
            text.push_str(&format!("layout(location = {l}) in vec{rows} {n}; "));
        }
        text.push_str(&format!("{} {};", v.ty, v.name));
        self.ed.replace(v.range.clone(), text);
        self.prologue
            .push(format!("{} = {}({});", v.name, v.ty, names.join(", ")));
        self.log(
            v.range.start,
            format!(
                "`in {} {}`: one `vec{rows}` input a column (locations {}), the matrix \
                rebuilt at the start of `main` (WGSL has no matrix stage inputs)",
                v.ty,
                v.name,
                locations
                    .iter()
                    .map(|l| l.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        );
    }

    /// Renames the user's `main` and appends a `main` that rebuilds the
    /// matrix inputs, calls it, then writes the widened outputs and the
    /// pieces of split varyings.
    pub(super) fn finish_widening(&mut self) {
        let Some(main) = self.s.main_name.clone() else {
            return;
        };
        if self.epilogue.is_empty() && self.prologue.is_empty() {
            return;
        }
        let user_main = self.fresh("main_ported");
        self.ed.replace(main.clone(), user_main.clone());
        let mut epilogue = "\nvoid main() {\n".to_string();
        for p in &self.prologue {
            epilogue.push_str(&format!("    {p}\n"));
        }
        epilogue.push_str(&format!("    {user_main}();\n"));
        for e in &self.epilogue {
            epilogue.push_str(&format!("    {e}\n"));
        }
        epilogue.push_str("}\n");
        self.ed.insert(self.s.end, epilogue, main.start);
    }

    /// `gl_FragColor` and `gl_FragData[i]` become declared outputs.
    /// A fragment shader writes its colours through `gl_FragColor`,
    /// through `gl_FragData`, or through outputs it declares: one of the
    /// three (GLSL 1.30 section 7.2; glslang refuses a mix). Mixed, the
    /// ported outputs would share location 0 and naga would say only that.
    pub(super) fn mixed_outputs(&mut self) -> bool {
        if self.stage != Stage::Fragment {
            return false;
        }
        let first = |n: &str| {
            self.s.uses.iter().find_map(|u| match u {
                Use::Var { name, range } | Use::Indexed { name, range, .. } if name == n => {
                    Some(range.clone())
                }
                _ => None,
            })
        };
        let (color, data) = (first("gl_FragColor"), first("gl_FragData"));
        let user = self
            .s
            .io_vars
            .iter()
            .find(|v| v.direction == Direction::Out && !v.name.starts_with("gl_"));
        let clash = match (&color, &data, user) {
            (Some(c), Some(d), _) => Some((
                c.clone(),
                "`gl_FragColor` and `gl_FragData` are both written".to_string(),
                self.loc(d.clone()),
                "`gl_FragData` written here".to_string(),
            )),
            (Some(r), None, Some(v)) | (None, Some(r), Some(v)) => Some((
                r.clone(),
                format!(
                    "`{}` is written beside the declared output `{}`",
                    if color.is_some() {
                        "gl_FragColor"
                    } else {
                        "gl_FragData"
                    },
                    v.name
                ),
                self.loc(v.range.clone()),
                format!("`{}` declared here", v.name),
            )),
            _ => None,
        };
        let Some((at, msg, related, what)) = clash else {
            return false;
        };
        self.errors.push(
            Diagnostic::error(crate::diag::Code::PortSyntax, msg, self.loc(at))
                .with_related(related, what)
                .with_note(
                    "a fragment shader writes its colours through gl_FragColor, gl_FragData \
                    or outputs it declares: one of them (GLSL 1.30 section 7.2)",
                ),
        );
        true
    }

    pub(super) fn frag_outputs(&mut self) {
        if self.mixed_outputs() {
            return;
        }
        let mut declared: BTreeMap<u32, String> = BTreeMap::new();
        let mut covered: Vec<Range<usize>> = Vec::new();
        for u in &self.s.uses {
            let (index, range) = match u {
                Use::Var { name, range } if name == "gl_FragColor" => (0, range),
                Use::Indexed { name, index, range } if name == "gl_FragData" => {
                    covered.push(range.clone());
                    match index {
                        Some(i) => (*i, range),
                        None => {
                            self.errors.push(Diagnostic::error(
                                crate::diag::Code::PortUnsupported,
                                "`gl_FragData` indexed by a non-constant expression cannot be \
                                    ported",
                                self.loc(range.clone()),
                            ));
                            continue;
                        }
                    }
                }
                _ => continue,
            };
            if self.stage != Stage::Fragment {
                continue;
            }
            let name = match declared.get(&index) {
                Some(n) => n.clone(),
                None => {
                    let n = self.fresh(if index == 0 { "fragColor" } else { "fragData" });
                    let n = if index == 0 { n } else { format!("{n}{index}") };
                    self.prelude
                        .push_str(&format!("\nlayout(location = {index}) out vec4 {n};"));
                    self.outputs.push(PortedVar {
                        key: n.clone(),
                        name: if index == 0 {
                            "gl_FragColor".into()
                        } else {
                            format!("gl_FragData[{index}]")
                        },
                        internal: n.clone(),
                        ty: GlslType::vector(crate::types::Scalar::Float, 4),
                        location: index,
                        qualifiers: Vec::new(),
                        source: self.loc(range.clone()),
                    });
                    self.log(
                        range.start,
                        format!(
                            "built-in output replaced by `layout(location = {index}) out vec4 {n}`"
                        ),
                    );
                    declared.insert(index, n.clone());
                    n
                }
            };
            self.ed.replace(range.clone(), name);
        }
        for u in &self.s.uses {
            if let Use::Var { name, range } = u {
                if name == "gl_FragData"
                    && !covered
                        .iter()
                        .any(|c| c.start <= range.start && range.end <= c.end)
                {
                    self.errors.push(Diagnostic::error(
                        crate::diag::Code::PortUnsupported,
                        "`gl_FragData` used without a constant index cannot be ported",
                        self.loc(range.clone()),
                    ));
                }
            }
        }
    }
}
