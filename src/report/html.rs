//! The browsable report of a `check` run: one static page (`index.html`, no
//! server, no network, a little plain script) over the images and per-pixel
//! tables each result wrote into its folder, all referenced by relative
//! paths so that the folder can be zipped or published as it is.

use std::fmt::Write;

use crate::check::{CheckReport, CheckResult, Verdict};
use crate::compare::{PixelTable, TABLE_STRIDE};

pub(super) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn base64(bytes: &[u8]) -> String {
    use base64::Engine;
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// `pixels.js` of a result: its per-pixel table, as a script (a page opened
/// from a file may load scripts, but not fetch data).
pub fn pixels_js(id: &str, width: u32, height: u32, t: &PixelTable) -> String {
    let index: Vec<u8> = t.index.iter().flat_map(|i| i.to_le_bytes()).collect();
    let values: Vec<u8> = t.values.iter().flat_map(|v| v.to_le_bytes()).collect();
    format!(
        "(window.SC = window.SC || {{}})[{id:?}] = \
            {{ w: {width}, h: {height}, stride: {TABLE_STRIDE}, index: \"{}\", values: \"{}\", \
                cls: \"{}\" }};\n",
        base64(&index),
        base64(&values),
        base64(&t.class)
    )
}

fn verdict(v: Verdict) -> &'static str {
    match v {
        Verdict::Pass => "pass",
        Verdict::Fail => "fail",
        Verdict::Expected => "expected",
        Verdict::Unchecked => "unchecked",
    }
}

fn summary_table(out: &mut String, results: &[&CheckResult]) {
    out.push_str("<table id=\"summary\" class=\"sortable\"><thead><tr>");
    for (i, h) in [
        "program",
        "scene",
        "verdict",
        "compared",
        "mismatched",
        "edge",
        "ambiguous",
        "unstable",
        "coverage",
        "max error",
        "error/bound",
        "gpu ms",
        "reference ms",
        "effects",
        "OpenGL mismatched",
        "OpenGL vs port",
        "OpenGL ms",
    ]
    .iter()
    .enumerate()
    {
        let _ = write!(out, "<th data-col=\"{i}\">{h}</th>");
    }
    out.push_str("</tr></thead><tbody>");
    for r in results {
        let p = &r.pixels;
        let id = esc(&r.id);
        let _ = write!(
            out,
            "<tr class=\"result {v}\" data-id=\"{id}\"><td>{}</td><td>\
             <a href=\"#r-{id}\">{}</a></td><td class=\"verdict\">{v}</td>\
             <td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.3e}</td>\
             <td>{:.3}</td><td>{:.2}</td><td>{:.2}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td>{}</td></tr>",
            esc(&r.program),
            esc(&r.scene),
            p.compared,
            p.mismatched,
            p.edge,
            p.ambiguous,
            p.unstable,
            p.coverage,
            r.error.max_abs,
            r.error.max_ratio,
            r.timings_ms.gpu,
            r.timings_ms.reference,
            esc(&r.effects.join(" ")),
            gl_cell(r, |g| g.pixels.as_ref().map(|p| p.mismatched.to_string())),
            gl_cell(r, |g| g
                .versus_port
                .as_ref()
                .map(|d| format!("{:.2e}", d.max_abs))),
            gl_cell(r, |g| g.drew.then(|| format!("{:.2}", r.timings_ms.gl))),
            v = verdict(r.verdict),
        );
    }
    out.push_str("</tbody></table>");
}

/// A summary cell of OpenGL's side: `-` where it did not run or has no
/// such number.
fn gl_cell(r: &CheckResult, f: impl Fn(&crate::check::GlSide) -> Option<String>) -> String {
    r.gl.as_ref().and_then(f).unwrap_or_else(|| "-".into())
}

fn fmt4(v: &[f64; 4]) -> String {
    format!("({:.6}, {:.6}, {:.6}, {:.6})", v[0], v[1], v[2], v[3])
}

