//! The directives: `#if` and its kin, `#version`, `#extension`,
//! `#define`, `#line` and `#include`.

use super::*;

impl Pp<'_> {
    /// The directive `#` `body` (the tokens after the `#`); `line` is the
    /// whole logical line.
    pub(super) fn directive(
        &mut self,
        fi: u32,
        body: &[Tok],
        line: &[Tok],
        active: bool,
        conds: &mut Vec<Cond>,
        inline: bool,
    ) {
        let mut words = body.iter().filter(|t| !t.is_space());
        let Some(name) = words.next() else {
            return; // the null directive
        };
        let at = line
            .iter()
            .find(|t| !t.is_space())
            .map_or(name.at, |t| t.at);
        let rest: Vec<Tok> = body
            .iter()
            .skip_while(|t| !std::ptr::eq(*t, name))
            .skip(1)
            .cloned()
            .collect();
        let whole = at..line.last().map_or(at + 1, |t| lex::range(t).end);
        if active && !inline {
            match &*name.text {
                "version" => self.version_line(fi, &rest, whole.clone()),
                "extension" => self.extension_line(fi, &rest, whole.clone()),
                _ => {}
            }
        }
        if &*name.text != "version" {
            self.started = true;
        }
        match &*name.text {
            "if" | "ifdef" | "ifndef" if conds.len() >= MAX_CONDITIONALS => {
                let msg = format!("`#if` nested more than {MAX_CONDITIONALS} deep (the limit)");
                self.stop(Code::PreprocessLimit, fi, whole, msg);
            }
            "if" | "ifdef" | "ifndef" => {
                let v = if active {
                    self.condition(fi, &name.text, &rest, whole.clone())
                } else {
                    false
                };
                conds.push(Cond {
                    parent: active,
                    taken: v,
                    active: active && v,
                    in_else: false,
                    file: fi,
                    at,
                });
            }
            "elif" | "else" => {
                let Some(c) = conds.last_mut() else {
                    let msg = format!("`#{}` without `#if`", name.text);
                    return self.error(Code::Preprocess, fi, whole, msg);
                };
                if c.in_else {
                    let msg = format!("`#{}` after `#else`", name.text);
                    return self.error(Code::Preprocess, fi, whole, msg);
                }
                let (parent, taken) = (c.parent, c.taken);
                let v = if &*name.text == "else" {
                    conds.last_mut().expect("checked").in_else = true;
                    true
                } else if parent && !taken {
                    self.condition(fi, "if", &rest, whole)
                } else {
                    false
                };
                let c = conds.last_mut().expect("checked");
                c.active = parent && !taken && v;
                c.taken |= v;
            }
            "endif" => {
                if conds.pop().is_none() {
                    self.error(Code::Preprocess, fi, whole, "`#endif` without `#if`".into());
                }
            }
            _ if !active => {}
            "define" => self.define(fi, &rest, whole),
            "undef" => match rest.iter().find(|t| !t.is_space()) {
                Some(t) if t.kind == Kind::Ident => {
                    self.macros.remove(&*t.text);
                }
                _ => self.error(Code::Preprocess, fi, whole, "`#undef` needs a name".into()),
            },
            "error" => {
                let msg: String = rest.iter().map(|t| &*t.text).collect();
                self.error(
                    Code::PreprocessError,
                    fi,
                    whole,
                    format!("#error {}", msg.trim()),
                );
            }
            "version" | "extension" | "pragma" if !inline => {
                if &*name.text == "version" {
                    if let Some(v) = rest.iter().find(|t| t.kind == Kind::Number) {
                        self.version = v.text.parse().unwrap_or(110);
                    }
                }
                // As written, on one line (the caller writes its breaks).
                for t in line {
                    if t.breaks() > 0 {
                        self.push_raw(" ", t.file, t.at, false);
                    } else {
                        self.emit(t, false);
                    }
                }
            }
            "pragma" => {}
            "version" | "extension" => self.error(
                Code::Preprocess,
                fi,
                whole,
                format!(
                    "`#{}` in an included file: it must stand at the top of the shader",
                    name.text
                ),
            ),
            "line" => self.line(fi, &rest, line, whole),
            "include" => self.include(fi, whole),
            other => self.error(
                Code::Preprocess,
                fi,
                whole,
                format!("unknown preprocessor directive `#{other}`"),
            ),
        }
    }

    pub(super) fn condition(
        &mut self,
        fi: u32,
        kind: &str,
        rest: &[Tok],
        whole: std::ops::Range<usize>,
    ) -> bool {
        let words: Vec<&Tok> = rest.iter().filter(|t| !t.is_space()).collect();
        if kind != "if" {
            return match words.as_slice() {
                [n] if n.kind == Kind::Ident => {
                    self.macros.contains_key(&*n.text) == (kind == "ifdef")
                }
                _ => {
                    let msg = format!("`#{kind}` needs one macro name");
                    self.error(Code::Preprocess, fi, whole, msg);
                    false
                }
            };
        }
        // `defined X` and `defined(X)` before expansion.
        let mut resolved = Vec::new();
        let mut k = 0;
        while k < words.len() {
            let t = words[k];
            if t.kind == Kind::Ident && &*t.text == "defined" {
                let (name, next) = match (words.get(k + 1), words.get(k + 2), words.get(k + 3)) {
                    (Some(o), Some(n), Some(c)) if o.is("(") && c.is(")") => (Some(*n), k + 4),
                    (Some(n), _, _) if n.kind == Kind::Ident => (Some(*n), k + 2),
                    _ => (None, k + 1),
                };
                let Some(name) = name else {
                    self.error(Code::Preprocess, fi, whole, "`defined` needs a name".into());
                    return false;
                };
                let v = if self.macros.contains_key(&*name.text) {
                    "1"
                } else {
                    "0"
                };
                resolved.push(Tok {
                    kind: Kind::Number,
                    text: Rc::from(v),
                    ..t.clone()
                });
                k = next;
            } else {
                resolved.push(t.clone());
                k += 1;
            }
        }
        let expanded = self.expand(resolved);
        match expr::evaluate(&expanded) {
            Ok(v) => v != 0,
            Err(e) => {
                self.error(Code::Preprocess, fi, whole, format!("in `#if`: {e}"));
                false
            }
        }
    }

    /// `#version N [profile]`: first in the shader, a version GLSL has, with
    /// a profile that version takes (GLSL 4.60 section 3.3).
    pub(super) fn version_line(&mut self, fi: u32, rest: &[Tok], whole: std::ops::Range<usize>) {
        if self.started {
            let msg = "`#version` must come first: only comments and blank lines may precede \
                it (GLSL 4.60 section 3.3)";
            return self.error(Code::Preprocess, fi, whole, msg.into());
        }
        let words: Vec<&str> = rest
            .iter()
            .filter(|t| !t.is_space() && t.kind != Kind::Newline)
            .map(|t| &*t.text)
            .collect();
        let (number, profile) = match words.as_slice() {
            [n] => (*n, None),
            [n, p] => (*n, Some(*p)),
            _ => {
                let msg = "`#version` takes a number and an optional profile".to_string();
                return self.error(Code::Preprocess, fi, whole, msg);
            }
        };
        let valid = match (number, profile) {
            ("100", None | Some("es")) => true,
            ("300" | "310" | "320", Some("es")) => true,
            ("110" | "120" | "130" | "140", None) => true,
            ("150" | "330" | "400" | "410" | "420" | "430" | "440" | "450" | "460", p) => {
                matches!(p, None | Some("core" | "compatibility"))
            }
            _ => false,
        };
        if !valid {
            let written = words.join(" ");
            let msg = format!(
                "`#version {written}` is not a version of GLSL: desktop GLSL is 110, 120, \
                 130, 140, then 150, 330, 400-460 with an optional `core` or \
                 `compatibility`; GLSL ES is 100, 300 es, 310 es, 320 es"
            );
            self.error(Code::Preprocess, fi, whole, msg);
        }
    }

    /// `#extension NAME : require` of an extension the translation cannot
    /// honour: naga reads GLSL 4.50, so only what 4.50 itself includes (or
    /// the include directive the preprocessor implements) is there.
    pub(super) fn extension_line(&mut self, fi: u32, rest: &[Tok], whole: std::ops::Range<usize>) {
        let words: Vec<&str> = rest
            .iter()
            .filter(|t| !t.is_space() && t.kind != Kind::Newline)
            .map(|t| &*t.text)
            .collect();
        let [name, ":", behavior] = words.as_slice() else {
            let msg = "`#extension` takes `NAME : behavior`".to_string();
            return self.error(Code::Preprocess, fi, whole, msg);
        };
        let msg = match (*name, *behavior) {
            (_, b) if !matches!(b, "require" | "enable" | "warn" | "disable") => format!(
                "`{b}` is not an extension behavior: `require`, `enable`, `warn` or `disable`"
            ),
            ("all", "require" | "enable") => {
                format!("`#extension all` takes only `warn` or `disable`, not `{behavior}`")
            }
            (n, "require") if !IN_GLSL_450.contains(&n) => format!(
                "`#extension {n} : require`: the translation reads GLSL 4.50, which does not \
                 include `{n}`, so it cannot honour it"
            ),
            _ => return,
        };
        self.error(Code::Preprocess, fi, whole, msg);
    }

    pub(super) fn define(&mut self, fi: u32, rest: &[Tok], whole: std::ops::Range<usize>) {
        let mut it = rest.iter().skip_while(|t| t.is_space()).peekable();
        let Some(name) = it.next().filter(|t| t.kind == Kind::Ident) else {
            return self.error(Code::Preprocess, fi, whole, "`#define` needs a name".into());
        };
        if name.text.starts_with("GL_")
            || matches!(
                &*name.text,
                "defined" | "__LINE__" | "__FILE__" | "__VERSION__"
            )
        {
            let msg = format!("`{}` is reserved and cannot be defined", name.text);
            return self.error(Code::Preprocess, fi, lex::range(name), msg);
        }
        let mut params = None;
        if it.peek().is_some_and(|t| t.is("(")) {
            it.next();
            let mut ps = Vec::new();
            loop {
                match it.find(|t| !t.is_space()) {
                    Some(t) if t.kind == Kind::Ident && ps.iter().any(|p| *p == *t.text) => {
                        let msg = format!(
                            "parameter `{}` of macro `{}` is named twice",
                            t.text, name.text
                        );
                        return self.error(Code::Preprocess, fi, lex::range(t), msg);
                    }
                    Some(t) if t.kind == Kind::Ident => ps.push(t.text.to_string()),
                    Some(t) if t.is(")") && ps.is_empty() => break,
                    _ => {
                        let msg = format!("malformed parameter list of macro `{}`", name.text);
                        return self.error(Code::Preprocess, fi, whole, msg);
                    }
                }
                match it.find(|t| !t.is_space()) {
                    Some(t) if t.is(",") => {}
                    Some(t) if t.is(")") => break,
                    _ => {
                        let msg = format!("malformed parameter list of macro `{}`", name.text);
                        return self.error(Code::Preprocess, fi, whole, msg);
                    }
                }
            }
            params = Some(ps);
        }
        let mut body: Vec<Tok> = Vec::new();
        for t in it {
            if t.is_space() {
                if body.last().is_some_and(|b| b.kind != Kind::Space) {
                    body.push(Tok {
                        kind: Kind::Space,
                        text: Rc::from(" "),
                        ..t.clone()
                    });
                }
            } else {
                body.push(t.clone());
            }
        }
        while body.last().is_some_and(|t| t.kind == Kind::Space) {
            body.pop();
        }
        let text = |b: &[Tok]| b.iter().map(|t| t.text.to_string()).collect::<Vec<_>>();
        if let Some(old) = self.macros.get(&*name.text) {
            if text(&old.body) != text(&body) || old.params != params {
                let r = &self.records[old.id as usize];
                let first = Location::new(&self.files[r.file as usize], r.at..r.at + r.name.len());
                let f = &self.files[fi as usize];
                self.diags.push(
                    Diagnostic::error(
                        Code::Preprocess,
                        format!("macro `{}` is redefined differently", name.text),
                        Location::new(f, lex::range(name)),
                    )
                    .with_related(first, "first defined here"),
                );
                return;
            }
        }
        let id = self.records.len() as u32;
        self.records.push(MacroRecord {
            name: name.text.to_string(),
            file: fi,
            at: name.at,
        });
        self.macros
            .insert(name.text.to_string(), Macro { id, params, body });
    }

    pub(super) fn line(
        &mut self,
        fi: u32,
        rest: &[Tok],
        line: &[Tok],
        whole: std::ops::Range<usize>,
    ) {
        let expanded = self.expand(rest.to_vec());
        let words: Vec<&Tok> = expanded.iter().filter(|t| !t.is_space()).collect();
        let n = match words.first() {
            Some(t) if t.kind == Kind::Number => t.text.parse::<i64>().ok(),
            _ => None,
        };
        let Some(n) = n else {
            let msg = "`#line` needs a line number".to_string();
            return self.error(Code::Preprocess, fi, whole, msg);
        };
        // A line number is a GLSL `int`.
        if !(0..=i64::from(i32::MAX)).contains(&n) {
            let msg = format!("`#line {n}`: a line number is at most {}", i32::MAX);
            return self.error(Code::Preprocess, fi, whole, msg);
        }
        let f = &self.files[fi as usize];
        let end = line.last().map_or(0, |t| lex::range(t).end);
        // The physical line after the directive is reported as `n`.
        let next = f.line_col(end).0 as i64 + 1;
        self.line_delta = n - next;
    }

    pub(super) fn include(&mut self, fi: u32, whole: std::ops::Range<usize>) {
        let f = &self.files[fi as usize];
        let text = f.text[whole.clone()].trim_end();
        let arg = text
            .trim_start_matches('#')
            .trim_start()
            .trim_start_matches("include")
            .trim();
        let (name, local) = match (arg.chars().next(), arg.chars().last()) {
            (Some('"'), Some('"')) if arg.len() >= 2 => (&arg[1..arg.len() - 1], true),
            (Some('<'), Some('>')) => (&arg[1..arg.len() - 1], false),
            _ => {
                let msg = "`#include` needs a \"file\" or <file> name".to_string();
                return self.error(Code::Preprocess, fi, whole, msg);
            }
        };
        if self.depth >= MAX_DEPTH {
            let msg = format!("`#include` nested more than {MAX_DEPTH} deep (an include cycle?)");
            return self.stop(Code::Preprocess, fi, whole, msg);
        }
        let path = match crate::preprocess::locate_include(
            &f.path,
            &self.files[0].path,
            name,
            local,
            self.opts,
        ) {
            Ok(p) => p,
            Err(msg) => return self.error(Code::PreprocessInclude, fi, whole, msg),
        };
        if self.includes >= MAX_INCLUDES {
            let msg = format!("more than {MAX_INCLUDES} files included in all (the limit)");
            return self.stop(Code::PreprocessLimit, fi, whole, msg);
        }
        self.includes += 1;
        let src = match SourceFile::read_shader(&path) {
            Ok(s) => s,
            Err(e) => return self.error(Code::PreprocessInclude, fi, whole, e),
        };
        self.files.push(src);
        let idx = (self.files.len() - 1) as u32;
        let saved = std::mem::replace(&mut self.line_delta, 0);
        self.depth += 1;
        self.file(idx, true);
        self.depth -= 1;
        self.line_delta = saved;
    }

    /// Reports a limit and stops expanding: what follows would only
    /// repeat the error.
    pub(super) fn stop(
        &mut self,
        code: Code,
        file: u32,
        range: std::ops::Range<usize>,
        msg: String,
    ) {
        if !self.stopped {
            self.error(code, file, range, msg);
        }
        self.stopped = true;
    }
}
