//! The two warnings of the commands, end to end on the small run (8 spans of the
//! Beijing–Tianjin line, common): a modal cut-off below the 20 Hz band of the EN 50318
//! statistics (`reduce`, `simulate --model modal`, `emulate`), and a speed from 70 % of the
//! contact wire's wave speed (`simulate`, `emulate`). Each is printed on stderr as `warning: …`,
//! the command still runs, and the small run as written warns of neither.

mod common;

use common::{scratch, small_run};
use std::path::Path;
use std::process::Command;

/// Runs `catenary ARGS` in `dir`, asserts it succeeded, and returns its standard error.
fn stderr_of(dir: &Path, args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_catenary"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success(),
        "catenary {args:?}: {}{err}",
        String::from_utf8_lossy(&out.stdout)
    );
    err
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// An emulation of `run` at 1 kHz for 0.2 s against the built-in reference rig, cut off at
/// `max_hz`, written into `dir`.
fn emulation(dir: &Path, name: &str, run: &str, max_hz: f64) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(
        &path,
        format!(
            "schema_version = 1\nrun = \"{run}\"\nrate_hz = 1000.0\nduration_s = 0.2\n\
             max_hz = {max_hz:?}\narm_cycles = 50\n"
        ),
    )
    .unwrap();
    path
}

#[test]
fn a_modal_cut_off_below_20_hz_warns_and_the_small_run_does_not() {
    let dir = scratch("warn-cut-off");
    let run = small_run(&dir);
    let line = dir.join("line-8.toml");
    let band = "Hz is below 20 Hz: the model leaves out modes of the 0–20 Hz band the EN 50318 \
                statistics are computed in";

    let err = stderr_of(
        &dir,
        &[
            "reduce",
            s(&line),
            "--max-hz",
            "15",
            "-o",
            s(&dir.join("low.modal")),
        ],
    );
    assert!(
        err.contains(&format!(
            "warning: --max-hz 15: a modal cut-off of 15 {band}"
        )),
        "{err}"
    );
    let ok_model = dir.join("ok.modal");
    let err = stderr_of(
        &dir,
        &["reduce", s(&line), "--max-hz", "30", "-o", s(&ok_model)],
    );
    assert!(!err.contains("warning"), "{err}");

    let err = stderr_of(
        &dir,
        &[
            "simulate",
            s(&run),
            "--model",
            "modal",
            "--max-hz",
            "15",
            "--out",
            s(&dir.join("sim-low")),
        ],
    );
    assert!(
        err.contains(&format!(
            "warning: --max-hz 15: a modal cut-off of 15 {band}"
        )),
        "{err}"
    );
    let err = stderr_of(
        &dir,
        &[
            "simulate",
            s(&run),
            "--model",
            "modal",
            "--modes-file",
            s(&ok_model),
            "--out",
            s(&dir.join("sim-ok")),
        ],
    );
    assert!(!err.contains("warning"), "{err}");

    let low = emulation(&dir, "low.toml", "run.toml", 15.0);
    let err = stderr_of(&dir, &["emulate", s(&low), "--sim-clock", "--no-offline"]);
    assert!(
        err.contains(&format!(
            "warning: {}: key `max_hz`: a modal cut-off of 15 {band}",
            low.display()
        )),
        "{err}"
    );
    // The same emulation with the cut-off raised on the command line does not warn of it (the
    // report may warn of clipped commands: the reference rig's 200 m/s² at 350 km/h).
    let err = stderr_of(
        &dir,
        &[
            "emulate",
            s(&low),
            "--sim-clock",
            "--no-offline",
            "--max-hz",
            "30",
        ],
    );
    assert!(
        !err.contains("modal cut-off") && !err.contains("wave speed"),
        "{err}"
    );
}

#[test]
fn a_speed_from_70_percent_of_the_wave_speed_warns_and_the_small_run_does_not() {
    let dir = scratch("warn-wave-speed");
    let run = small_run(&dir);
    let text = std::fs::read_to_string(&run).unwrap();
    assert!(text.contains("speed_kmh = 350.0"), "{text}");
    // 450 km/h on the Beijing–Tianjin contact wire (√(27 kN / 1.082 kg/m) = 568.7 km/h): 79 %.
    let fast = dir.join("fast.toml");
    std::fs::write(
        &fast,
        text.replace("speed_kmh = 350.0", "speed_kmh = 450.0"),
    )
    .unwrap();
    let model = dir.join("m.modal");
    let line = dir.join("line-8.toml");
    stderr_of(
        &dir,
        &["reduce", s(&line), "--max-hz", "30", "-o", s(&model)],
    );
    let simulate = |run: &Path, out: &str| {
        stderr_of(
            &dir,
            &[
                "simulate",
                s(run),
                "--model",
                "modal",
                "--modes-file",
                s(&model),
                "--out",
                s(&dir.join(out)),
            ],
        )
    };
    let warning = "key `speed_kmh`: 450 km/h is 79 % of the contact wire's wave speed \
                   √(T/ρ) = 568.7 km/h; from 70 % on the dynamic behaviour degrades sharply";
    let err = simulate(&fast, "sim-fast");
    assert!(
        err.contains(&format!("warning: {}: {warning}", fast.display())),
        "{err}"
    );
    let err = simulate(&run, "sim-350");
    assert!(!err.contains("warning"), "350 km/h is 62 %: {err}");

    // The emulation names the run file (made absolute when the config is read).
    let cfg = emulation(&dir, "fast-emulate.toml", "fast.toml", 30.0);
    let err = stderr_of(&dir, &["emulate", s(&cfg), "--sim-clock", "--no-offline"]);
    let fast = std::fs::canonicalize(&fast).unwrap();
    assert!(
        err.contains(&format!("warning: {}: {warning}", fast.display())),
        "{err}"
    );
    let cfg = emulation(&dir, "emulate.toml", "run.toml", 30.0);
    let err = stderr_of(&dir, &["emulate", s(&cfg), "--sim-clock", "--no-offline"]);
    assert!(
        !err.contains("wave speed") && !err.contains("modal cut-off"),
        "{err}"
    );
}
