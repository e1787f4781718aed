//! The library's module graph: which top-level module imports which
//! (`crate::m` anywhere in a module's files, comments left out). It has
//! no cycles, so the modules read as the data flow, bottom to top; its
//! depth is printed and is at most ten layers.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The most layers the graph may have, a module above everything it
/// imports: the flow from the shared vocabulary (model, source, types) up
/// to the report in ten steps.
const MAX_LAYERS: usize = 10;

fn modules() -> Vec<String> {
    let lib = std::fs::read_to_string("src/lib.rs").unwrap();
    lib.lines()
        .filter_map(|l| {
            let l = l.trim().strip_prefix("pub ").unwrap_or(l.trim());
            let name = l.strip_prefix("mod ")?.strip_suffix(';')?;
            Some(name.to_string())
        })
        .collect()
}

fn sources(dir: &Path, out: &mut String) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            let text = std::fs::read_to_string(&p).unwrap();
            for line in text.lines().filter(|l| !l.trim_start().starts_with("//")) {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
}

fn text_of(m: &str) -> String {
    let mut text = String::new();
    let dir = Path::new("src").join(m);
    if dir.is_dir() {
        sources(&dir, &mut text);
    } else {
        text = std::fs::read_to_string(format!("src/{m}.rs")).unwrap();
    }
    text
}

/// Whether `text` names module `m` through `crate::`: `crate::m::`,
/// `crate::m;` or inside `crate::{..}`.
fn imports(text: &str, m: &str) -> bool {
    let word = |s: &str| {
        s.strip_prefix(m)
            .is_some_and(|r| !r.starts_with(|c: char| c.is_alphanumeric() || c == '_'))
    };
    text.match_indices("crate::").any(|(i, _)| {
        let rest = &text[i + "crate::".len()..];
        match rest.strip_prefix('{') {
            Some(group) => group
                .split('}')
                .next()
                .unwrap()
                .split(|c: char| c == ',' || c.is_whitespace())
                .any(word),
            None => word(rest),
        }
    })
}

fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let mods = modules();
    mods.iter()
        .map(|m| {
            let text = text_of(m);
            let deps = mods
                .iter()
                .filter(|o| *o != m && imports(&text, o))
                .cloned()
                .collect();
            (m.clone(), deps)
        })
        .collect()
}

/// The layer of each module (1: imports none), or the first cycle found.
fn layers(g: &BTreeMap<String, BTreeSet<String>>) -> Result<BTreeMap<String, usize>, Vec<String>> {
    fn visit(
        m: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeMap<String, usize>,
    ) -> Result<usize, Vec<String>> {
        if let Some(l) = done.get(m) {
            return Ok(*l);
        }
        if let Some(at) = path.iter().position(|p| p == m) {
            let mut cycle = path[at..].to_vec();
            cycle.push(m.to_string());
            return Err(cycle);
        }
        path.push(m.to_string());
        let mut layer = 1;
        for d in &g[m] {
            layer = layer.max(1 + visit(d, g, path, done)?);
        }
        path.pop();
        done.insert(m.to_string(), layer);
        Ok(layer)
    }
    let mut done = BTreeMap::new();
    for m in g.keys() {
        visit(m, g, &mut Vec::new(), &mut done)?;
    }
    Ok(done)
}

#[test]
fn the_module_graph_has_no_cycle_and_at_most_ten_layers() {
    let g = graph();
    assert!(g.len() > 20, "modules read from src/lib.rs: {:?}", g.keys());
    assert!(g["check"].contains("render") && g["translate"].contains("port"));
    let layers = layers(&g).unwrap_or_else(|c| panic!("a module cycle: {}", c.join(" -> ")));
    let depth = layers.values().max().copied().unwrap_or(0);
    for l in 1..=depth {
        let at: Vec<&str> = layers
            .iter()
            .filter(|(_, v)| **v == l)
            .map(|(k, _)| k.as_str())
            .collect();
        println!("layer {l}: {}", at.join(" "));
    }
    assert!(
        depth <= MAX_LAYERS,
        "{depth} layers, more than {MAX_LAYERS}"
    );
}

#[test]
fn a_cycle_is_found() {
    let g: BTreeMap<String, BTreeSet<String>> = [("a", "b"), ("b", "c"), ("c", "a")]
        .into_iter()
        .map(|(k, v)| (k.to_string(), BTreeSet::from([v.to_string()])))
        .collect();
    assert_eq!(layers(&g).unwrap_err(), ["a", "b", "c", "a"]);
    assert!(imports("use crate::{diag, port::Ported};", "port"));
    assert!(!imports("use crate::portable::X;", "port"));
}

/// The most lines a library file may have, its inline test module left
/// out: past it, a file holds more than one idea.
const MAX_LINES: usize = 800;

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// A file's lines before its inline `mod tests { ... }`; 0 for a file of
/// tests.
fn code_lines(path: &Path, text: &str) -> usize {
    let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    if name == "tests" || name.ends_with("_tests") {
        return 0;
    }
    let lines: Vec<&str> = text.lines().collect();
    lines
        .windows(2)
        .position(|w| w[0].trim() == "#[cfg(test)]" && w[1].trim() == "mod tests {")
        .unwrap_or(lines.len())
}

#[test]
fn no_library_file_is_over_800_lines() {
    let mut files = Vec::new();
    rust_files(Path::new("src"), &mut files);
    assert!(files.len() > 100, "{} files under src", files.len());
    let long: Vec<String> = files
        .iter()
        .map(|p| (p, code_lines(p, &std::fs::read_to_string(p).unwrap())))
        .filter(|(_, n)| *n > MAX_LINES)
        .map(|(p, n)| format!("{}: {n}", p.display()))
        .collect();
    assert!(long.is_empty(), "over {MAX_LINES} lines: {long:?}");
    let inline = "fn a() {}\n#[cfg(test)]\nmod tests {\n    fn b() {}\n}\n";
    assert_eq!(code_lines(Path::new("a.rs"), inline), 1);
    assert_eq!(code_lines(Path::new("x/tests.rs"), inline), 0);
}
