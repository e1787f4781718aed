//! `shadercheck layout --emit rust`: host-side `#[repr(C)]` structs with glam
//! types and explicit padding, one module per program, whose bytes are the
//! std140 layout the shaders read, padded to the binding size WGSL requires.
//! Every offset and size is asserted at compile time (`offset_of!`), and the
//! structs derive `bytemuck::Pod`, which rustc rejects if any padding were
//! implicit.

use std::collections::BTreeMap;
use std::fmt::Write;

use super::{BlockTable, LayoutReport};
use crate::rules::{layout_of, Rules};
use crate::types::{GlslType, Scalar};

/// Rust spelling of a GLSL type whose size equals its std140 size, and the
/// struct definitions it needs.
fn rust_type(ty: &GlslType, structs: &mut BTreeMap<String, String>) -> String {
    let vec = |s: &Scalar, n: u32| match s {
        Scalar::Float => format!("::glam::Vec{n}"),
        Scalar::Int => format!("::glam::IVec{n}"),
        Scalar::Uint | Scalar::Bool => format!("::glam::UVec{n}"),
        Scalar::Double => format!("::glam::DVec{n}"),
    };
    match ty {
        GlslType::Scalar { scalar } => match scalar {
            Scalar::Float => "::core::primitive::f32",
            Scalar::Int => "::core::primitive::i32",
            Scalar::Uint | Scalar::Bool => "::core::primitive::u32",
            Scalar::Double => "::core::primitive::f64",
        }
        .to_string(),
        GlslType::Vector { scalar, size } => vec(scalar, *size),
        // std140 pads every column to 16 bytes: Mat3A (three Vec3A) is 48.
        GlslType::Matrix {
            columns: 4,
            rows: 4,
            ..
        } => "::glam::Mat4".into(),
        GlslType::Matrix {
            columns: 3,
            rows: 3,
            ..
        } => "::glam::Mat3A".into(),
        GlslType::Matrix { columns, .. } => format!("[::glam::Vec4; {columns}]"),
        GlslType::Array { element, len } => {
            let n = len.unwrap_or(1);
            let el = layout_of(element, Rules::Std140);
            let stride = layout_of(ty, Rules::Std140).array_stride.unwrap_or(el.size);
            let inner = match element.as_ref() {
                // Elements padded to 16 bytes.
                GlslType::Vector {
                    scalar: Scalar::Float,
                    size: 3,
                } => "::glam::Vec3A".into(),
                GlslType::Scalar { .. } | GlslType::Vector { .. } if el.size != stride => {
                    let base = rust_type(&GlslType::scalar(scalar_of(element)), structs);
                    format!("[{base}; {}]", stride / 4)
                }
                e => rust_type(e, structs),
            };
            format!("[{inner}; {n}]")
        }
        GlslType::Struct { name, fields } => {
            if !structs.contains_key(name) {
                let members: Vec<(String, GlslType)> = fields.clone();
                let def = struct_def(
                    name,
                    &members,
                    layout_of(ty, Rules::Std140).size,
                    &format!("std140 struct `{name}`"),
                    structs,
                );
                structs.insert(name.clone(), def);
            }
            rust_ident(name)
        }
        GlslType::Opaque { name } => format!("() /* opaque {name} */"),
    }
}

fn scalar_of(t: &GlslType) -> Scalar {
    match t {
        GlslType::Scalar { scalar }
        | GlslType::Vector { scalar, .. }
        | GlslType::Matrix { scalar, .. } => *scalar,
        _ => Scalar::Float,
    }
}

