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
    // Six a result: the GPU's, OpenGL's, the browser's (chromium is there:
    // the report needs it), the reference's, the heatmap and the mask.
    assert_eq!(sizes.len(), 12, "{sizes:?}");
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
    // The reference and bound of that pixel, as the JSON gives them (the
    // page holds them as f32).
    for (label, key) in [("reference", "reference"), ("bound    ", "bound")] {
        let want = format!("{label} {}", four(&w[key]));
        assert!(panel.contains(&want), "{panel}\nwant {want}");
    }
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

    let url = |actions: &str| format!("file://{}#{actions}", page.display());
    let id = failing["id"].as_str().unwrap();

    // A worst-pixel link shows that pixel: the second worst, with its
    // values.
    let w = &failing["worst"][1];
    let dom = dump_dom(browser, &url(&format!("goto={id},1")));
    let panel = pixel_panel(&dom);
    let at = format!("pixel ({}, {}): mismatch", w["x"], w["y"]);
    assert!(panel.starts_with(&at), "{panel}\nwant {at}");
    assert!(
        panel.contains(&format!("reference {}", four(&w["reference"]))),
        "{panel}"
    );

    // The zoom sets every image to its natural size times the zoom (2x
    // when the page opens).
    for zoom in [1, 4] {
        let dom = dump_dom(browser, &url(&format!("zoom={zoom}")));
        let images = image_widths(&dom);
        assert_eq!(images.len(), 12);
        for (natural, shown) in images {
            assert_eq!(shown, Some(natural * zoom), "zoom {zoom}");
        }
    }
    assert!(image_widths(&dump_dom(browser, &url("")))
        .iter()
        .all(|(n, w)| *w == Some(n * 2)));

    // A header click sorts the summary by that column, a second one the
    // other way: by `mismatched` (column 4) the passing result comes
    // first, then last.
    let first = |dom: &str| {
        let i = dom.find("<tr class=\"result ").unwrap();
        dom[i + 18..].split('"').next().unwrap().to_string()
    };
    assert_eq!(first(&dump_dom(browser, &url("sort=4"))), "pass");
    assert_eq!(first(&dump_dom(browser, &url("sort=4&sort=4"))), "fail");
}

/// Four values as the page prints them.
fn four(v: &serde_json::Value) -> String {
    let a: Vec<String> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|x| format!("{:.6}", x.as_f64().unwrap() as f32))
        .collect();
    format!("({})", a.join(", "))
}

fn pixel_panel(dom: &str) -> &str {
    let panel = dom.split("<pre class=\"pixel\">").nth(1).unwrap();
    &panel[..panel.find("</pre>").unwrap()]
}

/// Each image's natural width and the width its style shows it at.
fn image_widths(dom: &str) -> Vec<(u32, Option<u32>)> {
    dom.split("<img ")
        .skip(1)
        .map(|tag| &tag[..tag.find('>').unwrap()])
        .filter(|tag| tag.contains("class=\"px\""))
        .map(|tag| {
            let natural = tag.split("data-natural=\"").nth(1).unwrap();
            let natural: u32 = natural[..natural.find('x').unwrap()].parse().unwrap();
            let shown = tag
                .split("width: ")
                .nth(1)
                .map(|w| w[..w.find("px").unwrap()].parse().unwrap());
            (natural, shown)
        })
        .collect()
}
