//! Which scenes a run checks, and the name of each result.

use std::path::{Path, PathBuf};

use crate::diag::{Diagnostic, Location};
use crate::scene::Scene;

/// The scene files of the targets: scene files as given, a folder as
/// every scene file in it, a program name as every scene of `scenes_dir`
/// that names it; none: every scene of `scenes_dir`.
pub fn scene_files(targets: &[PathBuf], scenes_dir: &Path) -> Result<Vec<PathBuf>, Diagnostic> {
    let all = || scenes_in(scenes_dir);
    if targets.is_empty() {
        return all();
    }
    let mut out = Vec::new();
    for path in targets {
        if path.is_dir() {
            let found = scenes_in(path)?;
            if found.is_empty() {
                return Err(Diagnostic::error(
                    crate::diag::Code::InputMissing,
                    "no scene file (`.toml`) in this folder",
                    Location::file(path.display().to_string()),
                ));
            }
            out.extend(found);
            continue;
        }
        // A target that is not UTF-8 can only be a file, never a name.
        let t = match path.to_str() {
            Some(t) if !(path.extension().is_some_and(|x| x == "toml") || path.is_file()) => t,
            _ => {
                if !path.is_file() {
                    return Err(Diagnostic::error(
                        crate::diag::Code::InputMissing,
                        "no such scene file",
                        Location::file(path.display().to_string()),
                    ));
                }
                out.push(path.to_path_buf());
                continue;
            }
        };
        let mut found = Vec::new();
        for s in all()? {
            if Scene::load(&s).is_ok_and(|sc| sc.program.get_ref() == t) {
                found.push(s);
            }
        }
        if found.is_empty() {
            return Err(Diagnostic::error(
                crate::diag::Code::InputProgram,
                format!(
                    "no scene of `{}` names a program `{t}`",
                    scenes_dir.display()
                ),
                Location::file(t.to_string()),
            ));
        }
        out.extend(found);
    }
    Ok(out)
}

/// The `.toml` files of a folder, sorted (not its subfolders').
fn scenes_in(dir: &Path) -> Result<Vec<PathBuf>, Diagnostic> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| {
            Diagnostic::error(
                crate::diag::Code::InputIo,
                format!("cannot read: {e}"),
                Location::file(dir.display().to_string()),
            )
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml") && p.is_file())
        .collect();
    v.sort();
    Ok(v)
}

/// The ids of the results of these scenes, one each and all different:
/// each path relative to the folder they all lie in, without `.toml`,
/// with every character but letters, digits, `.`, `_` and `-` made `_`
/// (`/` too) and no leading `.` (so an id is one plain file name: never
/// `..`, never a URL); a repeated id gets `-2`, `-3`, ... in order.
pub fn result_ids(scenes: &[PathBuf]) -> Vec<String> {
    let absolute: Vec<PathBuf> = scenes
        .iter()
        .map(|p| std::path::absolute(p).unwrap_or_else(|_| p.clone()))
        .collect();
    let dirs = absolute.iter().map(|p| p.parent().unwrap_or(Path::new("")));
    let root = dirs
        .reduce(|a, b| {
            let mut r = a;
            while !b.starts_with(r) {
                r = r.parent().unwrap_or(Path::new(""));
            }
            r
        })
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let mut seen: Vec<String> = Vec::new();
    absolute
        .iter()
        .map(|p| {
            let rel = p.strip_prefix(&root).unwrap_or(p);
            let rel = rel.to_string_lossy();
            let rel = rel.strip_suffix(".toml").unwrap_or(&rel);
            let mut id: String = rel
                .chars()
                .map(|c| match c {
                    'a'..='z' | 'A'..='Z' | '0'..='9' | '.' | '_' | '-' => c,
                    _ => '_',
                })
                .collect();
            if id.is_empty() || id.starts_with('.') {
                id.insert(0, '_');
            }
            let base = id.clone();
            let mut n = 1;
            while seen.contains(&id) {
                n += 1;
                id = format!("{base}-{n}");
            }
            seen.push(id.clone());
            id
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_is_every_scene_file_in_it_and_an_empty_one_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        for name in ["b.toml", "a.toml", "notes.txt"] {
            std::fs::write(dir.path().join(name), "").unwrap();
        }
        std::fs::create_dir(dir.path().join("sub.toml")).unwrap();
        let got = scene_files(&[dir.path().to_path_buf()], Path::new("unused")).unwrap();
        let want = ["a.toml", "b.toml"].map(|n| dir.path().join(n));
        assert_eq!(got, want);

        let empty = dir.path().join("sub.toml");
        let e = scene_files(std::slice::from_ref(&empty), Path::new("unused")).unwrap_err();
        assert_eq!(e.code, crate::diag::Code::InputMissing);
        assert_eq!(e.location.file, empty.display().to_string());
    }
}
