//! The DevTools protocol over `--remote-debugging-pipe`: the browser
//! reads NUL-terminated JSON commands on its fd 3 and writes responses and
//! events on its fd 4. A reader thread hands each message over a channel,
//! so that every wait has a time limit.

use std::io::{Read, Write};
use std::os::fd::{AsRawFd, OwnedFd};
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

use super::Error;

/// The page's answer about its adapter (`{vendor, architecture}`, or
/// `{error}`).
pub(super) const ADAPTER_JS: &str = r#"(async () => {
  if (!navigator.gpu) return { error: "navigator.gpu is missing" };
  const a = await navigator.gpu.requestAdapter();
  if (!a) return { error: "requestAdapter() gave none" };
  window.shadercheckDevice = await a.requestDevice();
  return { vendor: a.info.vendor, architecture: a.info.architecture };
})()"#;

/// Compiles `MODULES` (a JSON array of WGSL texts) on the page's device:
/// each module's messages.
pub(super) const COMPILE_JS: &str = r#"(async () => {
  const d = window.shadercheckDevice;
  if (!d) return { error: "the page has no WebGPU device" };
  const results = [];
  for (const code of MODULES) {
    const m = d.createShaderModule({ code });
    const info = await m.getCompilationInfo();
    results.push(info.messages.map(x => ({
      type: x.type, line: x.lineNum, column: x.linePos, message: x.message })));
  }
  return { results };
})()"#;

/// A browser with one page attached.
pub(super) struct Session {
    child: Child,
    to: std::fs::File,
    from: Receiver<Result<Value, String>>,
    next: u64,
    page: String,
    limit: Duration,
    pub(super) product: String,
    // (Removed with the session: the browser's profile folder.)
    _profile: tempfile::TempDir,
}

