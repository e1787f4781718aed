//! The GL driver's info logs, line by line: Mesa writes
//! `STRING:LINE(COLUMN): error: message` for the compiler
//! (`0:32(35): error: size mismatch for matrix multiplication`) and
//! `error: message` or `warning: message` for the linker. Every line is
//! kept: a line in no known form is a note of its own.

use serde::{Deserialize, Serialize};

/// How serious a log line is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Level {
    Error,
    Warning,
    Note,
}

/// One line of a log, with where it points when it says.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct LogLine {
    /// The source string ([`super::Composed::files`]) and line.
    pub string: Option<usize>,
    pub line: Option<usize>,
    pub column: Option<usize>,
    pub level: Level,
    pub message: String,
}

/// `0:32(35)` or `0:32`: string, line, column.
fn location(s: &str) -> Option<(usize, usize, Option<usize>)> {
    let (string, rest) = s.split_once(':')?;
    let string = string.trim().parse().ok()?;
    let (line, column) = match rest.split_once('(') {
        Some((l, c)) => (l.parse().ok()?, c.strip_suffix(')')?.parse().ok()),
        None => (rest.parse().ok()?, None),
    };
    Some((string, line, column))
}

fn level_of(word: &str) -> Option<Level> {
    match word.trim().to_ascii_lowercase().as_str() {
        "error" => Some(Level::Error),
        "warning" => Some(Level::Warning),
        _ => None,
    }
}

/// Every non-empty line of `log`.
pub fn parse_log(log: &str) -> Vec<LogLine> {
    log.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(|l| {
            let mut parts = l.splitn(3, ": ");
            let first = parts.next().unwrap_or_default();
            if let Some((string, line, column)) = location(first) {
                let second = parts.next().unwrap_or_default();
                if let Some(level) = level_of(second) {
                    return LogLine {
                        string: Some(string),
                        line: Some(line),
                        column,
                        level,
                        message: parts.next().unwrap_or_default().to_string(),
                    };
                }
            }
            match l.split_once(": ") {
                Some((word, rest)) if level_of(word).is_some() => LogLine {
                    string: None,
                    line: None,
                    column: None,
                    level: level_of(word).unwrap_or(Level::Note),
                    message: rest.to_string(),
                },
                _ => LogLine {
                    string: None,
                    line: None,
                    column: None,
                    level: Level::Note,
                    message: l.to_string(),
                },
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mesa_s_lines_are_read_with_their_place_and_nothing_is_dropped() {
        let log = "0:32(35): error: size mismatch for matrix multiplication\n\
                   1:4(1): warning: unused\n\
                   warning: fragment shader varying lightDirV not written by vertex shader\n\
                   \n\
                   something else\n";
        let l = parse_log(log);
        assert_eq!(l.len(), 4);
        assert_eq!(
            (l[0].string, l[0].line, l[0].column),
            (Some(0), Some(32), Some(35))
        );
        assert_eq!(l[0].level, Level::Error);
        assert_eq!(l[0].message, "size mismatch for matrix multiplication");
        assert_eq!((l[1].string, l[1].level), (Some(1), Level::Warning));
        assert_eq!((l[2].string, l[2].level), (None, Level::Warning));
        assert_eq!(
            (l[3].level, l[3].message.as_str()),
            (Level::Note, "something else")
        );
    }
}
