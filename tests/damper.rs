//! The steady-arm damper study end to end on a short line: one row per value and pantograph,
//! the undamped case equals a plain run of the same config, and a damper changes the response.
//! The small run: 8 spans of the Beijing–Tianjin line, two pantographs 40 m apart (common).

mod common;

use common::{scratch, small_run};
use std::process::Command;

#[test]
fn damper_study_rows_match_plain_runs_and_respond_to_damping() {
    let dir = scratch("damper");
    let run = small_run(&dir);
    let out = dir.join("out");
    let result = Command::new(env!("CARGO_BIN_EXE_catenary"))
        .args(["damper-study", run.to_str().unwrap(), "--json"])
        .args([
            "--damping-n-s-per-m",
            "0:200:200",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let rows: serde_json::Value = serde_json::from_slice(&result.stdout).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 4, "2 values x 2 pantographs");
    let get = |c: f64, p: u64, key: &str| -> f64 {
        rows.iter()
            .find(|r| {
                r["damping_n_s_per_m"].as_f64() == Some(c) && r["pantograph"].as_u64() == Some(p)
            })
            .and_then(|r| r[key].as_f64())
            .unwrap()
    };
    // The undamped row is the run itself.
    let plain = Command::new(env!("CARGO_BIN_EXE_catenary"))
        .args(["simulate", run.to_str().unwrap(), "--out"])
        .arg(dir.join("plain"))
        .output()
        .unwrap();
    assert!(
        plain.status.success(),
        "{}",
        String::from_utf8_lossy(&plain.stderr)
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("plain/report.json")).unwrap())
            .unwrap();
    let stats = report["pantographs"]
        .as_array()
        .expect("pantographs in report.json");
    for (p, s) in stats.iter().enumerate() {
        let sigma = s["force"]["std_n"].as_f64().unwrap();
        assert!(
            (get(0.0, p as u64, "std_n") - sigma).abs() < 1e-9,
            "p{p}: {sigma}"
        );
    }
    // A 200 N·s/m damper at every steady arm changes both pantographs' response.
    for p in 0..2 {
        let (s0, s1) = (get(0.0, p, "std_n"), get(200.0, p, "std_n"));
        assert!(s0 > 0.0 && s1 > 0.0);
        assert!((s1 - s0).abs() > 1e-3 * s0, "p{p}: σ {s0} vs {s1}");
    }
    for f in ["damper.csv", "damper.json", "damper.png"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
