//! `catenary reduce` and `catenary simulate --model modal` end to end on the small run
//! (8 spans of the Beijing–Tianjin line, common): the default model carries one pseudo-mode
//! per dropper, `--no-augment` none; the file records it; a simulation on the file says so and
//! matches one that computes the same model itself.

mod common;

use common::{scratch, small_run};
use std::path::Path;
use std::process::{Command, Output};

fn catenary(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_catenary"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "catenary {args:?}: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn report(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap()
}

#[test]
fn reduce_writes_the_pseudo_modes_and_simulate_uses_them() {
    let dir = scratch("modal_cli");
    let run = small_run(&dir);
    let line = dir.join("line-8.toml");
    let (aug, plain) = (dir.join("aug.modal"), dir.join("plain.modal"));
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let out = catenary(&["reduce", &s(&line), "--max-hz", "30", "-o", &s(&aug)]);
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(text.contains("dropper pseudo-modes"), "{text}");
    let out = catenary(&[
        "reduce",
        &s(&line),
        "--max-hz",
        "30",
        "--no-augment",
        "-o",
        &s(&plain),
    ]);
    let text_plain = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(!text_plain.contains("pseudo-modes"), "{text_plain}");
    // `-o` replaces a model file, never the line it was given nor another kind of file.
    let line_text = std::fs::read(&line).unwrap();
    for (target, expected) in [(&line, "that is the input"), (&run, "is not a model file")] {
        let out = Command::new(env!("CARGO_BIN_EXE_catenary"))
            .args(["reduce", &s(&line), "--max-hz", "30", "-o", &s(target)])
            .output()
            .unwrap();
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(expected), "{err}");
    }
    assert_eq!(
        std::fs::read(&line).unwrap(),
        line_text,
        "the line config was touched"
    );

    let sim = |file: Option<&Path>, extra: &[&str], out: &Path| -> serde_json::Value {
        let mut args = vec![
            "simulate".to_string(),
            s(&run),
            "--model".into(),
            "modal".into(),
        ];
        if let Some(f) = file {
            args.extend(["--modes-file".into(), s(f)]);
        } else {
            args.extend(["--max-hz".into(), "30".into()]);
        }
        args.extend(extra.iter().map(|a| a.to_string()));
        args.extend(["--out".into(), s(out)]);
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        catenary(&refs);
        report(out)
    };
    // A reused output directory: an earlier run's figure of a seventh pantograph goes, the
    // user's own file stays.
    std::fs::create_dir_all(dir.join("file")).unwrap();
    for f in ["contact_force_p7.png", "mine.png"] {
        std::fs::write(dir.join("file").join(f), "earlier").unwrap();
    }
    let from_file = sim(Some(&aug), &[], &dir.join("file"));
    assert!(!dir.join("file/contact_force_p7.png").exists());
    assert!(dir.join("file/mine.png").exists() && dir.join("file/contact_force_p1.png").exists());
    let computed = sim(None, &[], &dir.join("computed"));
    let without = sim(Some(&plain), &[], &dir.join("plain"));
    let computed_plain = sim(None, &["--no-augment"], &dir.join("computed-plain"));
    let modal = &from_file["modal"];
    let pseudo = modal["pseudo_modes"].as_u64().unwrap();
    // 8 spans of 5 droppers (configs/lines/beijing-tianjin.toml).
    assert_eq!(pseudo, 8 * 5, "one pseudo-mode per dropper: {modal}");
    assert_eq!(without["modal"]["pseudo_modes"].as_u64(), Some(0));
    assert_eq!(
        modal["modes"].as_u64().unwrap() - pseudo,
        without["modal"]["modes"].as_u64().unwrap(),
        "the same eigenmodes"
    );
    // The file and a model computed for the run are the same model: same statistics.
    let sigma = |r: &serde_json::Value, p: usize| r["pantographs"][p]["force"]["std_n"].as_f64();
    for p in 0..2 {
        assert_eq!(sigma(&from_file, p), sigma(&computed, p));
        assert_eq!(sigma(&without, p), sigma(&computed_plain, p));
        assert_ne!(
            sigma(&from_file, p),
            sigma(&without, p),
            "the pseudo-modes act"
        );
    }

    // `--time-step-s` replaces the run's step (2 ms in the small run): twice the steps at
    // half the step, and the statistics move little (the modes are discretised exactly).
    let fine = sim(Some(&aug), &["--time-step-s", "0.001"], &dir.join("dt1"));
    assert_eq!(fine["time_step_s"].as_f64(), Some(0.001));
    let steps = |r: &serde_json::Value| r["counters"]["steps"].as_u64().unwrap();
    assert!(
        steps(&fine).abs_diff(2 * steps(&from_file)) <= 1,
        "{} steps at 1 ms against {} at the run's 2 ms",
        steps(&fine),
        steps(&from_file)
    );
    for p in 0..2 {
        let (a, b) = (sigma(&fine, p).unwrap(), sigma(&from_file, p).unwrap());
        assert!(
            a != b && ((a - b) / b).abs() < 0.02,
            "pantograph {p}: sigma {a} N at 1 ms against {b} N at 2 ms"
        );
    }
    // The dropper windows (default 2 spans behind, 1 ahead): checking every dropper gives
    // the same statistics on this run to 1e-6; the default checks fewer than 2,2.
    let all = sim(
        Some(&aug),
        &["--dropper-window-spans", "100,100"],
        &dir.join("all-droppers"),
    );
    let wide = sim(
        Some(&aug),
        &["--dropper-window-spans", "2,2"],
        &dir.join("wide-window"),
    );
    let checked = |r: &serde_json::Value| {
        r["modal"]["counters"]["max_checked_droppers"]
            .as_u64()
            .unwrap()
    };
    assert_eq!(
        from_file["modal"]["dropper_window_spans"],
        serde_json::json!([2.0, 1.0])
    );
    assert_eq!(
        all["modal"]["dropper_window_spans"],
        serde_json::json!([100.0, 100.0])
    );
    assert!(
        checked(&from_file) < checked(&wide) && checked(&wide) <= checked(&all),
        "checked droppers: {} (2,1), {} (2,2), {} (all)",
        checked(&from_file),
        checked(&wide),
        checked(&all)
    );
    assert_eq!(checked(&all), 8 * 5, "every dropper of the line");
    for p in 0..2 {
        let (a, b) = (sigma(&from_file, p).unwrap(), sigma(&all, p).unwrap());
        assert!(
            ((a - b) / b).abs() < 1e-6,
            "pantograph {p}: sigma {a} N with the default windows, {b} N checking every dropper"
        );
    }
    for bad in ["0,1", "2", "2,-1", "2,NaN", "a,b", "1,2,3"] {
        let out = Command::new(env!("CARGO_BIN_EXE_catenary"))
            .args(["simulate", &s(&run), "--model", "modal"])
            .args(["--modes-file", &s(&aug)])
            .arg(format!("--dropper-window-spans={bad}"))
            .args(["--out", &s(&dir.join("bad"))])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success(),
            "--dropper-window-spans {bad} accepted"
        );
        assert!(
            err.contains("--dropper-window-spans") && err.contains("spans"),
            "--dropper-window-spans {bad}: {err}"
        );
    }
    for bad in ["0", "-0.001", "NaN", "100"] {
        let out = Command::new(env!("CARGO_BIN_EXE_catenary"))
            .args(["simulate", &s(&run), &format!("--time-step-s={bad}")])
            .args(["--out", &s(&dir.join("bad"))])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "--time-step-s {bad} accepted");
        assert!(err.contains("--time-step-s"), "--time-step-s {bad}: {err}");
    }
}

