//! glslangValidator (Khronos' reference compiler) as an independent oracle
//! for std140 offsets and block sizes.
//!
//! Run in Vulkan-relaxed mode (`-V -R --amb --aml`): legacy shaders compile
//! without bindings or locations, and loose uniforms are gathered into
//! `gl_DefaultUniformBlock` with std140 offsets, like the port's gathered
//! block. `-l -q --reflect-all-block-variables` links the two stages and
//! prints every block member, active or not.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use super::ProgramLayout;
use crate::diag::{Diagnostic, Location};

pub const PROGRAM: &str = "glslangValidator";

/// A block as glslang reflects it.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct GlslangBlock {
    /// `GL_UNIFORM_BLOCK_DATA_SIZE`: the end of the last member, not rounded.
    pub size: u32,
    /// Top-level member name to offset.
    pub members: BTreeMap<String, u32>,
}

/// Block name to reflection. `gl_DefaultUniformBlock` holds the loose uniforms.
pub type GlslangReflection = BTreeMap<String, GlslangBlock>;

pub const DEFAULT_BLOCK: &str = "gl_DefaultUniformBlock";

pub fn available() -> bool {
    Command::new(PROGRAM)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Links and reflects a program. The error is glslang's own message.
/// glslang writes `vert.spv` and `frag.spv` into its working directory,
/// so it runs in a temporary one that is removed afterwards.
pub fn reflect(vertex: &Path, fragment: &Path) -> Result<GlslangReflection, String> {
    reflect_files(&[vertex, fragment])
}

/// glslang's reflection of the stages given (one shader alone, or a
/// program's two), linked as one program.
pub fn reflect_files(files: &[&Path]) -> Result<GlslangReflection, String> {
    let abs = |p: &Path| std::fs::canonicalize(p).map_err(|e| format!("{}: {e}", p.display()));
    let absolute: Vec<std::path::PathBuf> =
        files.iter().map(|f| abs(f)).collect::<Result<_, _>>()?;
    let scratch =
        tempfile::tempdir().map_err(|e| format!("cannot make a temporary directory: {e}"))?;
    let out = Command::new(PROGRAM)
        .current_dir(scratch.path())
        .args([
            "-V",
            "-R",
            "--amb",
            "--aml",
            "-l",
            "-q",
            "--reflect-all-block-variables",
        ])
        .args(&absolute)
        .output()
        .map_err(|e| format!("cannot run {PROGRAM}: {e}"))?;
    // glslang names the files as it was given them: name them as the user did.
    let mut text = String::from_utf8_lossy(&out.stdout).into_owned();
    for (a, given) in absolute.iter().zip(files) {
        text = text.replace(&a.display().to_string(), &given.display().to_string());
    }
    if !out.status.success() {
        let first = text
            .lines()
            .find(|l| l.contains("ERROR"))
            .unwrap_or("compilation failed");
        return Err(first.trim().to_string());
    }
    Ok(parse(&text))
}

/// Parses the `Uniform reflection` and `Uniform block reflection` sections.
pub fn parse(text: &str) -> GlslangReflection {
    let mut section = "";
    let mut members: Vec<(String, u32, u32)> = Vec::new(); // (name, offset, block index)
    let mut blocks: Vec<(String, u32)> = Vec::new(); // (name, size)
    for line in text.lines() {
        if line.ends_with("reflection:") {
            section = line.trim_end_matches(':');
            continue;
        }
        let Some((name, fields)) = line.split_once(": ") else {
            continue;
        };
        let field = |key: &str| -> Option<i64> {
            fields
                .split(", ")
                .find_map(|f| f.strip_prefix(key).and_then(|v| v.trim().parse().ok()))
        };
        match section {
            "Uniform reflection" => {
                if let (Some(off), Some(idx)) = (field("offset "), field("index ")) {
                    if off >= 0 {
                        members.push((name.to_string(), off as u32, idx as u32));
                    }
                }
            }
            "Uniform block reflection" => {
                let size = field("size ").unwrap_or(0) as u32;
                blocks.push((name.to_string(), size));
            }
            _ => {}
        }
    }
    let mut out = GlslangReflection::new();
    for (i, (name, size)) in blocks.iter().enumerate() {
        let mut b = GlslangBlock {
            size: *size,
            ..Default::default()
        };
        for (m, off, idx) in &members {
            if *idx as usize != i {
                continue;
            }
            let local = m.strip_prefix(&format!("{name}.")).unwrap_or(m);
            let top = local.split(['.', '[']).next().unwrap_or(local).to_string();
            let e = b.members.entry(top).or_insert(*off);
            *e = (*e).min(*off);
        }
        out.insert(name.clone(), b);
    }
    out
}

/// Compares a program's tables with glslang's reflection: any difference in
/// a member offset or a block size is an error (one of us is wrong).
pub fn compare_with_glslang(p: &mut ProgramLayout, g: &GlslangReflection) {
    p.glslang = true;
    for b in &mut p.blocks {
        // A stage's gathered block is glslang's default block of that
        // stage alone, filed under the gathered block's name.
        let name = match (b.id.gathered, g.contains_key(&b.id.name)) {
            (true, false) => DEFAULT_BLOCK,
            _ => b.id.name.as_str(),
        };
        let Some(gb) = g.get(name) else {
            p.diagnostics.push(Diagnostic::error(
                crate::diag::Code::LayoutGlslang,
                format!("glslang does not reflect block `{}`", b.id.name),
                Location::file(p.vertex.clone()),
            ));
            continue;
        };
        b.glslang_size = Some(gb.size);
        if gb.size != b.std140_size {
            p.diagnostics.push(Diagnostic::error(
                crate::diag::Code::LayoutGlslang,
                format!(
                    "block `{}`: std140 size {} here, {} by glslang",
                    b.id.name, b.std140_size, gb.size
                ),
                Location::file(b.declared.join(", ")),
            ));
        }
        for m in &mut b.members {
            m.glslang = gb.members.get(&m.name).copied();
            if m.glslang != Some(m.std140.offset) {
                m.agrees = false;
                p.diagnostics.push(Diagnostic::error(
                    crate::diag::Code::LayoutGlslang,
                    format!(
                        "`{}.{}`: std140 offset {} here, {} by glslang",
                        b.id.name,
                        m.name,
                        m.std140.offset,
                        m.glslang.map_or("none".into(), |o| o.to_string())
                    ),
                    Location::file(b.declared.join(", ")),
                ));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_members_nested_members_and_blocks() {
        let text = concat!(
            "a.vert\n",
            "Uniform reflection:\n",
            "B.s.a: offset 0, type 1406, size 1, index 0, binding -1, stages 16\n",
            "B.b: offset 16, type 1406, size 1, index 0, binding -1, stages 16\n",
            "B.arr[0].a: offset 48, type 1406, size 1, index 0, binding -1, stages \
                           0, topLevelArrayStride 16\n",
            "diffuse: offset 0, type 8b51, size 1, index 1, binding -1, stages 16\n",
            "\n",
            "Uniform block reflection:\n",
            "B: offset -1, type ffffffff, size 84, index 0, binding 0, stages 16, \
                           numMembers 7\n",
            "gl_DefaultUniformBlock: offset -1, type ffffffff, size 12, index 1, \
                           binding 0, stages 16, numMembers 1\n",
        );
        let r = parse(text);
        let b = &r["B"];
        assert_eq!(b.size, 84);
        assert_eq!(b.members["s"], 0);
        assert_eq!(b.members["b"], 16);
        assert_eq!(b.members["arr"], 48);
        assert_eq!(r[DEFAULT_BLOCK].members["diffuse"], 0);
    }
}
