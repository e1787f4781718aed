//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

use shadercheck::jobs::{self, ShaderOutcome};
use shadercheck::port::PortOptions;

/// Asserts an insta snapshot stored under the top-level `snapshots/`.
#[macro_export]
macro_rules! snapshot {
    ($name:expr, $value:expr) => {
        insta::with_settings!({
            snapshot_path => concat!(env!("CARGO_MANIFEST_DIR"), "/snapshots"),
            prepend_module_to_snapshot => false,
            omit_expression => true,
        }, {
            insta::assert_snapshot!($name, $value);
        })
    };
}

/// Like [`snapshot!`] for JSON-serialisable values.
#[macro_export]
macro_rules! snapshot_json {
    ($name:expr, $value:expr) => {
        insta::with_settings!({
            snapshot_path => concat!(env!("CARGO_MANIFEST_DIR"), "/snapshots"),
            prepend_module_to_snapshot => false,
            omit_expression => true,
        }, {
            insta::assert_json_snapshot!($name, $value);
        })
    };
}

/// Tests run from the package root, so relative paths keep snapshots
/// independent of where the repository is checked out.
pub fn translate_dir(dir: &str) -> Vec<ShaderOutcome> {
    let jobs = jobs::collect(&[Path::new(dir).to_path_buf()]).expect("collect");
    jobs::translate_jobs(&jobs, PortOptions::default())
}

/// Whether an external tool is installed. Under `CI=true` a missing tool is a
/// failure, never a silent skip: the README's commands install it.
pub fn require_tool(name: &str) -> bool {
    let found = Command::new(name).arg("--version").output().is_ok();
    if !found {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "`{name}` is required under CI=true; install it (see README)"
        );
        eprintln!("skipping: `{name}` is not installed");
    }
    found
}

/// A snapshot-safe file name.
pub fn snap_name(prefix: &str, file: &str) -> String {
    format!("{prefix}__{}", file.replace(['.', '/'], "_"))
}
