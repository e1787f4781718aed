//! `webgpu.html` of a `check` run: each scene drawn live by the browser
//! that opens the page, with the WGSL and bytes the run drew (each
//! result's `draw.js`), beside the GPU and reference images. A page opened
//! from a file may load scripts but not fetch data, so each scene is a
//! script; the drawing is `draw.js` of the tool's own browser oracle.

use std::fmt::Write;

use crate::check::CheckReport;
use crate::gpu::webgpu::{Description, DRAW_JS};

use super::html::{esc, STYLE};

/// `draw.js` of a result: its draw, as a script.
pub fn draw_js(id: &str, d: &Description) -> String {
    let json = serde_json::to_string(d).expect("plain data serialises");
    format!("(window.SCDRAW = window.SCDRAW || {{}})[{id:?}] = {json};\n")
}

/// The page over every result that wrote its `draw.js`.
pub fn webgpu_html(r: &CheckReport) -> String {
    let drawn: Vec<_> = r
        .results
        .iter()
        .filter(|x| x.images.contains_key("webgpu"))
        .collect();
    let mut out = format!(
        "<!doctype html><html><head><meta charset=\"utf-8\">\
         <title>shadercheck: the scenes in this browser's WebGPU</title>\
         <style>{STYLE} canvas {{ image-rendering: pixelated; border: 1px solid #888; }}</style>\
         </head><body><h1>The scenes drawn by this browser's WebGPU</h1>\
         <p>Each canvas is drawn now, by this browser, from the WGSL and the bytes the run \
         gave wgpu (<code>&lt;id&gt;/draw.js</code>); beside it the run's own frames. \
         <a href=\"index.html\">The report</a>.</p><p id=\"status\">drawing…</p>"
    );
    for x in &drawn {
        let id = esc(&x.id);
        let _ = write!(
            out,
            "<section id=\"{id}\"><h2>{} <small>{}</small></h2><div class=\"images\">\
             <figure><canvas id=\"c-{id}\" width=\"{w}\" height=\"{h}\"></canvas>\
             <figcaption>this browser</figcaption></figure>",
            esc(&x.program),
            esc(&x.scene),
            w = x.size[0],
            h = x.size[1],
        );
        for name in ["gpu", "reference"]
            .iter()
            .filter(|n| x.images.contains_key(**n))
        {
            let _ = write!(
                out,
                "<figure><img src=\"{id}/{name}.png\" alt=\"{name}\"><figcaption>{name}\
                 </figcaption></figure>"
            );
        }
        let _ = write!(
            out,
            "</div><pre class=\"diagnostics\" id=\"e-{id}\"></pre></section>\
             <script src=\"{id}/draw.js\"></script>"
        );
    }
    let ids = serde_json::to_string(&drawn.iter().map(|x| &x.id).collect::<Vec<_>>())
        .expect("strings serialise");
    let _ = write!(
        out,
        "<script>{DRAW_JS}</script><script>const SC_IDS = {ids};\n{PAGE_JS}</script></body></html>"
    );
    out
}

/// Draws every scene on the page's device and paints its frame as the
/// report's PNGs are (each channel clamped to 0..1, non-finite magenta).
/// `body[data-done]` says when it is over: `1`, or why nothing was drawn.
const PAGE_JS: &str = r#"
const paint = (canvas, desc, bytes) => {
  const f = new Float32Array(bytes.buffer, bytes.byteOffset, bytes.byteLength / 4);
  const n = desc.channels, img = canvas.getContext("2d").createImageData(desc.width, desc.height);
  for (let i = 0; i < desc.width * desc.height; i++) {
    const px = [0, 1, 2].map((c) => (c < n ? f[i * n + c] : desc.clear[c]));
    const bad = px.some((v) => !Number.isFinite(v));
    for (let c = 0; c < 3; c++) {
      img.data[i * 4 + c] = bad ? [255, 0, 255][c] : Math.round(Math.min(1, Math.max(0, px[c])) * 255);
    }
    img.data[i * 4 + 3] = 255;
  }
  canvas.getContext("2d").putImageData(img, 0, 0);
};
(async () => {
  const status = document.getElementById("status");
  const stop = (why) => { status.textContent = why; document.body.dataset.done = why; };
  if (!navigator.gpu) return stop("this browser has no WebGPU (navigator.gpu is missing)");
  const adapter = await navigator.gpu.requestAdapter();
  if (!adapter) return stop("this browser's WebGPU gave no adapter");
  const device = await adapter.requestDevice();
  let drawn = 0;
  for (const id of SC_IDS) {
    const canvas = document.getElementById("c-" + id);
    try {
      const r = await shadercheckDraw(device, window.SCDRAW[id]);
      if (r.error) throw new Error(r.error);
      paint(canvas, window.SCDRAW[id], r.pixels);
      canvas.dataset.drawn = "1";
      drawn++;
    } catch (e) {
      canvas.dataset.drawn = "error";
      document.getElementById("e-" + id).textContent = "not drawn: " + e.message;
    }
  }
  const info = adapter.info || {};
  status.textContent = `${drawn} of ${SC_IDS.length} scenes drawn by ${info.vendor || "?"} ${info.architecture || ""}`;
  document.body.dataset.done = "1";
})();
"#;
