//! Fixed-function built-ins (GLSL 1.20 sections 7.3-7.6), rewritten into
//! explicit declarations: the matrices into a std140 block `FixedFunction`,
//! the material, light model and lights into one block per kind of state
//! (`FrontMaterial`, `LightModel`, `FrontLightModelProduct`, `LightSource`,
//! `FrontLightProduct`), `gl_Vertex`/`gl_Normal`/`gl_MultiTexCoordN` into
//! vertex inputs, `gl_FrontColor` (read as `gl_Color` by the fragment
//! stage) and `gl_TexCoord[i]` into varyings, `ftransform()` into the
//! projection-model-view product.
//!
//! A block holds only the members a program reads (the union of its two
//! stages, so both declare the same layout). The lights are GL's
//! `gl_MaxLights` (8), each of their fields an array of 8 (a scalar field
//! a `float[8]`, stored as std140 gives it: a `vec4` per element).

use std::collections::{BTreeMap, BTreeSet};

use super::scan::{Scanned, Use};
use crate::types::{GlslType, Scalar};
use crate::Stage;

/// GL's `gl_MaxLights`.
pub const MAX_LIGHTS: u32 = 8;

/// The matrices of `FixedFunction`: built-in, member, type.
pub const MATRICES: &[(&str, &str, &str)] = &[
    ("gl_ModelViewMatrix", "modelViewMatrix", "mat4"),
    ("gl_ProjectionMatrix", "projectionMatrix", "mat4"),
    (
        "gl_ModelViewProjectionMatrix",
        "modelViewProjectionMatrix",
        "mat4",
    ),
    ("gl_NormalMatrix", "normalMatrix", "mat3"),
];

/// A built-in struct of state: its block, members and their types, and
/// whether it is an array of `gl_MaxLights`.
pub struct StateBlock {
    pub builtin: &'static str,
    pub block: &'static str,
    pub members: &'static [(&'static str, &'static str)],
    pub per_light: bool,
}

pub const STATE: &[StateBlock] = &[
    StateBlock {
        builtin: "gl_FrontMaterial",
        block: "FrontMaterial",
        members: &[
            ("emission", "vec4"),
            ("ambient", "vec4"),
            ("diffuse", "vec4"),
            ("specular", "vec4"),
            ("shininess", "float"),
        ],
        per_light: false,
    },
    StateBlock {
        builtin: "gl_LightModel",
        block: "LightModel",
        members: &[("ambient", "vec4")],
        per_light: false,
    },
    StateBlock {
        builtin: "gl_FrontLightModelProduct",
        block: "FrontLightModelProduct",
        members: &[("sceneColor", "vec4")],
        per_light: false,
    },
    StateBlock {
        builtin: "gl_LightSource",
        block: "LightSource",
        members: &[
            ("ambient", "vec4"),
            ("diffuse", "vec4"),
            ("specular", "vec4"),
            ("position", "vec4"),
            ("halfVector", "vec4"),
            ("spotDirection", "vec3"),
            ("spotExponent", "float"),
            ("spotCutoff", "float"),
            ("spotCosCutoff", "float"),
            ("constantAttenuation", "float"),
            ("linearAttenuation", "float"),
            ("quadraticAttenuation", "float"),
        ],
        per_light: true,
    },
    StateBlock {
        builtin: "gl_FrontLightProduct",
        block: "FrontLightProduct",
        members: &[
            ("ambient", "vec4"),
            ("diffuse", "vec4"),
            ("specular", "vec4"),
        ],
        per_light: true,
    },
];

/// Vertex attributes: built-in, the input's name in the port, its type.
pub const ATTRIBUTES: &[(&str, &str, &str)] = &[
    ("gl_Vertex", "Vertex", "vec4"),
    ("gl_Normal", "Normal", "vec3"),
    ("gl_Color", "Color", "vec4"),
    ("gl_MultiTexCoord0", "MultiTexCoord0", "vec4"),
    ("gl_MultiTexCoord1", "MultiTexCoord1", "vec4"),
    ("gl_MultiTexCoord2", "MultiTexCoord2", "vec4"),
    ("gl_MultiTexCoord3", "MultiTexCoord3", "vec4"),
    ("gl_MultiTexCoord4", "MultiTexCoord4", "vec4"),
    ("gl_MultiTexCoord5", "MultiTexCoord5", "vec4"),
    ("gl_MultiTexCoord6", "MultiTexCoord6", "vec4"),
    ("gl_MultiTexCoord7", "MultiTexCoord7", "vec4"),
];

/// The largest `gl_TexCoord` index (`gl_MaxTextureCoords` - 1 of a
/// typical GL 2.1 implementation).
pub const MAX_TEXCOORD: u32 = 7;

/// The type of a member as the GLSL 1.20 state declares it.
pub fn glsl_type(t: &str, per_light: bool) -> GlslType {
    let one = match t {
        "float" => GlslType::Scalar {
            scalar: Scalar::Float,
        },
        "vec3" => GlslType::Vector {
            scalar: Scalar::Float,
            size: 3,
        },
        "vec4" => GlslType::Vector {
            scalar: Scalar::Float,
            size: 4,
        },
        "mat3" => GlslType::Matrix {
            scalar: Scalar::Float,
            columns: 3,
            rows: 3,
        },
        _ => GlslType::Matrix {
            scalar: Scalar::Float,
            columns: 4,
            rows: 4,
        },
    };
    if per_light {
        GlslType::Array {
            element: Box::new(one),
            len: Some(MAX_LIGHTS),
        }
    } else {
        one
    }
}

