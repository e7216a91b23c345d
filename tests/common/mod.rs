//! Helpers shared by the integration tests that run the `catenary` binary on small lines.
#![allow(dead_code)] // each test binary uses only some of the helpers

use std::path::{Path, PathBuf};

/// A fresh scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("catenary-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// The Beijing–Tianjin line with `spans` spans and `element_m` elements, written into `dir`.
pub fn short_line(dir: &Path, spans: usize, element_m: f64) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    let text = std::fs::read_to_string(root.join("lines/beijing-tianjin.toml")).expect("line");
    let text: String = text
        .lines()
        .map(|l| match l.split_whitespace().next() {
            Some("count") => format!("count = {spans}"),
            Some("target_element_length_m") => format!("target_element_length_m = {element_m}"),
            _ => l.to_owned(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    let path = dir.join(format!("line-{spans}.toml"));
    std::fs::write(&path, text).expect("write line");
    path
}

/// A small two-pantograph run: 8 spans of the Beijing–Tianjin line, 1 m elements, 2 ms steps,
/// section supports 3–5 (150–250 m).
pub fn small_run(dir: &Path) -> PathBuf {
    short_line(dir, 8, 1.0);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    let pantograph = root.join("pantographs/beijing-tianjin.toml");
    let run = format!(
        r#"schema_version = 1
name = "small double"
line = "line-8.toml"
speed_kmh = 350.0
[[pantographs]]
config = "{p}"
[[pantographs]]
config = "{p}"
behind_leading_m = 40.0
[section]
first_support = 3
last_support = 5
[simulation]
time_step_s = 0.002
"#,
        p = pantograph.display()
    );
    let path = dir.join("run.toml");
    std::fs::write(&path, run).expect("write run");
    path
}