fn result_section(out: &mut String, r: &CheckResult) {
    let id = esc(&r.id);
    let _ = write!(
        out,
        "<section class=\"result {v}\" id=\"r-{id}\" data-id=\"{id}\"><h2>\
         <span class=\"verdict\">{v}</span> {} <small>{}</small></h2>\
         <p>{}. {}x{} px, {} triangles; effects: {}</p>",
        esc(&r.program),
        esc(&r.scene),
        esc(&r.title),
        r.size[0],
        r.size[1],
        r.triangles,
        esc(&r.effects.join(" ")),
        v = verdict(r.verdict),
    );
    if !r.images.is_empty() {
        out.push_str("<div class=\"images\">");
        let shown = ["gpu", "gl", "browser", "reference", "heatmap", "mask"];
        for name in shown.iter().filter(|n| r.images.contains_key(**n)) {
            let _ = write!(
                out,
                "<figure><div class=\"frame\"><img class=\"px\" data-kind=\"{name}\" \
                    src=\"{id}/{name}.png\" alt=\"{name}\"><div \
                        class=\"mark\"></div></div><figcaption>{name}</figcaption></figure>"
            );
        }
        out.push_str(
            "</div><pre class=\"pixel\">click a pixel of an image to see its values</pre>",
        );
        if r.images.contains_key("pixels") {
            let _ = write!(out, "<script src=\"{id}/pixels.js\"></script>");
        }
    }
    let judge = if r.oracles == [crate::check::Oracle::Gl] {
        "gl"
    } else {
        crate::check::Oracle::cpu_words(&r.oracles).trim_start_matches("the ")
    };
    worst_table(out, &id, "worst pixels", ["gpu", judge], &r.worst);
    if let Some(g) = &r.gl {
        gl_section(out, &id, g);
    }
    if let Some(b) = &r.browser_frame {
        browser_section(out, &id, b, judge);
    }
    layout_tables(out, r);
    if !r.diagnostics.is_empty() {
        let _ = write!(
            out,
            "<h3>diagnostics</h3><pre class=\"diagnostics\">{}</pre>",
            esc(&super::render_diagnostics(&r.diagnostics))
        );
    }
    out.push_str("</section>");
}

/// The browser's side: its adapter and how its frame compares.
fn browser_section(out: &mut String, id: &str, b: &crate::check::BrowserSide, judge: &str) {
    let p = &b.pixels;
    let d = &b.versus_port;
    let _ = write!(
        out,
        "<h3>The browser's WebGPU</h3><p>{} drew the WGSL in {:.1} ms; against the {judge} \
         (device profile {}): {} mismatched of {} compared (edge {}, ambiguous {}, unstable \
         {}); against the port: {} of {} covered pixels differ, by at most {:.3e} (mean \
         {:.3e}).</p>",
        esc(&b.adapter),
        b.ms,
        esc(&b.profile),
        p.mismatched,
        p.compared,
        p.edge,
        p.ambiguous,
        p.unstable,
        d.differing,
        d.covered,
        d.max_abs,
        d.mean_abs
    );
    worst_table(
        out,
        id,
        "the browser's worst pixels",
        ["browser", judge],
        &b.worst,
    );
}

/// OpenGL's side: its context, how its frame compares, its logs.
fn gl_section(out: &mut String, id: &str, g: &crate::check::GlSide) {
    let _ = write!(
        out,
        "<h3>OpenGL</h3><p>{} ({}), {} profile; {}",
        esc(&g.version),
        esc(&g.renderer),
        g.profile.map_or("-", |p| match p {
            crate::gl::GlProfile::Core => "core",
            crate::gl::GlProfile::Compatibility => "compatibility",
        }),
        if g.drew {
            "drew the original program"
        } else {
            "drew nothing"
        }
    );
    if let Some(p) = &g.pixels {
        let _ = write!(
            out,
            "; against the reference: {} mismatched of {} compared (edge {}, ambiguous {}, \
             unstable {})",
            p.mismatched, p.compared, p.edge, p.ambiguous, p.unstable
        );
    }
    if let Some(d) = &g.versus_port {
        let _ = write!(
            out,
            "; against the port: {} of {} covered pixels differ, by at most {:.3e} (mean \
             {:.3e})",
            d.differing, d.covered, d.max_abs, d.mean_abs
        );
    }
    if g.written < 4 {
        let _ = write!(
            out,
            "; the original writes {} channels of its colour, the others are the port's",
            g.written
        );
    }
    out.push_str(".</p>");
    worst_table(
        out,
        id,
        "OpenGL's worst pixels",
        ["gl", "reference"],
        &g.worst,
    );
    for (name, log) in [
        ("vertex", &g.logs.vertex),
        ("fragment", &g.logs.fragment),
        ("link", &g.logs.link),
    ] {
        if !log.trim().is_empty() {
            let _ = write!(
                out,
                "<h4>OpenGL's {name} log</h4><pre class=\"diagnostics\">{}</pre>",
                esc(log)
            );
        }
    }
}

