//! The stage interface of a program: every fragment input must be written
//! by a vertex output of the same name (or the one the manifest maps it
//! to), type and interpolation. Not a layout check: it is about varyings.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::diag::{Diagnostic, Location};
use crate::reflect::ShaderReflection;

/// A fragment input and the vertex output that feeds it.
#[derive(Debug, Clone, Serialize)]
pub struct InterfaceRow {
    pub input: String,
    #[serde(rename = "type")]
    pub ty: String,
    pub location: u32,
    /// The vertex output it reads (`None`: nothing writes it).
    pub output: Option<String>,
    pub output_location: Option<u32>,
    pub ok: bool,
}

/// Every fragment input must be written by a vertex output of the same name
/// (or the one the manifest maps it to) and type.
pub fn check_interface(
    vs: &ShaderReflection,
    fs: &ShaderReflection,
    renames: &BTreeMap<String, String>,
) -> (Vec<InterfaceRow>, Vec<String>, Vec<Diagnostic>) {
    let mut rows = Vec::new();
    let mut diags = Vec::new();
    let mut read = Vec::new();
    let written: Vec<String> = vs.outputs.iter().map(|o| o.name.clone()).collect();
    for input in &fs.inputs {
        let key = renames.get(&input.key).unwrap_or(&input.key);
        let output = vs.outputs.iter().find(|o| &o.key == key);
        let ok = match output {
            None => {
                let mut d = Diagnostic::error(
                    crate::diag::Code::InterfaceUnmatched,
                    format!(
                        "fragment input `{}` is not written by the vertex shader",
                        input.name
                    ),
                    input.source.clone(),
                )
                .with_related(
                    Location::file(vs.file.clone()),
                    format!(
                        "writes {}",
                        if written.is_empty() {
                            "no outputs".into()
                        } else {
                            written.join(", ")
                        }
                    ),
                );
                if let Some(guess) = guess_output(&input.key, vs) {
                    d = d.with_note(format!(
                        "if it reads `{}`, map it in the program's manifest entry: varyings = \
                            {{ {} = \"{}\" }}",
                        guess.name, input.key, guess.key
                    ));
                }
                diags.push(d);
                false
            }
            Some(o) => {
                read.push(o.key.clone());
                let mut ok = true;
                if o.ty != input.ty {
                    diags.push(
                        Diagnostic::error(
                            crate::diag::Code::InterfaceType,
                            format!(
                                "fragment input `{}` is `{}`, but the vertex output `{}` \
                                that feeds it is `{}`",
                                input.name, input.ty, o.name, o.ty
                            ),
                            input.source.clone(),
                        )
                        .with_related(o.source.clone(), "the vertex output"),
                    );
                    ok = false;
                }
                if o.location != input.location {
                    diags.push(
                        Diagnostic::error(
                            crate::diag::Code::InterfaceLocation,
                            format!(
                                "fragment input `{}` is at location {}, the vertex output \
                                `{}` at {}",
                                input.name, input.location, o.name, o.location
                            ),
                            input.source.clone(),
                        )
                        .with_related(o.source.clone(), "the vertex output"),
                    );
                    ok = false;
                }
                let interp = |q: &[String]| {
                    q.iter()
                        .find(|w| ["flat", "noperspective", "smooth"].contains(&w.as_str()))
                        .cloned()
                        .unwrap_or_else(|| "smooth".into())
                };
                if interp(&o.qualifiers) != interp(&input.qualifiers) {
                    diags.push(
                        Diagnostic::error(
                            crate::diag::Code::InterfaceInterpolation,
                            format!(
                                "fragment input `{}` is `{}`, the vertex output `{}` is `{}`",
                                input.name,
                                interp(&input.qualifiers),
                                o.name,
                                interp(&o.qualifiers)
                            ),
                            input.source.clone(),
                        )
                        .with_related(o.source.clone(), "the vertex output"),
                    );
                    ok = false;
                }
                ok
            }
        };
        rows.push(InterfaceRow {
            input: input.name.clone(),
            ty: input.ty.to_string(),
            location: input.location,
            output: output.map(|o| o.name.clone()),
            output_location: output.map(|o| o.location),
            ok,
        });
    }
    let mut unused = Vec::new();
    for o in &vs.outputs {
        if !read.contains(&o.key) {
            unused.push(o.name.clone());
            diags.push(Diagnostic::warning(
                crate::diag::Code::InterfaceUnused,
                format!(
                    "vertex output `{}` is not read by the fragment shader",
                    o.name
                ),
                o.source.clone(),
            ));
        }
    }
    (rows, unused, diags)
}

/// A vertex output whose member name is a prefix of the input's name
/// (`normalV` and `Data.normal`): the likely intended mapping.
fn guess_output<'a>(
    input_key: &str,
    vs: &'a ShaderReflection,
) -> Option<&'a crate::port::PortedVar> {
    vs.outputs.iter().find(|o| {
        let leaf = o.key.rsplit('.').next().unwrap_or(&o.key);
        input_key != o.key && input_key.starts_with(leaf)
    })
}