/// A `#[repr(C)]` struct with explicit padding, its assertions and the
/// by-name byte access that packers and the offset test use.
fn struct_def(
    name: &str,
    members: &[(String, GlslType)],
    size: u32,
    doc: &str,
    structs: &mut BTreeMap<String, String>,
) -> String {
    let name = &rust_ident(name);
    let placed = crate::rules::block_layout(members.iter().map(|(_, t)| t), Rules::Std140);
    let mut fields = String::new();
    let mut asserts = String::new();
    let mut by_name = String::new();
    let mut at = 0;
    let mut pad = 0;
    for ((n, t), p) in members.iter().zip(&placed.members) {
        if p.offset > at {
            writeln!(
                fields,
                "    pub _pad{pad}: [::core::primitive::u8; {}],",
                p.offset - at
            )
            .unwrap();
            pad += 1;
        }
        let ty = rust_type(t, structs);
        let f = rust_ident(n);
        writeln!(fields, "    /// `{t} {n}` at offset {}", p.offset).unwrap();
        writeln!(fields, "    pub {f}: {ty},").unwrap();
        writeln!(
            asserts,
            "    assert!(::core::mem::offset_of!({name}, {f}) == {});",
            p.offset
        )
        .unwrap();
        writeln!(
            by_name,
            "            {n:?} => ::core::option::Option::Some(::bytemuck::bytes_of_mut(&mut self.{f})),"
        )
        .unwrap();
        at = p.offset + p.layout.size;
    }
    if size > at {
        writeln!(
            fields,
            "    pub _pad{pad}: [::core::primitive::u8; {}],",
            size - at
        )
        .unwrap();
    }
    writeln!(
        asserts,
        "    assert!(::core::mem::size_of::<{name}>() == {size});"
    )
    .unwrap();
    format!(
        concat!(
            "/// {doc}\n",
            "#[repr(C)]\n",
            "#[derive(Clone, Copy, Debug, PartialEq, ::bytemuck::Pod, ::bytemuck::Zeroable)]\n",
            "#[allow(non_snake_case, non_camel_case_types)]\n",
            "pub struct {name} {{\n",
            "{fields}}}\n",
            "\n",
            "const _: () = {{\n",
            "{asserts}}};\n",
            "\n",
            "impl super::HostBlock for {name} {{\n",
            "    fn field_bytes_mut(\n        &mut self,\n        member: &::core::primitive::str,\n    ) -> ::core::option::Option<&mut [::core::primitive::u8]> {{\n",
            "        match member {{\n",
            "{by_name}            _ => ::core::option::Option::None,\n",
            "        }}\n",
            "    }}\n",
            "\n",
            "    fn bytes(&self) -> &[::core::primitive::u8] {{\n",
            "        ::bytemuck::bytes_of(self)\n",
            "    }}\n",
            "}}\n",
        ),
        doc = doc,
        name = name,
        fields = fields,
        asserts = asserts,
        by_name = by_name,
    )
}

fn block_doc(program: &str, b: &BlockTable) -> String {
    let size = b.wgsl_size.unwrap_or(b.std140_size);
    let mut doc = format!(
        "std140 block `{}` (set 0, binding {}) of program `{program}`, declared at {}.",
        b.id.name,
        b.id.binding,
        b.declared.join(", ")
    );
    if size > b.std140_size {
        doc.push_str(&format!(
            "\n/// A GL application writes {} bytes; WGSL binds at least {size}, so the struct \
                carries {} bytes of tail padding.",
            b.std140_size,
            size - b.std140_size
        ));
    }
    doc
}

/// A Rust identifier for a GLSL name or a program name: characters other
/// than letters, digits and `_` become `_`, a leading digit gets a `_`, and
/// a Rust keyword is written raw (`r#match`), or with a trailing `_` where
/// Rust has no raw form (`self`, `Self`, `super`, `crate`, `_`).
pub fn rust_ident(name: &str) -> String {
    const KEYWORDS: &[&str] = &[
        "as", "async", "await", "break", "const", "continue", "dyn", "else", "enum", "extern",
        "false", "fn", "for", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut",
        "pub", "ref", "return", "static", "struct", "trait", "true", "type", "unsafe", "use",
        "where", "while", "abstract", "become", "box", "do", "final", "gen", "macro", "override",
        "priv", "try", "typeof", "unsized", "virtual", "yield",
    ];
    let mut id: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if id.is_empty() || id.starts_with(|c: char| c.is_ascii_digit()) {
        id.insert(0, '_');
    }
    if matches!(id.as_str(), "self" | "Self" | "super" | "crate" | "_") {
        id.push('_');
    } else if KEYWORDS.contains(&id.as_str()) {
        id.insert_str(0, "r#");
    }
    id
}

