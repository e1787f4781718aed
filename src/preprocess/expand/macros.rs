//! Macro expansion: built-in macros, object- and function-like macros
//! rescanned within the expansion limits, and token pasting.

use super::*;

impl Pp<'_> {
    pub(super) fn builtin(&self, t: &Tok) -> Option<String> {
        match &*t.text {
            "__LINE__" => {
                let f = &self.files[t.file as usize];
                Some((f.line_col(t.at).0 as i64 + self.line_delta).to_string())
            }
            "__FILE__" => Some("0".into()),
            "__VERSION__" => Some(self.version.to_string()),
            _ => None,
        }
    }

    /// Expands every macro in `input` (rescanning each result).
    pub(super) fn expand(&mut self, input: Vec<Tok>) -> Vec<Tok> {
        if self.stopped {
            return input;
        }
        if self.call_depth >= MAX_CALL_DEPTH {
            if let Some(t) = input.iter().find(|t| !t.is_space()) {
                let msg = format!(
                    "macro calls nested more than {MAX_CALL_DEPTH} deep in arguments (the limit)"
                );
                self.stop(Code::PreprocessLimit, t.file, lex::range(t), msg);
            }
            return input;
        }
        self.call_depth += 1;
        let out = self.expand_tokens(input);
        self.call_depth -= 1;
        out
    }

    /// Counts `n` more tokens of expansion at the call `t`; false (and the
    /// expansion stopped) past [`MAX_EXPANDED`].
    pub(super) fn grow(&mut self, n: usize, t: &Tok) -> bool {
        self.expanded += n;
        if self.expanded > MAX_EXPANDED {
            let msg = format!(
                "macro expansion produces more than {MAX_EXPANDED} tokens (the limit), here \
                in the expansion of `{}`",
                t.text
            );
            self.stop(Code::PreprocessLimit, t.file, lex::range(t), msg);
        }
        !self.stopped
    }

    pub(super) fn expand_tokens(&mut self, input: Vec<Tok>) -> Vec<Tok> {
        let mut out = Vec::with_capacity(input.len());
        let mut rest: VecDeque<Tok> = input.into();
        // Line breaks a call spanned, written after the line it ends on.
        let mut breaks: Vec<Tok> = Vec::new();
        while let Some(t) = rest.pop_front() {
            if t.kind == Kind::Newline && !breaks.is_empty() {
                out.push(t);
                out.append(&mut breaks);
                continue;
            }
            if t.kind != Kind::Ident {
                out.push(t);
                continue;
            }
            if let Some(v) = self.builtin(&t) {
                out.push(Tok {
                    kind: Kind::Number,
                    text: Rc::from(v),
                    generated: true,
                    ..t
                });
                continue;
            }
            let Some(m) = self.macros.get(&*t.text) else {
                out.push(t);
                continue;
            };
            if t.hide.contains(&m.id) {
                out.push(t);
                continue;
            }
            let (id, params, body) = (m.id, m.params.clone(), m.body.clone());
            let hide: Rc<[u32]> = {
                let mut h = vec![id];
                h.extend(t.hide.iter().copied());
                Rc::from(h)
            };
            let relocated = |b: &Tok| Tok {
                file: t.file,
                at: t.at,
                generated: true,
                hide: hide.clone(),
                ..b.clone()
            };
            let Some(params) = params else {
                if !self.grow(body.len(), &t) {
                    out.push(t);
                    out.extend(rest);
                    break;
                }
                for b in body.iter().rev() {
                    rest.push_front(relocated(b));
                }
                continue;
            };
            let open = rest
                .iter()
                .position(|r| !(r.is_space() || r.kind == Kind::Newline));
            if !open.is_some_and(|k| rest[k].is("(")) {
                out.push(t);
                continue;
            }
            let Some((args, end)) = arguments(&rest, open.unwrap_or(0) + 1) else {
                let msg = format!("the call of macro `{}` has no closing `)`", t.text);
                self.error(Code::Preprocess, t.file, lex::range(&t), msg);
                out.push(t);
                continue;
            };
            let consumed: Vec<Tok> = rest.drain(..=end).collect();
            let given = if params.is_empty() && args.len() == 1 && args[0].is_empty() {
                0
            } else {
                args.len()
            };
            if given != params.len() {
                let msg = format!(
                    "macro `{}` takes {} argument(s), but {} are given",
                    t.text,
                    params.len(),
                    given
                );
                self.error(Code::Preprocess, t.file, lex::range(&t), msg);
                out.push(t);
                continue;
            }
            let expanded: Vec<Vec<Tok>> = args.iter().map(|a| self.expand(a.clone())).collect();
            let mut result: Vec<Tok> = Vec::new();
            for (k, b) in body.iter().enumerate() {
                let pasted = |d: isize| {
                    let mut j = k as isize + d;
                    while j >= 0 && (j as usize) < body.len() && body[j as usize].is_space() {
                        j += d;
                    }
                    j >= 0 && (j as usize) < body.len() && body[j as usize].is("##")
                };
                match params
                    .iter()
                    .position(|p| b.kind == Kind::Ident && **p == *b.text)
                {
                    Some(p) if pasted(-1) || pasted(1) => result.extend(args[p].iter().cloned()),
                    Some(p) => result.extend(expanded[p].iter().cloned()),
                    None => result.push(relocated(b)),
                }
            }
            if !self.grow(result.len(), &t) {
                out.push(t);
                out.extend(rest);
                break;
            }
            let result = self.paste(result, &t);
            let spanned: usize = consumed.iter().map(Tok::breaks).sum();
            for _ in 0..spanned {
                breaks.push(Tok {
                    kind: Kind::Newline,
                    text: Rc::from("\n"),
                    generated: true,
                    hide: none(),
                    ..t.clone()
                });
            }
            for r in result.into_iter().rev() {
                let mut h: Vec<u32> = hide.to_vec();
                h.extend(r.hide.iter().copied());
                rest.push_front(Tok {
                    hide: Rc::from(h),
                    ..r
                });
            }
        }
        out.append(&mut breaks);
        out
    }

    /// Joins the operands of every `##`.
    pub(super) fn paste(&mut self, toks: Vec<Tok>, call: &Tok) -> Vec<Tok> {
        if !toks.iter().any(|t| t.is("##")) {
            return toks;
        }
        let mut out: Vec<Tok> = Vec::new();
        let mut it = toks.into_iter().peekable();
        while let Some(t) = it.next() {
            if !t.is("##") {
                out.push(t);
                continue;
            }
            while out.last().is_some_and(Tok::is_space) {
                out.pop();
            }
            let next = loop {
                match it.next() {
                    Some(n) if n.is_space() => continue,
                    n => break n,
                }
            };
            let (Some(a), Some(b)) = (out.pop(), next) else {
                let msg = "`##` needs an operand on each side".to_string();
                self.error(Code::Preprocess, call.file, lex::range(call), msg);
                continue;
            };
            let joined = format!("{}{}", a.text, b.text);
            let lexed = lex::lex(&joined, a.file);
            if lexed.len() != 1 {
                let msg = format!("`##` does not make one token of `{}`", joined);
                self.error(Code::Preprocess, call.file, lex::range(call), msg);
            }
            out.push(Tok {
                kind: lexed.first().map_or(Kind::Punct, |l| l.kind),
                text: Rc::from(joined),
                generated: true,
                file: call.file,
                at: call.at,
                ..a
            });
        }
        out
    }
}

/// The arguments of a call whose `(` is before `from`: split at the
/// top-level commas, line breaks and comments made spaces; and the index
/// of the closing `)`.
fn arguments(rest: &VecDeque<Tok>, from: usize) -> Option<(Vec<Vec<Tok>>, usize)> {
    let mut args = vec![Vec::new()];
    let mut depth = 0usize;
    for (k, t) in rest.iter().enumerate().skip(from) {
        if t.is("(") {
            depth += 1;
        } else if t.is(")") {
            if depth == 0 {
                for a in &mut args {
                    while a.first().is_some_and(|t: &Tok| t.kind == Kind::Space) {
                        a.remove(0);
                    }
                    while a.last().is_some_and(|t: &Tok| t.kind == Kind::Space) {
                        a.pop();
                    }
                }
                return Some((args, k));
            }
            depth -= 1;
        } else if t.is(",") && depth == 0 {
            args.push(Vec::new());
            continue;
        }
        let t = if t.breaks() > 0 || t.is_space() {
            Tok {
                kind: Kind::Space,
                text: Rc::from(" "),
                ..t.clone()
            }
        } else {
            t.clone()
        };
        args.last_mut().expect("one argument at least").push(t);
    }
    None
}