/// A table of listed pixels: `judged` names the frame whose values they
/// are, `against` what judged them.
fn worst_table(
    out: &mut String,
    id: &str,
    title: &str,
    [judged, against]: [&str; 2],
    worst: &[crate::compare::WorstPixel],
) {
    if !worst.is_empty() {
        let _ = write!(
            out,
            "<h3>{title}</h3><table \
            class=\"worst\"><thead><tr><th>pixel</th><th>class</th><th>{judged}</th>\
                <th>{against}</th><th>difference</th><th>bound</th><th>error/bound</th>\
                <th>n.l</th><th>n.h</th><th>spot</th></tr></thead><tbody>",
        );
        for w in worst {
            let f = |v: &Option<[f64; 4]>| v.as_ref().map_or("-".to_string(), fmt4);
            let t = w.terms.unwrap_or_default();
            let _ = write!(
                out,
                "<tr><td><a href=\"#r-{id}\" class=\"goto\" data-x=\"{}\" data-y=\"{}\">({}, \
                    {})</a></td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
                    <td>{:.3e}</td><td>{:.6}</td><td>{:.6}</td><td>{:.6}</td></tr>",
                w.x,
                w.y,
                w.x,
                w.y,
                w.class,
                fmt4(&w.gpu.map(f64::from)),
                f(&w.reference),
                f(&w.diff),
                f(&w.bound),
                w.ratio,
                t.n_dot_l,
                t.n_dot_h,
                t.spot_dot
            );
        }
        out.push_str("</tbody></table>");
    }
}

/// The uniform blocks' layouts and the stage interface.
fn layout_tables(out: &mut String, r: &CheckResult) {
    if let Some(l) = &r.layout {
        out.push_str("<h3>uniform layout</h3>");
        for b in &l.blocks {
            let _ = write!(
                out,
                "<table class=\"layout\"><caption>{} (binding {}, std140 {} bytes, WGSL {} \
                    bytes; {})</caption><thead><tr><th>member</th><th>type</th><th>line</th>\
                    <th>std140</th><th>naga</th><th>WGSL</th><th>agrees</th></tr></thead><tbody>",
                esc(&b.id.name),
                b.id.binding,
                b.std140_size,
                b.wgsl_size.map_or("-".into(), |s| s.to_string()),
                esc(&b.declared.join(", "))
            );
            for m in &b.members {
                let _ = write!(
                    out,
                    "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
                        <td>{}</td></tr>",
                    esc(&m.name),
                    esc(&m.ty),
                    m.line,
                    m.std140.offset,
                    m.naga.map_or("-".into(), |n| n.offset.to_string()),
                    m.wgsl.map_or("-".into(), |n| n.offset.to_string()),
                    if m.agrees { "yes" } else { "NO" }
                );
            }
            out.push_str("</tbody></table>");
        }
        if !l.interface.is_empty() {
            out.push_str(
                "<table class=\"layout\"><caption>stage interface (fragment input &lt;- vertex \
                 output)</caption><thead><tr><th>input</th><th>type</th><th>location</th>\
                 <th>written by</th><th>at</th><th>ok</th></tr></thead><tbody>",
            );
            for row in &l.interface {
                let _ = write!(
                    out,
                    "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                    esc(&row.input),
                    esc(&row.ty),
                    row.location,
                    esc(row.output.as_deref().unwrap_or("nothing")),
                    row.output_location.map_or("-".into(), |l| l.to_string()),
                    if row.ok { "yes" } else { "NO" }
                );
            }
            out.push_str("</tbody></table>");
        }
    }
}

