//! `catenary validate en50318 --json`, the command whose output the validation issue asks
//! for, end to end: the statics and the four dynamic reference cases on the full model, every
//! double-pantograph value with its range and a verdict that agrees with it, the exit code,
//! and the note on what the verdicts depend on (the evaluation section, docs/validation.md
//! "The lead-in"). The physics of the verdicts is pinned in `tests/en50318_dynamic.rs`; here
//! the count of values inside their ranges is checked against the documented 16 of 24.

use std::process::Command;

#[test]
fn validate_en50318_reports_every_value_with_its_range_and_verdict() {
    let out = Command::new(env!("CARGO_BIN_EXE_catenary"))
        .args(["validate", "en50318", "--json"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    let j: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("JSON on stdout: {e}\n{stderr}"));
    // Known gaps (docs/validation.md): the support pre-sag and the nonlinear elasticities
    // fail, and 8 of the 24 double-pantograph values are outside; so the command fails.
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(j["pass"], false);
    assert_eq!(j["statics"]["pass"], false);

    let cases = j["cases"].as_array().unwrap();
    let names: Vec<&str> = cases.iter().map(|c| c["case"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        ["single_275", "single_320", "double_275", "double_320"]
    );
    let mut checks = 0;
    let mut failed = 0;
    for c in cases {
        let name = c["case"].as_str().unwrap();
        let list = c["checks"].as_array().unwrap();
        // The single-pantograph ranges are not known: results without a verdict.
        let want = if name.starts_with("single") { 0 } else { 12 };
        assert_eq!(list.len(), want, "{name}");
        assert_eq!(c["section_m"], serde_json::json!([385.0, 825.0]), "{name}");
        for k in list {
            let (v, target, tol) = (
                k["value"].as_f64().unwrap(),
                k["target"].as_f64().unwrap(),
                k["tolerance"].as_f64().unwrap(),
            );
            // The verdict is the range [target − tolerance, target + tolerance].
            let inside = (v - target).abs() <= tol;
            assert_eq!(k["pass"].as_bool(), Some(inside), "{name}: {k}");
            checks += 1;
            failed += usize::from(!inside);
        }
    }
    assert_eq!(j["double_pantograph_checks"].as_u64(), Some(checks));
    assert_eq!(
        j["double_pantograph_failures"].as_u64(),
        Some(failed as u64)
    );
    assert_eq!(checks, 24);
    assert_eq!(
        checks - failed as u64,
        16,
        "values inside their ranges (documented: 16 of 24, docs/validation.md)"
    );
    let note = j["section_note"].as_str().unwrap();
    assert!(
        note.contains("evaluation section") && note.contains("The lead-in"),
        "{note}"
    );
}
