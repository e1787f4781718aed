//! The integer expressions of `#if` and `#elif` (GLSL 4.60 section 3.3:
//! C's operators without `sizeof`, casts and the comma; GLSL adds `^^`).
//! `defined` has been resolved and macros expanded by the caller; an
//! identifier left over is an error (GLSL does not read it as 0).

use super::lex::{Kind, Tok};

pub fn evaluate(toks: &[Tok]) -> Result<i64, String> {
    let toks: Vec<&Tok> = toks.iter().filter(|t| !t.is_space()).collect();
    if toks.is_empty() {
        return Err("the condition is empty".into());
    }
    let mut p = Parser {
        toks,
        at: 0,
        depth: 0,
    };
    let v = p.ternary()?;
    match p.toks.get(p.at) {
        None => Ok(v),
        Some(t) => Err(format!("unexpected `{}` in the condition", t.text)),
    }
}

struct Parser<'a> {
    toks: Vec<&'a Tok>,
    at: usize,
    /// Nested parentheses, unary operators and `?:` (each recurses).
    depth: usize,
}

/// How deeply a condition may nest (parentheses, unary operators, `?:`):
/// the parser recurses once per level.
pub const MAX_DEPTH: usize = 64;

/// Binary operators by precedence level, loosest first.
const LEVELS: [&[&str]; 10] = [
    &["||"],
    &["^^"],
    &["&&"],
    &["|"],
    &["^"],
    &["&"],
    &["==", "!="],
    &["<", ">", "<=", ">="],
    &["<<", ">>"],
    &["+", "-"],
];

impl Parser<'_> {
    fn peek(&self) -> Option<&str> {
        self.toks
            .get(self.at)
            .filter(|t| t.kind == Kind::Punct)
            .map(|t| &*t.text)
    }

    fn eat(&mut self, s: &str) -> bool {
        if self.peek() == Some(s) {
            self.at += 1;
            true
        } else {
            false
        }
    }

    /// One more level of nesting, within [`MAX_DEPTH`].
    fn enter(&mut self) -> Result<(), String> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(format!(
                "the condition nests more than {MAX_DEPTH} levels deep (the limit)"
            ));
        }
        Ok(())
    }

    fn ternary(&mut self) -> Result<i64, String> {
        self.enter()?;
        let v = self.ternary_inner();
        self.depth -= 1;
        v
    }

    fn ternary_inner(&mut self) -> Result<i64, String> {
        let c = self.binary(0)?;
        if !self.eat("?") {
            return Ok(c);
        }
        let a = self.ternary()?;
        if !self.eat(":") {
            return Err("`?` without `:` in the condition".into());
        }
        let b = self.ternary()?;
        Ok(if c != 0 { a } else { b })
    }

    fn binary(&mut self, level: usize) -> Result<i64, String> {
        if level == LEVELS.len() {
            return self.product();
        }
        let mut a = self.binary(level + 1)?;
        while let Some(op) = self.peek().filter(|p| LEVELS[level].contains(p)) {
            let op = op.to_string();
            self.at += 1;
            let b = self.binary(level + 1)?;
            a = apply(&op, a, b)?;
        }
        Ok(a)
    }

    fn product(&mut self) -> Result<i64, String> {
        let mut a = self.unary()?;
        while let Some(op) = self.peek().filter(|p| ["*", "/", "%"].contains(p)) {
            let op = op.to_string();
            self.at += 1;
            let b = self.unary()?;
            a = apply(&op, a, b)?;
        }
        Ok(a)
    }

    fn unary(&mut self) -> Result<i64, String> {
        for (op, f) in [
            ("-", (|v: i64| v.wrapping_neg()) as fn(i64) -> i64),
            ("+", |v| v),
            ("~", |v| !v),
            ("!", |v| i64::from(v == 0)),
        ] {
            if self.eat(op) {
                self.enter()?;
                let v = self.unary();
                self.depth -= 1;
                return Ok(f(v?));
            }
        }
        self.primary()
    }

    fn primary(&mut self) -> Result<i64, String> {
        let Some(t) = self.toks.get(self.at) else {
            return Err("the condition ends too early".into());
        };
        self.at += 1;
        match t.kind {
            Kind::Number => number(&t.text),
            Kind::Punct if t.is("(") => {
                let v = self.ternary()?;
                if self.eat(")") {
                    Ok(v)
                } else {
                    Err("`(` without `)` in the condition".into())
                }
            }
            Kind::Ident => Err(format!(
                "`{}` is not a macro: GLSL does not read an undefined name in `#if` as 0",
                t.text
            )),
            _ => Err(format!("unexpected `{}` in the condition", t.text)),
        }
    }
}

fn apply(op: &str, a: i64, b: i64) -> Result<i64, String> {
    let bool = |c: bool| i64::from(c);
    Ok(match op {
        "||" => bool(a != 0 || b != 0),
        "^^" => bool((a != 0) != (b != 0)),
        "&&" => bool(a != 0 && b != 0),
        "|" => a | b,
        "^" => a ^ b,
        "&" => a & b,
        "==" => bool(a == b),
        "!=" => bool(a != b),
        "<" => bool(a < b),
        ">" => bool(a > b),
        "<=" => bool(a <= b),
        ">=" => bool(a >= b),
        "<<" => a.wrapping_shl(b as u32),
        ">>" => a.wrapping_shr(b as u32),
        "+" => a.wrapping_add(b),
        "-" => a.wrapping_sub(b),
        "*" => a.wrapping_mul(b),
        "/" | "%" if b == 0 => return Err("division by zero in the condition".into()),
        "/" => a.wrapping_div(b),
        _ => a.wrapping_rem(b),
    })
}

fn number(s: &str) -> Result<i64, String> {
    let t = s.trim_end_matches(['u', 'U']);
    let parsed = if let Some(h) = t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
        i64::from_str_radix(h, 16)
    } else if t.len() > 1 && t.starts_with('0') {
        i64::from_str_radix(&t[1..], 8)
    } else {
        t.parse()
    };
    parsed.map_err(|_| format!("`{s}` is not an integer"))
}

#[cfg(test)]
mod tests {
    use super::super::lex::lex;
    use super::*;

    fn eval(s: &str) -> Result<i64, String> {
        evaluate(&lex(s, 0))
    }

    #[test]
    fn c_precedence() {
        assert_eq!(eval("1 + 2 * 3"), Ok(7));
        assert_eq!(eval("(1 + 2) * 3 == 9 && !0"), Ok(1));
        assert_eq!(eval("0x10 >> 2 | 1"), Ok(5));
        assert_eq!(eval("1 ^^ 1"), Ok(0));
        assert_eq!(eval("0 ? 1 : 2"), Ok(2));
        assert_eq!(eval("-3 % 2"), Ok(-1));
    }

    #[test]
    fn errors_name_the_problem() {
        assert!(eval("FOO").unwrap_err().contains("`FOO` is not a macro"));
        assert!(eval("1 / 0").unwrap_err().contains("division by zero"));
        assert!(eval("(1").is_err());
        assert!(eval("").is_err());
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_stack_overflow() {
        let nest = |n: usize| format!("{}1{}", "(".repeat(n), ")".repeat(n));
        assert_eq!(eval(&nest(MAX_DEPTH - 1)), Ok(1));
        for deep in [nest(9000), "- ".repeat(9000) + "1", "1?".repeat(9000) + "1"] {
            assert!(eval(&deep).unwrap_err().contains("the limit"));
        }
    }
}
