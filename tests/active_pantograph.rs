//! An active pantograph (`[control]` in its config) end to end on a short line: the full and
//! the modal model both run its controller, hold the contact force it is given, report and
//! record the actuator force within its limit, and a passive run carries none of it; a
//! malformed `[control]` is refused naming the key.

mod common;

use common::{scratch, short_line};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const REFERENCE_N: f64 = 160.0;
const MAX_FORCE_N: f64 = 80.0;

/// The committed active example with `extra` replacing its `[control]` lines' values.
fn pantograph(dir: &Path, name: &str, control: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/pantographs");
    let text = std::fs::read_to_string(root.join("en50318-2018-active.toml")).unwrap();
    let passive = text.split("[control]").next().unwrap().to_owned();
    let path = dir.join(name);
    std::fs::write(&path, format!("{passive}{control}")).unwrap();
    path
}

fn run_file(dir: &Path, name: &str, pantograph: &Path) -> PathBuf {
    let text = format!(
        r#"schema_version = 1
name = "{name}"
line = "line-8.toml"
speed_kmh = 300.0
[[pantographs]]
config = "{p}"
[section]
first_support = 3
last_support = 6
[simulation]
time_step_s = 0.001
"#,
        p = pantograph.display()
    );
    let path = dir.join(format!("run-{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn simulate(run: &Path, out: &Path, extra: &[&str]) -> (Value, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_catenary"))
        .arg("simulate")
        .arg(run)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let report = std::fs::read_to_string(out.join("report.json")).unwrap();
    (serde_json::from_str(&report).unwrap(), stdout)
}

fn control_column(out: &Path) -> Vec<f64> {
    let csv = std::fs::read_to_string(out.join("pantographs.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "p1_control_force_n")
        .unwrap_or_else(|| panic!("no p1_control_force_n in {header:?}"));
    lines
        .map(|l| l.split(',').nth(col).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn both_models_run_the_controller_and_hold_its_reference() {
    let dir = scratch("active-pantograph");
    short_line(&dir, 8, 1.0);
    let active = pantograph(
        &dir,
        "active.toml",
        &format!(
            "[control]\nacts_on = \"lower_frame\"\nreference_n = {REFERENCE_N}\nproportional = 0.5\n\
             integral_per_s = 2.0\nmeasurement_cutoff_hz = 50.0\nactuator_time_constant_s = 0.01\n\
             max_force_n = {MAX_FORCE_N}\n"
        ),
    );
    let passive = pantograph(&dir, "passive.toml", "");
    let active_run = run_file(&dir, "active", &active);
    let passive_run = run_file(&dir, "passive", &passive);

    let (p, _) = simulate(&passive_run, &dir.join("passive"), &[]);
    let p = &p["pantographs"][0];
    assert!(
        p.get("control").is_none(),
        "a passive report has no control: {p}"
    );
    let header = std::fs::read_to_string(dir.join("passive/pantographs.csv")).unwrap();
    assert!(!header.lines().next().unwrap().contains("control"));
    let passive_fm = p["force"]["mean_n"].as_f64().unwrap();

    let mut models = Vec::new();
    for (label, extra) in [
        ("full", &[][..]),
        ("modal", &["--model", "modal", "--max-hz", "40"][..]),
    ] {
        let out = dir.join(label);
        let (r, text) = simulate(&active_run, &out, extra);
        let s = &r["pantographs"][0];
        let c = &s["control"];
        let fm = s["force"]["mean_n"].as_f64().unwrap();
        println!(
            "{label}: F_m {fm:.2} N (passive {passive_fm:.2} N), σ {:.2} N, actuator {c}",
            s["force"]["std_n"].as_f64().unwrap()
        );
        assert_eq!(c["reference_n"].as_f64(), Some(REFERENCE_N), "{label}: {c}");
        // The integral holds the reference over the section; the passive pantograph runs at
        // its static force of some 157 N + aerodynamics less the roof spring's share.
        assert!(
            (fm - REFERENCE_N).abs() < 1.0,
            "{label}: F_m {fm} N against the reference {REFERENCE_N} N"
        );
        assert!(
            c["max_abs_n"].as_f64().unwrap() <= MAX_FORCE_N,
            "{label}: {c}"
        );
        let u = control_column(&out);
        let steps = r["counters"]["steps"].as_u64().unwrap() as usize;
        assert_eq!(
            u.len(),
            steps + 1,
            "{label}: one sample per step and the start"
        );
        assert!(
            u.iter().all(|x| x.abs() <= MAX_FORCE_N),
            "{label}: the limit holds"
        );
        assert!(
            u.iter().any(|x| x.abs() > 1.0),
            "{label}: the actuator acted"
        );
        assert!(text.contains("pantograph 1 is active"), "{label}: {text}");
        models.push((fm, s["force"]["std_n"].as_f64().unwrap()));
    }
    // The two models agree on the active pantograph as they do on a passive one.
    let (full, modal) = (models[0], models[1]);
    assert!((full.0 - modal.0).abs() < 0.5, "F_m {full:?} vs {modal:?}");
    assert!(
        (full.1 - modal.1).abs() < 0.05 * full.1,
        "σ {full:?} vs {modal:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_malformed_control_table_is_refused_naming_the_key() {
    let dir = scratch("active-pantograph-errors");
    short_line(&dir, 8, 1.0);
    let base = "[control]\nacts_on = \"lower_frame\"\nproportional = 0.5\n\
                measurement_cutoff_hz = 50.0\nmax_force_n = 80.0\n";
    for (name, control, expected) in [
        (
            "unknown-mass",
            base.replace("lower_frame", "roof"),
            "control.acts_on",
        ),
        (
            "negative-gain",
            base.replace("proportional = 0.5", "proportional = -0.5"),
            "control.proportional",
        ),
        (
            "no-limit",
            base.replace("max_force_n = 80.0\n", ""),
            "max_force_n",
        ),
        (
            "zero-cutoff",
            base.replace("50.0", "0.0"),
            "control.measurement_cutoff_hz",
        ),
    ] {
        let p = pantograph(&dir, &format!("{name}.toml"), &control);
        let run = run_file(&dir, name, &p);
        let o = Command::new(env!("CARGO_BIN_EXE_catenary"))
            .arg("simulate")
            .arg(&run)
            .arg("--out")
            .arg(dir.join(name))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{name}: accepted");
        assert!(
            err.contains(expected) && err.contains(&format!("{name}.toml")),
            "{name}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
