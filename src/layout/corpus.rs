//! The same block name across the shaders of the corpus.

use std::collections::BTreeMap;

use crate::diag::{Diagnostic, Location};
use crate::reflect::ShaderReflection;
use crate::rules::{block_layout, Rules};

/// One block declaration of one shader, reduced to what a buffer must match.
#[derive(Debug, Clone, PartialEq)]
struct Declaration {
    file: String,
    location: Location,
    members: Vec<(String, String, u32, Location)>,
}

/// The same block name declared differently in different shaders of the
/// corpus. Where one declaration disagrees with all the others, it is named
/// as the outlier with the member where it starts to differ: that is the
/// porting hint a user needs.
pub fn check_corpus(shaders: &[&ShaderReflection]) -> Vec<Diagnostic> {
    let mut decls: BTreeMap<&str, Vec<Declaration>> = BTreeMap::new();
    for s in shaders {
        for b in &s.blocks {
            let std = block_layout(b.members.iter().map(|m| &m.ty), Rules::Std140);
            decls.entry(&b.id.name).or_default().push(Declaration {
                file: s.file.clone(),
                location: b.location.clone(),
                members: b
                    .members
                    .iter()
                    .zip(&std.members)
                    .map(|(m, p)| {
                        (
                            m.name.clone(),
                            m.ty.to_string(),
                            p.offset,
                            m.location.clone(),
                        )
                    })
                    .collect(),
            });
        }
    }
    let mut out = Vec::new();
    for (block, ds) in decls {
        out.extend(member_conflicts(block, &ds));
    }
    out
}

/// Declarations that agree on a member's (type, offset), with the member's place in each.
type Group<'a> = ((String, u32), Vec<(&'a Declaration, &'a Location)>);

/// For each member name declared by several shaders: do they agree on its
/// type and offset?
fn member_conflicts(block: &str, ds: &[Declaration]) -> Vec<Diagnostic> {
    let mut names: Vec<&str> = Vec::new();
    for d in ds {
        for (n, ..) in &d.members {
            if !names.contains(&n.as_str()) {
                names.push(n);
            }
        }
    }
    let mut out = Vec::new();
    // Members after the first conflict usually move as a consequence: report
    // the cause, list the consequences in a note.
    let mut consequences: Vec<String> = Vec::new();
    let mut cause: Option<Diagnostic> = None;
    for name in names {
        // (type, offset) -> declarations
        let mut groups: Vec<Group> = Vec::new();
        for d in ds {
            if let Some((_, t, o, loc)) = d.members.iter().find(|(n, ..)| n == name) {
                let key = (t.clone(), *o);
                match groups.iter_mut().find(|(k, _)| *k == key) {
                    Some((_, g)) => g.push((d, loc)),
                    None => groups.push((key, vec![(d, loc)])),
                }
            }
        }
        if groups.len() < 2 {
            continue;
        }
        groups.sort_by_key(|(_, g)| std::cmp::Reverse(g.len()));
        let ((mt, mo), majority) = &groups[0];
        let describe = |t: &str, o: u32, g: &[(&Declaration, &Location)]| {
            let files: Vec<&str> = g.iter().map(|(d, _)| d.file.as_str()).collect();
            format!("`{t}` at offset {o} in {}", files.join(", "))
        };
        if cause.is_some() {
            let brief = |o: u32, g: &[(&Declaration, &Location)]| match g {
                [(d, _)] => format!("{o} in {}", d.file),
                _ => format!("{o} in {} shaders", g.len()),
            };
            let others: Vec<String> = groups[1..].iter().map(|((_, o), g)| brief(*o, g)).collect();
            consequences.push(format!(
                "`{name}` at offset {}, {}",
                brief(*mo, majority),
                others.join(", ")
            ));
            continue;
        }
        let ((ot, oo), minority) = &groups[groups.len() - 1];
        let (outlier, oloc) = minority[0];
        let lone = groups.len() == 2 && minority.len() == 1 && majority.len() >= 2;
        let message = if lone {
            format!(
                "`{block}.{name}` in {} disagrees with all {} other shaders that declare it: \
                    `{ot}` at offset {oo} there, `{mt}` at offset {mo} elsewhere",
                outlier.file,
                majority.len()
            )
        } else {
            let all: Vec<String> = groups
                .iter()
                .map(|((t, o), g)| describe(t, *o, g))
                .collect();
            format!(
                "`{block}.{name}` is laid out differently across the corpus: {}",
                all.join("; ")
            )
        };
        let mut d = Diagnostic::warning(crate::diag::Code::LayoutCorpus, message, oloc.clone())
            .with_related(majority[0].1.clone(), "the majority's declaration");
        if ds.iter().any(|d| {
            d.members.len() != ds[0].members.len()
                || d.members
                    .iter()
                    .zip(&ds[0].members)
                    .any(|(a, b)| a.0 != b.0)
        }) {
            let variants: Vec<String> = ds
                .iter()
                .map(|d| {
                    format!(
                        "{} {{ {} }}",
                        d.file,
                        d.members
                            .iter()
                            .map(|m| m.0.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                })
                .collect();
            d = d.with_note(format!(
                "`{block}` has different members in different shaders: {}",
                variants.join("; ")
            ));
        }
        d = d.with_note(
            "an application that fills one buffer for all of these shaders writes \
            this member where some of them do not read it",
        );
        cause = Some(d);
    }
    if let Some(mut d) = cause {
        if !consequences.is_empty() {
            d = d.with_note(format!(
                "members that move with it: {}",
                consequences.join("; ")
            ));
        }
        out.push(d);
    }
    out
}
