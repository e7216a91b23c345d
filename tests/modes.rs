//! Modal analysis of a catenary: the sparse eigensolver on the assembled line against a dense
//! solve of the same matrices, and the `catenary modes` command end to end.

use catenary::modal::eigen::{EigenOptions, count_below, solve_generalized};
use catenary::modal::line_modes::line_modes_dense;
use catenary::statics::prepare;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The shipped EN 50318 line shortened to `spans` spans on an `h_m` mesh, written to `dir`.
fn short_line(dir: &Path, spans: usize, h_m: f64) -> PathBuf {
    let text = std::fs::read_to_string("configs/lines/en50318-2018.toml").unwrap();
    let text = text
        .replace("count = 20", &format!("count = {spans}"))
        .replace(
            "target_element_length_m = 0.25",
            &format!("target_element_length_m = {h_m}"),
        );
    assert!(text.contains(&format!("count = {spans}")));
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join("line.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("catenary-modes-{}-{name}", std::process::id()))
}

#[test]
fn sparse_modes_of_a_catenary_equal_a_dense_solve() {
    let dir = scratch("dense");
    let line = catenary::spec::LineSpec::load(&short_line(&dir, 3, 1.0)).unwrap();
    let st = prepare(&line).unwrap().structure;
    let max_hz = 25.0;
    let opts = EigenOptions {
        max_frequency_hz: Some(max_hz),
        ..EigenOptions::default()
    };
    let pairs = solve_generalized(st.stiffness.as_ref(), st.mass.as_ref(), &opts).unwrap();
    let reference: Vec<f64> = line_modes_dense(&st)
        .unwrap()
        .omega2
        .iter()
        .map(|w2| w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
        .filter(|&f| f < max_hz)
        .collect();
    assert!(reference.len() > 20, "{} modes", reference.len());
    assert_eq!(pairs.frequency_hz.len(), reference.len());
    for (j, (a, b)) in pairs.frequency_hz.iter().zip(&reference).enumerate() {
        assert!(
            (a - b).abs() <= 1e-8 * b,
            "mode {}: {a} vs dense {b}",
            j + 1
        );
    }
    let w2 = (2.0 * std::f64::consts::PI * max_hz).powi(2);
    assert_eq!(
        count_below(st.stiffness.as_ref(), st.mass.as_ref(), w2).unwrap(),
        reference.len()
    );
    // The lowest band: both wires swing together between supports, at about the string
    // frequency of the combined wire, c/2L with c = sqrt((T_cw + T_mw)/(rho_cw + rho_mw)).
    let c = ((22_000.0 + 16_000.0) / (1.35 + 1.08_f64)).sqrt();
    let f_string = c / (2.0 * 55.0);
    let f1 = pairs.frequency_hz[0];
    assert!(
        (0.7 * f_string..1.2 * f_string).contains(&f1),
        "f1 = {f1} Hz vs combined-string estimate {f_string} Hz"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn modes_command_writes_consistent_outputs() {
    let dir = scratch("cli");
    let line = short_line(&dir, 4, 0.5);
    let out = dir.join("out");
    let mm = dir.join("mm");
    let result = Command::new(env!("CARGO_BIN_EXE_catenary"))
        .args(["modes", line.to_str().unwrap(), "--max-hz", "15", "--json"])
        .args(["--shapes", "3", "--out", out.to_str().unwrap()])
        .args(["--export-mm", mm.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&result.stdout).unwrap();
    let modes = report["modes"].as_u64().unwrap();
    assert!(modes > 10);
    assert_eq!(report["expected_modes_from_inertia"].as_u64(), Some(modes));
    assert!(report["max_relative_residual"].as_f64().unwrap() < 1e-6);
    let rows = report["rows"].as_array().unwrap();
    let f: Vec<f64> = rows
        .iter()
        .map(|r| r["frequency_hz"].as_f64().unwrap())
        .collect();
    assert!(f.windows(2).all(|w| w[0] <= w[1]) && f[f.len() - 1] < 15.0);
    for r in rows {
        let share = r["contact_wire_energy_share"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&share), "{share}");
    }
    // The lowest modes move both wires (droppers are stiff): a real share, not 0 or 1.
    let share1 = rows[0]["contact_wire_energy_share"].as_f64().unwrap();
    assert!((0.3..0.8).contains(&share1), "{share1}");
    for name in ["frequencies.csv", "mode_shapes.csv", "modes.json"] {
        assert!(out.join(name).is_file(), "{name}");
    }
    let k = catenary::modal::eigen::import_matrix_market(mm.join("stiffness.mtx")).unwrap();
    assert_eq!(k.nrows() as u64, report["dofs"].as_u64().unwrap());
    let bad = Command::new(env!("CARGO_BIN_EXE_catenary"))
        .args(["modes", line.to_str().unwrap(), "--max-hz", "0"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--max-hz"));
    let _ = std::fs::remove_dir_all(dir);
}