/// Options that the chosen model or command would ignore are refused, naming the option.
#[test]
fn options_that_would_be_ignored_are_refused() {
    let dir = scratch("modal_cli_ignored");
    let run = small_run(&dir);
    let run = run.to_str().unwrap();
    let line = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/lines/en50318-2018.toml");
    for (args, expected) in [
        (
            vec!["simulate", run, "--modes-file", "m.modal"],
            "--modes-file: needs --model modal",
        ),
        (
            vec!["simulate", run, "--no-augment"],
            "--no-augment: needs --model modal",
        ),
        (
            vec![
                "simulate",
                run,
                "--model",
                "modal",
                "--modes-file",
                "m.modal",
                "--max-hz",
                "80",
            ],
            "cannot be used with",
        ),
        (
            vec!["simulate", run, "--model", "modal", "--max-hz", "NaN"],
            "--max-hz NaN: expected a cut-off above 0 and at most 1000 Hz",
        ),
        (
            // Beyond what a mesh can carry: refused at once, not searched for.
            vec!["simulate", run, "--model", "modal", "--max-hz", "1e9"],
            "--max-hz 1e9: expected a cut-off above 0 and at most 1000 Hz",
        ),
        (
            vec!["simulate", run, "--max-hz", "20"],
            "--max-hz: needs --model modal (the full model has no cut-off)",
        ),
        (
            vec!["simulate", run, "--dropper-window-spans", "3,3"],
            "--dropper-window-spans: needs --model modal",
        ),
        (
            vec![
                "reduce",
                line.to_str().unwrap(),
                "--max-hz",
                "5",
                "-o",
                "no-such-directory/m.modal",
            ],
            "-o no-such-directory/m.modal: its directory no-such-directory does not exist",
        ),
        (
            vec!["validate", "en50318", "--static", "--model", "modal"],
            "--model modal: applies to the dynamic cases, which --static leaves out",
        ),
        (
            vec!["static", line.to_str().unwrap(), "--force-n", "0"],
            "--force-n 0: expected an upward test force above 0 and at most 5000 N",
        ),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_catenary"))
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} was accepted");
        assert!(err.contains(expected), "{args:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