/// The fixed-function state one stage (or a program) reads.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct FixedUse {
    /// Block name to the members read (in the state's order when declared).
    pub blocks: BTreeMap<String, BTreeSet<String>>,
    /// Built-in vertex attributes read (`gl_Vertex`, ...).
    pub attributes: BTreeSet<String>,
    /// Built-in varyings by key (`gl_FrontColor`, `gl_TexCoord[0]`).
    pub varyings: BTreeSet<String>,
}

impl FixedUse {
    pub fn is_empty(&self) -> bool {
        self.blocks.is_empty() && self.attributes.is_empty() && self.varyings.is_empty()
    }

    pub fn union(&self, o: &FixedUse) -> FixedUse {
        let mut u = self.clone();
        for (b, ms) in &o.blocks {
            u.blocks
                .entry(b.clone())
                .or_default()
                .extend(ms.iter().cloned());
        }
        u.attributes.extend(o.attributes.iter().cloned());
        u.varyings.extend(o.varyings.iter().cloned());
        u
    }

    fn member(&mut self, block: &str, member: &str) {
        self.blocks
            .entry(block.to_string())
            .or_default()
            .insert(member.to_string());
    }
}

/// The state block of a built-in struct name.
pub fn state_block(builtin: &str) -> Option<&'static StateBlock> {
    STATE.iter().find(|s| s.builtin == builtin)
}

/// What a scanned stage reads of the fixed-function state.
pub fn used(s: &Scanned, stage: Stage) -> FixedUse {
    let mut u = FixedUse::default();
    for use_ in &s.uses {
        match use_ {
            Use::Var { name, .. } => {
                if let Some((_, member, _)) = MATRICES.iter().find(|(b, _, _)| b == name) {
                    u.member("FixedFunction", member);
                }
                if stage == Stage::Vertex && ATTRIBUTES.iter().any(|(b, _, _)| b == name) {
                    u.attributes.insert(name.clone());
                }
                match (stage, name.as_str()) {
                    (Stage::Vertex, "gl_FrontColor") | (Stage::Fragment, "gl_Color") => {
                        u.varyings.insert("gl_FrontColor".into());
                    }
                    _ => {}
                }
            }
            Use::Member { base, member, .. } => {
                if let Some(sb) = state_block(base).filter(|s| !s.per_light) {
                    if sb.members.iter().any(|(m, _)| m == member) {
                        u.member(sb.block, member);
                    }
                }
            }
            Use::IndexedThenMember { base, member, .. } => {
                if let Some(sb) = state_block(base).filter(|s| s.per_light) {
                    if sb.members.iter().any(|(m, _)| m == member) {
                        u.member(sb.block, member);
                    }
                }
            }
            Use::Indexed {
                name,
                index: Some(i),
                ..
            } if name == "gl_TexCoord" && *i <= MAX_TEXCOORD => {
                u.varyings.insert(format!("gl_TexCoord[{i}]"));
            }
            Use::Call { name, .. } if name == "ftransform" && stage == Stage::Vertex => {
                u.member("FixedFunction", "modelViewProjectionMatrix");
                u.attributes.insert("gl_Vertex".into());
            }
            _ => {}
        }
    }
    u
}

/// The built-in varying a key names: its name in the port and type.
pub fn varying_internal(key: &str) -> String {
    match key {
        "gl_FrontColor" => "FrontColor".into(),
        k => k
            .trim_start_matches("gl_")
            .replace(['[', ']'], "")
            .to_string(),
    }
}

/// The members of a block as declared: the state's order, read ones only.
pub fn declared_members(block: &str, read: &BTreeSet<String>) -> Vec<(&'static str, &'static str)> {
    if block == "FixedFunction" {
        return MATRICES
            .iter()
            .filter(|(_, m, _)| read.contains(*m))
            .map(|(_, m, t)| (*m, *t))
            .collect();
    }
    STATE
        .iter()
        .find(|s| s.block == block)
        .map(|s| {
            s.members
                .iter()
                .filter(|(m, _)| read.contains(*m))
                .copied()
                .collect()
        })
        .unwrap_or_default()
}

/// Whether a block's members are arrays of `gl_MaxLights`.
pub fn per_light(block: &str) -> bool {
    STATE.iter().any(|s| s.block == block && s.per_light)
}

/// The built-in a block is made from (`FixedFunction`: the matrices,
/// located at the first matrix read).
pub fn builtin_of(block: &str) -> &'static str {
    STATE
        .iter()
        .find(|s| s.block == block)
        .map_or("gl_ModelViewMatrix", |s| s.builtin)
}

/// Whether the port rewrites a built-in name in a stage.
pub fn supports(name: &str, stage: Stage) -> bool {
    MATRICES.iter().any(|(b, _, _)| *b == name)
        || state_block(name).is_some()
        || (stage == Stage::Vertex && ATTRIBUTES.iter().any(|(b, _, _)| *b == name))
        || matches!(
            (stage, name),
            (
                Stage::Vertex,
                "gl_FrontColor" | "ftransform" | "gl_TexCoord"
            ) | (Stage::Fragment, "gl_Color" | "gl_TexCoord")
        )
}
