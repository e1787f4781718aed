//! One block of one shader: its std140 table against naga's IR and WGSL's
//! natural layout.

use crate::diag::{Diagnostic, Location};
use crate::reflect::{BlockReflection, IrPlacement, ShaderReflection};
use crate::rules::{block_layout, Placed, Rules};

use super::{BlockTable, MemberRow};

/// The std140 table of one block of one shader, with its diagnostics.
pub fn block_table(
    shader: &ShaderReflection,
    b: &BlockReflection,
) -> (BlockTable, Vec<Diagnostic>) {
    let std = block_layout(b.members.iter().map(|m| &m.ty), Rules::Std140);
    let mut diags = Vec::new();
    let members = b
        .members
        .iter()
        .zip(&std.members)
        .map(|(m, s)| {
            let mut agrees = true;
            for (who, ir) in [("naga's IR", m.naga), ("WGSL", m.wgsl)] {
                let Some(ir) = ir else { continue };
                if let Some(d) =
                    compare_member(&b.id.name, m.name.as_str(), &m.location, s, &ir, who)
                {
                    agrees = false;
                    diags.push(d);
                }
            }
            MemberRow {
                name: m.name.clone(),
                internal: (m.internal != m.name).then(|| m.internal.clone()),
                ty: m.ty.to_string(),
                line: m.location.line,
                std140: *s,
                naga: m.naga,
                wgsl: m.wgsl,
                glslang: None,
                agrees,
                glsl_type: m.ty.clone(),
            }
        })
        .collect();
    if let Some(w) = b.wgsl_size {
        if w > std.size {
            diags.push(
                Diagnostic::warning(
                    crate::diag::Code::LayoutBindingSize,
                    format!(
                        "block `{}`: a GL application allocates {} bytes (std140), but WGSL \
                            requires a binding of at least {w} bytes",
                        b.id.name, std.size
                    ),
                    // The padding goes after the last member.
                    b.members
                        .last()
                        .map_or(b.location.clone(), |m| m.location.clone()),
                )
                .with_note(format!(
                    "allocate and bind {w} bytes: {} bytes of tail padding after the last \
                        member (WGSL rounds a struct's size up to its alignment)",
                    w - std.size
                )),
            );
        }
    }
    let table = BlockTable {
        id: b.id.clone(),
        stages: vec![shader.stage],
        declared: vec![format!("{}:{}", b.location.file, b.location.line)],
        std140_size: std.size,
        wgsl_size: b.wgsl_size,
        naga_size: b.naga_size,
        glslang_size: None,
        members,
    };
    (table, diags)
}

/// A difference between std140 and one IR view of a member, as an error
/// that says which bytes go where.
fn compare_member(
    block: &str,
    name: &str,
    loc: &Location,
    s: &Placed,
    ir: &IrPlacement,
    who: &str,
) -> Option<Diagnostic> {
    let problem = if s.offset != ir.offset {
        format!(
            "`{block}.{name}`: the application writes it at offset {} (std140), {who} reads it \
                at offset {}",
            s.offset, ir.offset
        )
    } else if s.layout.array_stride.is_some() && s.layout.array_stride != ir.array_stride {
        format!(
            "`{block}.{name}`: std140 array stride {}, {who} uses {}: every element after the \
                first is read from the wrong place",
            s.layout.array_stride.unwrap_or(0),
            ir.array_stride.map_or("none".into(), |x| x.to_string())
        )
    } else if s.layout.matrix_stride.is_some()
        // A matrix the port stores as an array of columns (`mat2` as
        // `vec4[2]`) has its column stride as the array's.
        && s.layout.matrix_stride != ir.matrix_stride.or(ir.array_stride)
    {
        format!(
            "`{block}.{name}`: std140 matrix column stride {}, {who} uses {}",
            s.layout.matrix_stride.unwrap_or(0),
            ir.matrix_stride.map_or("none".into(), |x| x.to_string())
        )
    } else {
        return None;
    };
    Some(Diagnostic::error(crate::diag::Code::LayoutMismatch, problem, loc.clone()).with_note(
        "std140 rounds structs and array elements up to 16 bytes (GL 4.6, 7.6.2.2, rules 4 and \
            9); declare the member so that both agree, e.g. `vec4` elements",
    ))
}
