//! The GL side in a child process: this binary started with the hidden
//! command [`WORKER_COMMAND`], reading one request path a line on stdin and
//! answering `done` on stdout once the result is written. A driver that
//! crashes, hangs or aborts on a shader takes only the worker down: the
//! draw it was on gets the error, and the next draw starts a new worker.
//! One worker serves a whole run, so EGL and the context are set up once.
//!
//! A request is a [`GlDraw`] as JSON; the result is a [`GlFrame`] as JSON
//! with its pixels in a raw file beside it (f32 RGBA, row 0 the top row),
//! each written to a temporary name and renamed, so a half-written result
//! is never read.

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::Duration;

use super::context::{Context, GlProfile};
use super::draw::{self, Messages};
use super::{GlDraw, GlError, GlFrame};

/// The hidden command that runs a worker.
pub const WORKER_COMMAND: &str = "__gl-worker";

/// The parent's side: a worker process, started on the first draw.
pub struct Worker {
    exe: PathBuf,
    dir: tempfile::TempDir,
    limit: Duration,
    running: Option<Running>,
    next: u64,
}

struct Running {
    child: Child,
    stdin: ChildStdin,
    lines: Receiver<String>,
}

impl Worker {
    /// A worker that runs `exe` (this binary) and allows each draw
    /// `limit`.
    pub fn new(exe: PathBuf, limit: Duration) -> Result<Worker, GlError> {
        let dir =
            tempfile::tempdir().map_err(|e| GlError::Io(format!("a temporary folder: {e}")))?;
        Ok(Worker {
            exe,
            dir,
            limit,
            running: None,
            next: 0,
        })
    }

    fn start(&mut self) -> Result<&mut Running, GlError> {
        if self.running.is_none() {
            let mut child = Command::new(&self.exe)
                .arg(WORKER_COMMAND)
                .stdin(Stdio::piped())
                .stdout(Stdio::piped())
                .stderr(Stdio::null())
                .spawn()
                .map_err(|e| GlError::Io(format!("cannot start {}: {e}", self.exe.display())))?;
            let stdin = child
                .stdin
                .take()
                .ok_or_else(|| GlError::Io("no stdin".into()))?;
            let stdout = child
                .stdout
                .take()
                .ok_or_else(|| GlError::Io("no stdout".into()))?;
            let (tx, lines) = std::sync::mpsc::channel();
            std::thread::spawn(move || {
                for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                    if tx.send(line).is_err() {
                        break;
                    }
                }
            });
            self.running = Some(Running {
                child,
                stdin,
                lines,
            });
        }
        Ok(self.running.as_mut().expect("started above"))
    }

    /// Ends the worker (after a failure: the next draw starts another).
    fn stop(&mut self) -> Option<String> {
        let mut r = self.running.take()?;
        let _ = r.child.kill();
        r.child.wait().ok().map(|s| s.to_string())
    }

    /// Draws `d` in the worker.
    pub fn draw(&mut self, d: &GlDraw) -> Result<GlFrame, GlError> {
        self.next += 1;
        let request = self.dir.path().join(format!("request-{}.json", self.next));
        let json = serde_json::to_vec(d).map_err(|e| GlError::Io(e.to_string()))?;
        std::fs::write(&request, json)
            .map_err(|e| GlError::Io(format!("{}: {e}", request.display())))?;
        let limit = self.limit;
        let r = self.start()?;
        writeln!(r.stdin, "{}", request.display())
            .and_then(|()| r.stdin.flush())
            .map_err(|e| GlError::Io(format!("the worker's stdin: {e}")))?;
        let answer = r.lines.recv_timeout(limit);
        let _ = std::fs::remove_file(&request);
        match answer {
            Ok(line) if line == "done" => read_result(&request),
            Ok(line) => {
                self.stop();
                Err(GlError::Crashed(format!("the worker answered `{line}`")))
            }
            Err(RecvTimeoutError::Timeout) => {
                self.stop();
                Err(GlError::Crashed(format!(
                    "the draw ran past its {}-second limit (a hang in the driver?)",
                    limit.as_secs()
                )))
            }
            Err(RecvTimeoutError::Disconnected) => {
                let status = self.stop().unwrap_or_else(|| "no status".into());
                Err(GlError::Crashed(format!("the worker ended ({status})")))
            }
        }
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        if let Some(mut r) = self.running.take() {
            // Closing stdin ends the worker's loop; kill it if it lingers.
            drop(r.stdin);
            let _ = r.child.kill();
            let _ = r.child.wait();
        }
    }
}