impl Session {
    pub(super) fn start(exe: &Path, limit: Duration) -> Result<Session, Error> {
        let start = |e: std::io::Error| Error::Start(e.to_string());
        let profile = tempfile::tempdir().map_err(start)?;
        let page = profile.path().join("page.html");
        std::fs::write(&page, "<!doctype html><title>shadercheck</title>\n").map_err(start)?;
        let (ours_read, theirs_write) = std::io::pipe().map_err(start)?;
        let (theirs_read, ours_write) = std::io::pipe().map_err(start)?;
        let (r, w): (OwnedFd, OwnedFd) = (theirs_read.into(), theirs_write.into());
        let (rfd, wfd) = (r.as_raw_fd(), w.as_raw_fd());
        let mut cmd = Command::new(exe);
        cmd.args([
            "--headless=new",
            "--no-sandbox",
            "--enable-unsafe-webgpu",
            "--use-webgpu-adapter=swiftshader",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--remote-debugging-pipe",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .arg("about:blank")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null());
        // SAFETY: between fork and exec the closure only calls `fcntl`,
        // `dup2` and `close`, which are async-signal-safe, on descriptors
        // that stay open in the parent until the child has started. Each
        // end is first copied above 9 (either may sit at 3 or 4 already,
        // where `dup2` onto itself would keep it close-on-exec); the
        // copies at 3 and 4 are not close-on-exec, which is the point.
        unsafe {
            cmd.pre_exec(move || {
                let high = |fd| libc::fcntl(fd, libc::F_DUPFD, 10);
                let (r, w) = (high(rfd), high(wfd));
                if r < 0 || w < 0 || libc::dup2(r, 3) < 0 || libc::dup2(w, 4) < 0 {
                    return Err(std::io::Error::last_os_error());
                }
                libc::close(r);
                libc::close(w);
                Ok(())
            });
        }
        let child = cmd.spawn().map_err(start)?;
        drop((r, w));
        let (tx, from) = mpsc::channel();
        std::thread::spawn(move || read_messages(ours_read, tx));
        let mut s = Session {
            child,
            to: std::fs::File::from(OwnedFd::from(ours_write)),
            from,
            next: 0,
            page: String::new(),
            limit,
            product: String::new(),
            _profile: profile,
        };
        s.open(&page)?;
        Ok(s)
    }

    /// Opens the page and attaches to it.
    pub(super) fn open(&mut self, page: &Path) -> Result<(), Error> {
        let version = self.call("Browser.getVersion", json!({}), None)?;
        self.product = version["product"].as_str().unwrap_or_default().to_string();
        let url = format!("file://{}", page.display());
        let target = self.call("Target.createTarget", json!({ "url": url }), None)?;
        let id = target["targetId"].clone();
        let attached = self.call(
            "Target.attachToTarget",
            json!({ "targetId": id, "flatten": true }),
            None,
        )?;
        self.page = attached["sessionId"]
            .as_str()
            .ok_or_else(|| Error::Protocol(format!("no session: {attached}")))?
            .to_string();
        // The page loaded (its document is the secure file page, not the
        // blank one it replaced).
        let deadline = Instant::now() + self.limit;
        loop {
            let v = self.evaluate("document.readyState + ' ' + location.protocol")?;
            if v.as_str() == Some("complete file:") {
                return Ok(());
            }
            if Instant::now() > deadline {
                return Err(Error::TimedOut(self.limit));
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Evaluates an expression in the page, awaiting its promise: its
    /// value.
    pub(super) fn evaluate(&mut self, expression: &str) -> Result<Value, Error> {
        let page = self.page.clone();
        let r = self.call(
            "Runtime.evaluate",
            json!({ "expression": expression, "awaitPromise": true, "returnByValue": true }),
            Some(&page),
        )?;
        if let Some(e) = r.get("exceptionDetails") {
            return Err(Error::Protocol(format!("the page threw: {e}")));
        }
        Ok(r["result"]["value"].clone())
    }

    /// Sends a command and waits for its response: its `result`.
    fn call(&mut self, method: &str, params: Value, session: Option<&str>) -> Result<Value, Error> {
        self.next += 1;
        let id = self.next;
        let mut msg = json!({ "id": id, "method": method, "params": params });
        if let Some(s) = session {
            msg["sessionId"] = json!(s);
        }
        let mut bytes = serde_json::to_vec(&msg).expect("JSON serialises");
        bytes.push(0);
        self.to.write_all(&bytes).map_err(|e| match e.kind() {
            // A browser that exits at once may be gone before the first
            // command, or after it: the same failure either way.
            std::io::ErrorKind::BrokenPipe => Error::Protocol("the browser closed its pipe".into()),
            _ => Error::Protocol(format!("writing {method}: {e}")),
        })?;
        let deadline = Instant::now() + self.limit;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let v = match self.from.recv_timeout(left) {
                Ok(Ok(v)) => v,
                Ok(Err(e)) => return Err(Error::Protocol(e)),
                Err(RecvTimeoutError::Timeout) => return Err(Error::TimedOut(self.limit)),
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(Error::Protocol("the browser closed its pipe".into()))
                }
            };
            if v["id"].as_u64() != Some(id) {
                continue;
            }
            if let Some(e) = v.get("error") {
                return Err(Error::Protocol(format!("{method}: {e}")));
            }
            return Ok(v["result"].clone());
        }
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        let _ = self.call("Browser.close", json!({}), None);
        let deadline = Instant::now() + Duration::from_secs(5);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Messages, split at NUL, until the pipe closes. A message over 256 MiB
/// ends the session (a browser answering without end).
fn read_messages(mut from: std::io::PipeReader, tx: mpsc::Sender<Result<Value, String>>) {
    const MAX: usize = 256 << 20;
    let mut buf = Vec::new();
    let mut chunk = vec![0u8; 1 << 16];
    loop {
        let n = match from.read(&mut chunk) {
            Ok(0) | Err(_) => return,
            Ok(n) => n,
        };
        buf.extend_from_slice(&chunk[..n]);
        while let Some(end) = buf.iter().position(|b| *b == 0) {
            let msg: Vec<u8> = buf.drain(..=end).collect();
            let parsed = serde_json::from_slice(&msg[..end]).map_err(|e| e.to_string());
            if tx.send(parsed).is_err() {
                return;
            }
        }
        if buf.len() > MAX {
            let _ = tx.send(Err("a message over 256 MiB".into()));
            return;
        }
    }
}
