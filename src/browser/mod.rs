//! A browser's WebGPU as a second WGSL compiler: headless Chromium with
//! SwiftShader, driven over the DevTools protocol on a pipe
//! (`--remote-debugging-pipe`), one browser for a whole run. Each module
//! is compiled by Tint (Dawn's WGSL compiler, not naga) through
//! `createShaderModule` and `getCompilationInfo`, which enforce rules naga
//! does not check, the uniformity analysis first among them.
//!
//! The browser is started off the network (no background networking,
//! component updates or sync), with a fresh profile folder that goes with
//! it, and every exchange is under a time limit: a browser that hangs or
//! dies is an [`Error`], never a hang of the caller.

mod pipe;
#[cfg(feature = "gpu")]
mod render;
mod validate;

use std::path::{Path, PathBuf};
use std::time::Duration;

use serde::Serialize;

pub use validate::diagnostics;

/// How long starting the browser and one compilation batch may take.
pub const TIME_LIMIT: Duration = Duration::from_secs(60);

/// What stops the browser from judging.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Error {
    /// No browser executable was found.
    NotFound,
    /// The browser could not be started, or its pipe failed.
    Start(String),
    /// The browser exposes no WebGPU adapter.
    NoAdapter(String),
    /// The browser did not answer within the time limit.
    TimedOut(Duration),
    /// The browser closed its end, or answered what the protocol does not
    /// say.
    Protocol(String),
    /// WebGPU refused a draw (a validation, memory or internal error).
    Device(String),
    /// A draw the browser side does not make.
    Unsupported(String),
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Error::NotFound => write!(
                f,
                "no chromium found (set SHADERCHECK_CHROMIUM, or install Debian's `chromium`)"
            ),
            Error::Start(e) => write!(f, "chromium did not start: {e}"),
            Error::NoAdapter(e) => write!(f, "chromium has no WebGPU adapter: {e}"),
            Error::TimedOut(d) => write!(f, "chromium did not answer within {} s", d.as_secs()),
            Error::Protocol(e) => write!(f, "chromium's DevTools pipe: {e}"),
            Error::Device(e) => write!(f, "the browser's WebGPU refused the draw: {e}"),
            Error::Unsupported(what) => write!(f, "the browser does not draw {what}"),
        }
    }
}

impl std::error::Error for Error {}

/// The kind of a compilation message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    Error,
    Warning,
    Info,
}

/// One of Tint's messages about a module: its kind, its 1-based line and
/// column in the WGSL, and its text.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Message {
    pub kind: Kind,
    pub line: u32,
    pub column: u32,
    pub message: String,
}

/// The WebGPU adapter the browser compiled with.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize)]
pub struct Adapter {
    pub vendor: String,
    pub architecture: String,
    /// The browser's product and version (`Chrome/120.0...`).
    pub browser: String,
}

/// A running headless browser with a page that has WebGPU.
pub struct Browser {
    session: pipe::Session,
    adapter: Adapter,
}

/// The browser to run: `SHADERCHECK_CHROMIUM`, else `chromium` or
/// `chromium-browser` on `PATH`.
pub fn locate() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("SHADERCHECK_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|d| ["chromium", "chromium-browser"].map(|n| d.join(n)))
        .find(|p| p.is_file())
}

impl Browser {
    /// Starts `exe` headless and opens a page with a WebGPU device.
    pub fn start(exe: &Path, limit: Duration) -> Result<Browser, Error> {
        let mut session = pipe::Session::start(exe, limit)?;
        let answer = session.evaluate(pipe::ADAPTER_JS)?;
        let field = |k: &str| answer[k].as_str().unwrap_or_default().to_string();
        if let Some(e) = answer["error"].as_str() {
            return Err(Error::NoAdapter(e.to_string()));
        }
        #[cfg(feature = "gpu")]
        session.evaluate(&format!("{}\ntrue", crate::gpu::webgpu::DRAW_JS))?;
        let adapter = Adapter {
            vendor: field("vendor"),
            architecture: field("architecture"),
            browser: session.product.clone(),
        };
        Ok(Browser { session, adapter })
    }

    /// The adapter the browser compiles with.
    pub fn adapter(&self) -> &Adapter {
        &self.adapter
    }

    /// Opens a page (a file the tool wrote, such as a report's
    /// `webgpu.html`) in place of the tool's own, to drive it with
    /// [`Browser::evaluate`]. Compiling and drawing need the tool's page
    /// back: start another browser for those.
    pub fn open(&mut self, page: &Path) -> Result<(), Error> {
        self.session.open(page)
    }

    /// The value of a JavaScript expression in the open page, its promise
    /// awaited.
    pub fn evaluate(&mut self, expression: &str) -> Result<serde_json::Value, Error> {
        self.session.evaluate(expression)
    }

    /// Compiles each WGSL module: Tint's messages for each, in order.
    pub fn compile(&mut self, modules: &[&str]) -> Result<Vec<Vec<Message>>, Error> {
        let code = serde_json::to_string(modules).expect("strings serialise");
        let answer = self
            .session
            .evaluate(&pipe::COMPILE_JS.replace("MODULES", &code))?;
        if let Some(e) = answer["error"].as_str() {
            return Err(Error::NoAdapter(e.to_string()));
        }
        let results = answer["results"]
            .as_array()
            .filter(|r| r.len() == modules.len())
            .ok_or_else(|| Error::Protocol(format!("unexpected compile result: {answer}")))?;
        Ok(results.iter().map(messages).collect())
    }
}

fn messages(v: &serde_json::Value) -> Vec<Message> {
    v.as_array()
        .into_iter()
        .flatten()
        .map(|m| Message {
            kind: match m["type"].as_str() {
                Some("error") => Kind::Error,
                Some("warning") => Kind::Warning,
                _ => Kind::Info,
            },
            line: m["line"].as_u64().unwrap_or(0) as u32,
            column: m["column"].as_u64().unwrap_or(0) as u32,
            message: m["message"].as_str().unwrap_or_default().to_string(),
        })
        .collect()
}
