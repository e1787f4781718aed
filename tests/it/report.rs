//! The HTML report of a `check` run, opened in a real browser (headless
//! Debian Chromium, installed by `scripts/test.sh`): what a person sees is
//! asserted on the page's DOM after it has loaded its images and a pixel
//! has been clicked.

use crate::common;

use std::process::Command;

fn chromium() -> Option<&'static str> {
    let path = "/usr/bin/chromium";
    if std::path::Path::new(path).exists() {
        return Some(path);
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "CI=true needs chromium for the report test (scripts/test.sh installs it)"
    );
    eprintln!("skipping: chromium is not installed");
    None
}

/// The DOM of a page after it has loaded and run its scripts.
fn dump_dom(browser: &str, url: &str) -> String {
    let profile = tempfile::tempdir().unwrap();
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--virtual-time-budget=10000",
            "--dump-dom",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .arg(url)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn the_report_shows_every_result_failing_first_with_images_and_pixel_values() {
    let Some(browser) = chromium() else { return };
    if common::gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let run = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args([
            "check",
            "scenes/sphere-point-light.toml",
            "tests/fixtures/check/light-by-viewmodel-rotated.toml",
            "--format",
            "json",
            "--out-dir",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        run.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let failing = json["results"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["verdict"] == "fail")
        .unwrap();
    let w = &failing["worst"][0];
    let (x, y) = (w["x"].as_u64().unwrap(), w["y"].as_u64().unwrap());

    let page = std::fs::canonicalize(out.join("index.html")).unwrap();
    let dom = dump_dom(
        browser,
        &format!(
            "file://{}#click={},{x},{y}",
            page.display(),
            failing["id"].as_str().unwrap()
        ),
    );
    assert!(
        dom.contains("data-ready=\"1\""),
        "the page's script did not finish"
    );

    // One row per result, the failing one first and marked.
    let rows: Vec<&str> = dom
        .match_indices("<tr class=\"result ")
        .map(|(i, _)| &dom[i..i + 30])
        .collect();
    assert_eq!(rows.len(), 2, "{rows:?}");
    assert!(rows[0].starts_with("<tr class=\"result fail\""), "{rows:?}");
    // Every image loaded (its natural size is known and non-zero).
    let sizes: Vec<&str> = dom
        .split("data-natural=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect();
    // Five a result: the GPU's, OpenGL's, the reference's, the heatmap and
    // the mask.
    assert_eq!(sizes.len(), 10, "{sizes:?}");
    assert!(
        sizes
            .iter()
            .all(|s| !s.starts_with('0') && !s.ends_with("x0")),
        "{sizes:?}"
    );
    // The clicked pixel's values are shown: class, GPU value, reference, bound.
    let gpu = w["gpu"].as_array().unwrap();
    let want = format!(
        "gpu       ({:.6}, {:.6}, {:.6}, {:.6})",
        gpu[0].as_f64().unwrap(),
        gpu[1].as_f64().unwrap(),
        gpu[2].as_f64().unwrap(),
        gpu[3].as_f64().unwrap()
    );
    let panel = dom.split("<pre class=\"pixel\">").nth(1).unwrap();
    let panel = &panel[..panel.find("</pre>").unwrap()];
    assert!(
        panel.starts_with(&format!("pixel ({x}, {y}): mismatch")),
        "{panel}"
    );
    assert!(panel.contains(&want), "{panel}\nwant {want}");
    assert!(
        panel.contains("reference (") && panel.contains("bound     ("),
        "{panel}"
    );
    // OpenGL's value of the same pixel, beside the GPU's.
    assert!(panel.contains("gl        ("), "{panel}");
    // The program's uniform layout and stage interface, per result.
    assert_eq!(
        dom.matches("<caption>Matrices (binding").count(),
        2,
        "layout tables"
    );
    assert_eq!(dom.matches("<caption>stage interface").count(), 2);
    // Relative paths only: the folder can be moved as it is.
    assert!(!dom.contains(dir.path().to_str().unwrap()));
}
