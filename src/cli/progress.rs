//! The progress of a long run on stderr: the command line's, not the
//! library's (a library caller has its own way of showing progress).

/// A progress bar for a run of more than one scene, on stderr, only when
/// stdout is a terminal (a pipe or a file gets no bar).
pub fn progress(what: &str, n: usize) -> Progress {
    use std::io::IsTerminal;
    let kind = if n < 2 {
        Shown::Nothing
    } else if std::io::stdout().is_terminal() {
        let bar = indicatif::ProgressBar::new(n as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}") {
            bar.set_style(style);
        }
        Shown::Bar(bar)
    } else {
        Shown::Lines
    };
    Progress {
        what: what.to_string(),
        total: n,
        done: 0,
        kind,
    }
}

/// The progress of a run of several items: a bar on a terminal, else a
/// plain line on stderr as each item starts (a log or a pipe would see
/// nothing for minutes otherwise); nothing for a single item.
pub struct Progress {
    what: String,
    total: usize,
    done: usize,
    kind: Shown,
}

enum Shown {
    Nothing,
    Bar(indicatif::ProgressBar),
    Lines,
}

impl Progress {
    /// Item `name` starts (the one before it is done).
    pub fn start(&mut self, name: &str) {
        self.done += 1;
        match &self.kind {
            Shown::Nothing => {}
            Shown::Bar(b) => {
                b.set_position(self.done as u64 - 1);
                b.set_message(name.to_string());
            }
            Shown::Lines => eprintln!("{} {}/{}: {name}", self.what, self.done, self.total),
        }
    }

    pub fn finish(self) {
        if let Shown::Bar(b) = self.kind {
            b.finish_and_clear();
        }
    }
}