pub(super) const STYLE: &str = r#"
body { font: 14px/1.4 system-ui, sans-serif; margin: 1.5em; background: #fafafa; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1em; }
th, td { border: 1px solid #ccc; padding: 2px 6px; text-align: right;
  font-variant-numeric: tabular-nums; }
td:first-child, td:nth-child(2), td:last-child { text-align: left; }
th { background: #eee; cursor: pointer; }
tr.fail td, section.fail h2 .verdict { color: #b00; font-weight: bold; }
tr.expected td.verdict, section.expected h2 .verdict { color: #a60; }
section { border-top: 2px solid #ddd; margin-top: 1.5em; }
.images { display: flex; flex-wrap: wrap; gap: 8px; }
figure { margin: 0; }
.frame { position: relative; line-height: 0; }
img.px { image-rendering: pixelated; cursor: crosshair; border: 1px solid #999; }
.mark { position: absolute; display: none; border: 1px solid #f0f; pointer-events: none;
  box-sizing: border-box; }
pre.pixel { background: #fff; border: 1px solid #ccc; padding: 6px; min-height: 3em; }
caption { text-align: left; font-weight: bold; }
.legend span { display: inline-block; padding: 0 6px; margin-right: 4px; color: #fff; }
"#;

const SCRIPT: &str = r#"
const CLASSES = ["background", "pass", "edge", "ambiguous", "unstable", "mismatch", "coverage"];
let zoom = 2;
function decode(d) {
  if (d.decoded) return d.decoded;
  const bytes = s => Uint8Array.from(atob(s), c => c.charCodeAt(0));
  const index = new Uint32Array(bytes(d.index).buffer);
  const values = new Float32Array(bytes(d.values).buffer);
  const cls = bytes(d.cls);
  const at = new Map();
  index.forEach((p, i) => at.set(p, i));
  d.decoded = { at, values, cls };
  return d.decoded;
}
const f = v => Number.isNaN(v) ? "-" : v.toFixed(6);
const v4 = (a, o) => "(" + [0, 1, 2, 3].map(k => f(a[o + k])).join(", ") + ")";
function show(section, x, y) {
  const id = section.dataset.id;
  const pre = section.querySelector("pre.pixel");
  section.querySelectorAll(".frame").forEach(fr => {
    const img = fr.querySelector("img"), m = fr.querySelector(".mark");
    const s = img.clientWidth / img.naturalWidth;
    if (!img.naturalWidth || x >= img.naturalWidth) return;
    Object.assign(m.style, { display: "block", left: (x * s) + "px", top: (y * s) + "px",
      width: Math.max(s, 3) + "px", height: Math.max(s, 3) + "px" });
  });
  const d = window.SC && window.SC[id];
  if (!d) { pre.textContent = `pixel (${x}, ${y}): no per-pixel table for this result`; return; }
  const t = decode(d), i = t.at.get(y * d.w + x);
  if (i === undefined) { pre.textContent = `pixel (${x}, ${y}): background in both images`;
    return; }
  const o = i * d.stride, a = t.values;
  pre.textContent = `pixel (${x}, ${y}): ${CLASSES[t.cls[i]]}\n` +
    `gpu       ${v4(a, o)}\n` +
    (Number.isNaN(a[o + 15]) ? "" : `gl        ${v4(a, o + 15)}\n`) +
    `reference ${v4(a, o + 4)}\nbound     ${v4(a, o + 8)}\n` +
    `n.l ${f(a[o + 12])}   n.h ${f(a[o + 13])}   spot ${f(a[o + 14])}`;
}
function sizeImages() {
  document.querySelectorAll("img.px").forEach(img => {
    if (img.naturalWidth) img.style.width = (img.naturalWidth * zoom) + "px"; });
}
function sortBy(table, col) {
  const body = table.tBodies[0], rows = Array.from(body.rows);
  const dir = table.dataset.col == col && table.dataset.dir == "asc" ? "desc" : "asc";
  table.dataset.col = col; table.dataset.dir = dir;
  const key = r => { const t = r.cells[col].textContent; const n = parseFloat(t);
    return Number.isNaN(n) ? t : n; };
  rows.sort((a, b) => { const x = key(a), y = key(b); const c = x < y ? -1 : x > y ? 1 : 0;
    return dir == "asc" ? c : -c; });
  rows.forEach(r => body.appendChild(r));
}
function pixelOf(img, ev) {
  const r = img.getBoundingClientRect(), s = img.clientWidth / img.naturalWidth;
  return [Math.floor((ev.clientX - r.left) / s), Math.floor((ev.clientY - r.top) / s)];
}
window.addEventListener("load", () => {
  sizeImages();
  document.querySelectorAll("img.px").forEach(img => {
    img.dataset.natural = img.naturalWidth + "x" + img.naturalHeight;
    img.addEventListener("click", ev => { const [x, y] = pixelOf(img, ev);
      show(img.closest("section"), x, y); });
  });
  document.querySelectorAll("table.sortable th").forEach(th =>
    th.addEventListener("click", () => sortBy(th.closest("table"), +th.dataset.col)));
  document.querySelectorAll("a.goto").forEach(a => a.addEventListener("click", () =>
    show(a.closest("section"), +a.dataset.x, +a.dataset.y)));
  document.getElementById("zoom").addEventListener("change", e => { zoom = +e.target.value;
    sizeImages(); });
  // What a person does, named in the address (for the browser test),
  // joined by `&`: `zoom=N` picks a zoom, `sort=COL` clicks that header of
  // the summary, `goto=ID,K` the K-th worst-pixel link of a result,
  // `click=ID,X,Y` that pixel of its GPU image.
  for (const act of location.hash.slice(1).split("&")) {
    let m;
    if ((m = act.match(/^zoom=(\d+)$/))) {
      const z = document.getElementById("zoom");
      z.value = m[1];
      z.dispatchEvent(new Event("change"));
    } else if ((m = act.match(/^sort=(\d+)$/))) {
      document.querySelector(`#summary th[data-col="${m[1]}"]`).click();
    } else if ((m = act.match(/^goto=([^,]+),(\d+)$/))) {
      document.querySelectorAll(`section[data-id="${m[1]}"] a.goto`)[+m[2]].click();
    } else if ((m = act.match(/^click=([^,]+),(\d+),(\d+)$/))) {
      const img = document.querySelector(`section[data-id="${m[1]}"] img[data-kind="gpu"]`);
      const r = img.getBoundingClientRect(), s = img.clientWidth / img.naturalWidth;
      img.dispatchEvent(new MouseEvent("click", { bubbles: true,
        clientX: r.left + (+m[2] + 0.5) * s, clientY: r.top + (+m[3] + 0.5) * s }));
    }
  }
  document.body.dataset.ready = "1";
});
"#;

/// The oracles of a run, in words.
fn oracles(report: &CheckReport) -> String {
    let s = &report.summary;
    use crate::check::Oracle;
    let has = |o: Oracle| report.results.iter().any(|r| r.oracles.contains(&o));
    let mut names = Vec::new();
    if has(Oracle::Reference) || !has(Oracle::Evaluation) {
        names.push("the CPU reference");
    }
    if has(Oracle::Evaluation) {
        names.push("the CPU evaluation of the ported program (no model)");
    }
    let mut o = names.join(", ");
    match (&s.gl, &s.gl_unavailable) {
        (Some(gl), _) => o.push_str(&format!(" and OpenGL {gl}")),
        (None, Some(why)) => o.push_str(&format!(" (OpenGL did not run: {why})")),
        (None, None) => {}
    }
    if let Some(b) = report.browser_words() {
        o.push_str(&format!("; {b}"));
    }
    o
}

/// The whole page.
pub fn index_html(report: &CheckReport) -> String {
    let mut results: Vec<&CheckResult> = report.results.iter().collect();
    // Failing results first, then expected failures, then passes.
    results.sort_by_key(|r| match r.verdict {
        Verdict::Fail => 0,
        Verdict::Unchecked => 1,
        Verdict::Expected => 2,
        Verdict::Pass => 3,
    });
    let s = &report.summary;
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>shadercheck check</title><style>{STYLE}</style></head><body>\
         <h1>shadercheck check</h1><p id=\"totals\">{} checked: {} passed, {} failed, {} \
             expected failure; {} mismatched pixels. Device: {}. Oracles: {}. \
             <a href=\"webgpu.html\">The scenes drawn by your browser's WebGPU</a>.</p>",
        s.results,
        s.passed,
        s.failed,
        s.expected,
        s.mismatched_pixels,
        s.adapter.as_ref().map_or("-".into(), |a| esc(&format!(
            "{} ({})",
            a.name, a.driver_info
        ))),
        esc(&oracles(report))
    );
    out.push_str("<p class=\"legend\">mask: ");
    for (c, name) in [
        (crate::compare::Class::Pass, "pass"),
        (crate::compare::Class::Edge, "edge"),
        (crate::compare::Class::Ambiguous, "ambiguous"),
        (crate::compare::Class::Unstable, "unstable"),
        (crate::compare::Class::Coverage, "coverage"),
        (crate::compare::Class::Mismatch, "mismatch"),
    ] {
        let [r, g, b] = crate::compare::class_colour(c);
        let _ = write!(
            out,
            "<span style=\"background: rgb({r},{g},{b})\">{name}</span>"
        );
    }
    out.push_str(
        " &nbsp; zoom <select id=\"zoom\"><option value=\"1\">1x</option><option \
        value=\"2\" selected>2x</option><option value=\"4\">4x</option></select></p>",
    );
    summary_table(&mut out, &results);
    for r in &results {
        result_section(&mut out, r);
    }
    let _ = writeln!(out, "<script>{SCRIPT}</script></body></html>");
    out
}