/// The result files of a request.
fn result_paths(request: &Path) -> (PathBuf, PathBuf) {
    (
        request.with_extension("result.json"),
        request.with_extension("pixels"),
    )
}

fn read_result(request: &Path) -> Result<GlFrame, GlError> {
    let (json, pixels) = result_paths(request);
    let io = |p: &Path, e: std::io::Error| GlError::Io(format!("{}: {e}", p.display()));
    let text = std::fs::read(&json).map_err(|e| io(&json, e))?;
    let _ = std::fs::remove_file(&json);
    let mut r: Result<GlFrame, GlError> =
        serde_json::from_slice(&text).map_err(|e| GlError::Io(format!("the result: {e}")))?;
    if let Ok(frame) = &mut r {
        if let Ok(bytes) = std::fs::read(&pixels) {
            frame.pixels = bytes
                .chunks_exact(16)
                .map(|p| {
                    std::array::from_fn(|c| {
                        f32::from_le_bytes(p[4 * c..4 * c + 4].try_into().unwrap())
                    })
                })
                .collect();
        }
    }
    let _ = std::fs::remove_file(&pixels);
    r
}

/// Writes `bytes` to a temporary name beside `path`, then renames it.
fn publish(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension("partial");
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(tmp, path)
}

/// A profile's context with its debug messages, or why it could not be
/// made (kept, so every later draw of that profile says the same).
type Ready = Result<(Context, Messages), GlError>;

/// The worker's loop (the hidden command): a context per profile, made
/// on first use and kept; each request drawn and its result published.
/// Returns the exit status.
pub fn worker_main() -> i32 {
    let mut contexts: Vec<(GlProfile, Ready)> = Vec::new();
    let stdin = std::io::stdin();
    let mut stdout = std::io::stdout();
    for line in stdin.lock().lines().map_while(Result::ok) {
        let request = PathBuf::from(line.trim());
        let result = std::fs::read(&request)
            .map_err(|e| GlError::Io(format!("{}: {e}", request.display())))
            .and_then(|b| {
                serde_json::from_slice::<GlDraw>(&b).map_err(|e| GlError::Io(e.to_string()))
            })
            .and_then(|d| {
                let profile = d.profile.unwrap_or(GlProfile::Core);
                if !contexts.iter().any(|(p, _)| *p == profile) {
                    let made = Context::new(profile).map(|mut c| {
                        let m = draw::listen(&mut c);
                        (c, m)
                    });
                    contexts.push((profile, made));
                }
                let (_, ctx) = contexts
                    .iter()
                    .find(|(p, _)| *p == profile)
                    .expect("made above");
                match ctx {
                    Ok((c, m)) => c.make_current().and_then(|()| draw::draw(c, m, &d)),
                    Err(e) => Err(e.clone()),
                }
            });
        let (json, pixels) = result_paths(&request);
        let bytes: Vec<u8> = match &result {
            Ok(f) => f
                .pixels
                .iter()
                .flatten()
                .flat_map(|x| x.to_le_bytes())
                .collect(),
            Err(_) => Vec::new(),
        };
        let meta = result.map(|f| GlFrame {
            pixels: Vec::new(),
            ..f
        });
        let written = publish(&pixels, &bytes).and_then(|()| {
            let text = serde_json::to_vec(&meta).map_err(std::io::Error::other)?;
            publish(&json, &text)
        });
        if written.is_err()
            || writeln!(stdout, "done")
                .and_then(|()| stdout.flush())
                .is_err()
        {
            return 1;
        }
    }
    0
}