/// A snake-case module name (an ad-hoc pair is named by its two paths).
fn module_name(program: &str) -> String {
    let id = rust_ident(&program.to_lowercase());
    let mut out = String::with_capacity(id.len());
    for c in id.chars() {
        if !(c == '_' && out.ends_with('_')) {
            out.push(c);
        }
    }
    out
}

/// The Rust source for every block of every program in the report.
pub fn emit_rust(report: &LayoutReport) -> String {
    let mut out = String::from(concat!(
        "// Host-side uniform blocks of the corpus, generated by\n",
        "// `shadercheck layout --emit rust`. Do not edit.\n",
        "//\n",
        "// Each struct is `#[repr(C)]` with explicit padding: its bytes are the std140\n",
        "// layout the shaders read, padded to the binding size WGSL requires. Offsets\n",
        "// are asserted at compile time. Needs the crates glam (feature `bytemuck`)\n",
        "// and bytemuck (feature `derive`).\n",
        "\n",
        "/// By-name access to a block's members, for packing uniform values.\n",
        "pub trait HostBlock {\n",
        "    /// The bytes of a member, by its GLSL name.\n",
        "    fn field_bytes_mut(\n        &mut self,\n        member: &::core::primitive::str,\n    ) -> ::core::option::Option<&mut [::core::primitive::u8]>;\n",
        "    /// The whole block, ready for `queue.write_buffer`.\n",
        "    fn bytes(&self) -> &[::core::primitive::u8];\n",
        "}\n",
    ));
    let mut ctor = String::new();
    for p in &report.programs {
        let m = module_name(&p.name);
        let files = [&p.vertex, &p.fragment]
            .into_iter()
            .filter(|f| !f.is_empty())
            .map(String::as_str)
            .collect::<Vec<_>>()
            .join(" + ");
        writeln!(out, "\n/// Program `{}`: {files}.\npub mod {m} {{", p.name).unwrap();
        let mut structs = BTreeMap::new();
        let mut body = String::new();
        for b in &p.blocks {
            let members: Vec<(String, GlslType)> = b
                .members
                .iter()
                .map(|r| (r.name.clone(), r.glsl_type.clone()))
                .collect();
            let size = b.wgsl_size.unwrap_or(b.std140_size).max(b.std140_size);
            body.push_str(&struct_def(
                &b.id.name,
                &members,
                size,
                &block_doc(&p.name, b),
                &mut structs,
            ));
            body.push('\n');
            writeln!(
                ctor,
                concat!(
                    "        ({:?}, {:?}) => ",
                    "::core::option::Option::Some(::std::boxed::Box::new(<{}::{} as ::bytemuck::Zeroable>::zeroed())),"
                ),
                p.name,
                b.id.name,
                m,
                rust_ident(&b.id.name)
            )
            .unwrap();
        }
        for def in structs.values() {
            body.push_str(def);
            body.push('\n');
        }
        for line in body.trim_end().lines() {
            if line.is_empty() {
                out.push('\n');
            } else {
                writeln!(out, "    {line}").unwrap();
            }
        }
        out.push_str("}\n");
    }
    write!(
        out,
        concat!(
            "\n",
            "/// A zeroed block of a program, by program and block name.\n",
            "pub fn new_block(\n    program: &::core::primitive::str,\n    block: &::core::primitive::str,\n) -> ::core::option::Option<::std::boxed::Box<dyn HostBlock>> {{\n",
            "    match (program, block) {{\n",
            "{ctor}        _ => ::core::option::Option::None,\n",
            "    }}\n",
            "}}\n",
        ),
        ctor = ctor,
    )
    .unwrap();
    out
}
