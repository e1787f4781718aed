//! The same block in both stages of a program.

use crate::diag::{Diagnostic, Location};

use super::BlockTable;

/// The same block name in both stages of a program must be the same block.
pub(super) fn compare_stages(
    vs: &BlockTable,
    fs: &BlockTable,
    vs_loc: &Location,
    fs_loc: &Location,
) -> Option<Diagnostic> {
    let sig = |t: &BlockTable| {
        t.members
            .iter()
            .map(|m| (m.name.clone(), m.ty.clone(), m.std140.offset))
            .collect::<Vec<_>>()
    };
    let (a, b) = (sig(vs), sig(fs));
    if a == b {
        return None;
    }
    let first = a
        .iter()
        .zip(&b)
        .position(|(x, y)| x != y)
        .unwrap_or(a.len().min(b.len()));
    let describe = |s: &[(String, String, u32)]| {
        s.get(first).map_or("nothing".to_string(), |(n, t, o)| {
            format!("`{t} {n}` at offset {o}")
        })
    };
    Some(
        Diagnostic::error(
            crate::diag::Code::LayoutStageMismatch,
            format!(
                "block `{}` differs between the stages: member {} is {} in the vertex shader \
                    but {} in the fragment shader",
                vs.id.name,
                first,
                describe(&a),
                describe(&b)
            ),
            fs_loc.clone(),
        )
        .with_related(vs_loc.clone(), "the vertex shader's declaration"),
    )
}
