//! The commands of the double-pantograph method, run as a user runs them: a sharded sweep merged
//! equals the unsharded sweep byte for byte, bad `A:B:STEP` and `i/n` arguments get clear
//! messages, and the interval calculator prints the hand-computed table.

mod common;

use common::{scratch, short_line, small_run};
use std::path::Path;
use std::process::{Command, Output};

fn catenary(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_catenary"))
        .args(args)
        .output()
        .expect("run catenary")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn ok(args: &[&str]) -> String {
    let out = catenary(args);
    assert!(
        out.status.success(),
        "catenary {args:?} failed:\n{}\n{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    text(&out.stdout)
}

#[test]
fn wave_command_writes_its_files_and_a_json_report() {
    let dir = scratch("wave");
    let line = short_line(&dir, 14, 1.0);
    let out = dir.join("out");
    let json = ok(&[
        "wave",
        line.to_str().expect("utf-8"),
        "--speed-kmh",
        "350",
        "--time-step-s",
        "0.002",
        "--out",
        out.to_str().expect("utf-8"),
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&json).expect("json");
    assert_eq!(v["points"].as_array().expect("points").len(), 2);
    for p in v["points"].as_array().expect("points") {
        assert!(p["l_c_m"].as_f64().expect("L_c") > 0.0);
        assert!(p["f_c_hz"].as_f64().expect("f_c") > 0.0);
    }
    assert_eq!(v["intervals"]["rows"].as_array().expect("rows").len(), 12);
    for f in [
        "report.json",
        "uplift_field.csv",
        "uplift_contour.png",
        "observation.csv",
        "stages_support.png",
        "stages_midspan.png",
        "passage_support.png",
        "passage_midspan.png",
        "spectrum.png",
        "spectrum_support.csv",
        "spectrum_midspan.csv",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sharded_sweep_merges_to_the_unsharded_sweep_byte_for_byte() {
    let dir = scratch("sweep");
    let run = small_run(&dir);
    let run = run.to_str().expect("utf-8 path");
    let d = |s: &str| dir.join(s).to_str().expect("utf-8").to_owned();
    let sweep = [
        "sweep",
        run,
        "--spacing-m",
        "20:60:20",
        "--speed-kmh",
        "300,350",
    ];
    ok(&[&sweep[..], &["--out", &d("whole")]].concat());
    for shard in ["1/3", "2/3", "3/3"] {
        ok(&[&sweep[..], &["--out", &d("shards"), "--shard", shard]].concat());
    }
    ok(&[
        "sweep-merge",
        &d("shards/shard-3-of-3.json"),
        &d("shards/shard-1-of-3.json"),
        &d("shards/shard-2-of-3.json"),
        "-o",
        &d("merged/sweep.csv"),
        "--plots",
        &d("merged"),
    ]);
    let read = |p: &str| std::fs::read(dir.join(p)).expect(p);
    let whole = read("whole/sweep.csv");
    assert_eq!(whole, read("merged/sweep.csv"), "CSV differs");
    assert_eq!(
        read("whole/sweep.json"),
        read("merged/sweep.json"),
        "JSON differs"
    );
    let csv = text(&whole);
    let mut lines = csv.lines();
    let header = lines.next().expect("header");
    assert!(
        header.starts_with(
            "speed_kmh,case,speed_mps,spacing_m,pantograph,behind_leading_m,mean_n,std_n"
        ),
        "{header}"
    );
    // 2 speeds × 3 spacings × 2 pantographs.
    assert_eq!(lines.count(), 12);
    for png in [
        "sigma_vs_spacing_300kmh.png",
        "sigma_vs_spacing_350kmh.png",
        "sigma_map.png",
    ] {
        assert!(dir.join("whole").join(png).is_file(), "{png}");
        assert!(dir.join("merged").join(png).is_file(), "{png}");
    }
    // The output may not replace a shard, by its CSV name or by the JSON written next to it,
    // and a .json name would have the JSON overwrite the CSV.
    let shard_1 = read("shards/shard-1-of-3.json");
    let all = [
        d("shards/shard-1-of-3.json"),
        d("shards/shard-2-of-3.json"),
        d("shards/shard-3-of-3.json"),
    ];
    for (output, expected) in [
        (
            d("shards/shard-1-of-3.json"),
            "expected the CSV table's name",
        ),
        (d("shards/shard-1-of-3.csv"), "that is the input"),
        (d("merged/other.json"), "expected the CSV table's name"),
    ] {
        let out = catenary(
            &[
                &["sweep-merge"][..],
                &all.iter().map(String::as_str).collect::<Vec<_>>(),
                &["-o", &output],
            ]
            .concat(),
        );
        assert!(!out.status.success(), "-o {output}");
        assert!(
            text(&out.stderr).contains(expected),
            "-o {output}: {}",
            text(&out.stderr)
        );
    }
    assert_eq!(
        read("shards/shard-1-of-3.json"),
        shard_1,
        "a shard was touched"
    );
    // An incomplete set of shards is refused.
    let out = catenary(&[
        "sweep-merge",
        &d("shards/shard-1-of-3.json"),
        "-o",
        &d("bad.csv"),
    ]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("shards missing: [2, 3] of 3")
            && err.contains("given: ")
            && err.contains("shard-1-of-3.json = 1/3"),
        "{err}"
    );
    // A shard given twice is named by its file.
    let out = catenary(&[
        "sweep-merge",
        &d("shards/shard-1-of-3.json"),
        &d("shards/shard-2-of-3.json"),
        &d("shards/shard-2-of-3.json"),
        "-o",
        &d("bad.csv"),
    ]);
    let err = text(&out.stderr);
    assert!(
        !out.status.success()
            && err.contains("shard-2-of-3.json, ")
            && err.contains("shard 2/3 is given twice"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `sweep --model modal` runs the cases on the reduced model and says so in its plan; the
/// σ stays within 3 % of the full model's (1.4 % measured at 80 Hz); shards of the two models never
/// merge.
#[test]
fn a_modal_sweep_records_its_model_and_does_not_merge_with_a_full_one() {
    let dir = scratch("sweep_modal");
    let run = small_run(&dir);
    let run = run.to_str().expect("utf-8 path");
    let d = |s: &str| dir.join(s).to_str().expect("utf-8").to_owned();
    let sweep = ["sweep", run, "--spacing-m", "20:40:20", "--no-wave"];
    let modal = ["--model", "modal", "--max-hz", "80"];
    ok(&[&sweep[..], &["--out", &d("full")]].concat());
    ok(&[&sweep[..], &modal[..], &["--out", &d("modal")]].concat());
    let json = |p: &str| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(dir.join(p)).expect(p)).expect(p)
    };
    let (full, reduced) = (json("full/sweep.json"), json("modal/sweep.json"));
    assert_eq!(full["plan"]["model"]["kind"], "full", "{}", full["plan"]);
    let m = &reduced["plan"]["model"];
    assert_eq!(m["kind"], "modal", "{m}");
    assert_eq!(m["max_hz"], 80.0, "{m}");
    assert!(m["eigenmodes"].as_u64().unwrap() > 0 && m["pseudo_modes"].as_u64().unwrap() > 0);
    let rows = |v: &serde_json::Value| v["rows"].as_array().expect("rows").clone();
    let (fr, mr) = (rows(&full), rows(&reduced));
    assert_eq!(fr.len(), 4);
    assert_eq!(mr.len(), 4);
    for (f, m) in fr.iter().zip(&mr) {
        let (a, b) = (m["std_n"].as_f64().unwrap(), f["std_n"].as_f64().unwrap());
        println!("sigma modal {a:.3} N, full {b:.3} N");
        assert!(
            a != b && ((a - b) / b).abs() < 0.03,
            "sigma modal {a} N, full {b} N"
        );
    }
    ok(&[&sweep[..], &["--out", &d("shards"), "--shard", "1/2"]].concat());
    ok(&[
        &sweep[..],
        &modal[..],
        &["--out", &d("shards"), "--shard", "2/2"],
    ]
    .concat());
    let out = catenary(&[
        "sweep-merge",
        &d("shards/shard-1-of-2.json"),
        &d("shards/shard-2-of-2.json"),
        "-o",
        &d("bad.csv"),
    ]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("the model differs"),
        "{}",
        text(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_range_and_shard_arguments_are_explained() {
    let dir = scratch("args");
    let run = small_run(&dir);
    let run = run.to_str().expect("utf-8 path");
    for (args, expected) in [
        (
            vec!["--spacing-m", "20:60"],
            "expected START:END:STEP in metres",
        ),
        (
            vec!["--spacing-m", "60:20:5"],
            "END must not be below START",
        ),
        (vec!["--spacing-m", "20:60:0"], "STEP must be positive"),
        (
            vec!["--spacing-m", "20:60:20", "--speed-kmh", "300,300"],
            "--speed-kmh: 300.0 km/h is given twice",
        ),
        (
            vec!["--spacing-m", "20:60:20", "--f-c-hz", "0", "--l-c-m", "4"],
            "--f-c-hz 0: expected a frequency > 0 Hz",
        ),
        (
            vec!["--spacing-m", "20:60:20", "--f-c-hz", "2", "--l-c-m", "NaN"],
            "--l-c-m NaN: expected a length >= 0 m",
        ),
        (
            vec!["--spacing-m", "20:60:x"],
            "STEP `x` is not a finite number",
        ),
        (
            vec!["--spacing-m", "20:60:20", "--shard", "3/2"],
            "i must be between 1 and n",
        ),
        (
            vec!["--spacing-m", "20:60:20", "--shard", "2"],
            "expected i/n with 1 <= i <= n",
        ),
        (
            vec!["--spacing-m", "20:60:20", "--shard", "1/0"],
            "n must be at least 1",
        ),
    ] {
        let out = catenary(&[&["sweep", run][..], &args].concat());
        assert!(!out.status.success(), "{args:?} should fail");
        let err = text(&out.stderr);
        assert!(err.contains(expected), "{args:?}: {err}");
    }
    // A spacing that would run the leading pantograph off the line is refused before running,
    // naming the options whose value it is.
    let out = catenary(&["sweep", run, "--spacing-m", "120:400:20", "--no-wave"]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("--spacing-m / --speed-kmh: case 0 (350 km/h, spacing 120 m)")
            && err.contains("leading pantograph to stay on the line"),
        "{err}"
    );
    // So is one that would start the leading pantograph inside the section (150 m here).
    let out = catenary(&["sweep", run, "--spacing-m", "20:400:20", "--no-wave"]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("spacing 100 m")
            && err.contains("expected every pantograph to start before the section (150.0 m)"),
        "{err}"
    );
    // A spacing of zero would put both heads on one point: refused before running, too.
    let out = catenary(&["sweep", run, "--spacing-m", "0:40:20", "--no-wave"]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("spacing 0 m") && err.contains("pantographs[1].behind_leading_m"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn intervals_calculator_prints_the_three_formulas() {
    let line = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/lines/beijing-tianjin.toml");
    let line = line.to_str().expect("utf-8");
    let json = ok(&[
        "intervals",
        line,
        "--speed-kmh",
        "350",
        "--f-c-hz",
        "2.5",
        "--l-c-m",
        "40",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&json).expect("json");
    let rows = v["table"]["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 12);
    // Hand values of src/method/intervals.rs: Zhang k = 1 optimal 92.318 m, Xu k = 1 bad 78.889 m.
    let opt = rows[0]["optimal_m"].as_f64().expect("number");
    assert!((opt - 92.318).abs() < 1e-3, "{opt}");
    let xu = rows
        .iter()
        .find(|r| r["formula"] == "XuSongLiu")
        .expect("xu");
    assert!((xu["bad_m"].as_f64().expect("number") - 78.889).abs() < 1e-3);
    // From f_c and L_c alone: only Xu–Song–Liu.
    let table = ok(&[
        "intervals",
        "--speed-kmh",
        "350",
        "--f-c-hz",
        "2.5",
        "--l-c-m",
        "40",
    ]);
    assert!(
        table.contains("Xu-Song-Liu") && !table.contains("Zhang et al. 2011  1"),
        "{table}"
    );
    // From tension and density: Zhang and Liu.
    let table = ok(&[
        "intervals",
        "--speed-kmh",
        "350",
        "--span-m",
        "50",
        "--tension-n",
        "27000",
        "--line-density-kg-per-m",
        "1.082",
        "--k-max",
        "2",
    ]);
    assert!(
        table.contains("Liu et al. 2016") && table.contains("153.9"),
        "{table}"
    );
    let out = catenary(&["intervals", "--speed-kmh", "350", "--span-m", "50"]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("no wave speed"));
}

#[test]
fn study_all_plans_every_study_and_runs_a_chosen_one() {
    // The plan: every study of docs/studies.md with the documented commands.
    let plan = ok(&["study", "all", "--dry-run", "--out", "docs/studies"]);
    for (study, command) in [
        (
            "wave",
            "catenary wave configs/lines/beijing-tianjin.toml --speed-kmh 350",
        ),
        (
            "intervals",
            "catenary intervals configs/lines/beijing-tianjin.toml",
        ),
        (
            "modes",
            "catenary modes configs/lines/beijing-tianjin.toml --max-hz 60",
        ),
        (
            "sweep",
            "--spacing-m 95:320:5 --out docs/studies/sweep-bt350",
        ),
        (
            "damper",
            "catenary damper-study configs/runs/beijing-tianjin-double-350.toml",
        ),
        (
            "european",
            "sweep configs/runs/en50318-22span-double-320.toml --spacing-m 130:250:5",
        ),
        ("speed", "--speed-kmh 300,320,340,360,380"),
    ] {
        assert!(
            plan.lines()
                .any(|l| l.starts_with(&format!("[{study}]")) && l.contains(command)),
            "{study}: `{command}` not in the plan:\n{plan}"
        );
    }
    assert_eq!(
        plan.lines()
            .filter(|l| l.starts_with("[speed] catenary wave"))
            .count(),
        5
    );
    // A chosen study runs and is summarised.
    let dir = scratch("study");
    let out = dir.join("studies");
    let table = ok(&["study", "intervals", "--out", out.to_str().expect("utf-8")]);
    assert!(table.contains("| intervals |"), "{table}");
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("intervals-bt350.json")).expect("intervals file"),
    )
    .expect("the intervals study writes JSON");
    assert!(json["inputs"]["speed_mps"].as_f64().expect("speed") > 97.0);
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("study-summary.json")).expect("summary"),
    )
    .expect("summary JSON");
    assert_eq!(summary[0]["exit_code"], 0);
    // An unknown study is refused with the list.
    let bad = catenary(&["study", "wave", "sweeps", "--dry-run"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(text(&bad.stderr).contains("study `sweeps`: expected `all` or one of"));
}

#[test]
fn speed_errors_name_the_option_in_km_per_h() {
    let dir = scratch("speed-errors");
    let line = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/lines/en50318-2018.toml");
    let line = line.to_str().expect("utf-8");
    let out_dir = dir.join("wave");
    let out_dir = out_dir.to_str().expect("utf-8");
    let run = small_run(&dir);
    let run = run.to_str().expect("utf-8 path");
    let wave =
        |speed_arg: &'static str| vec!["wave", line, speed_arg, "--out", out_dir, "--no-modes"];
    for (args, expected) in [
        (
            wave("--speed-kmh=-10"),
            "--speed-kmh -10: expected a speed above 0 km/h",
        ),
        (
            wave("--speed-kmh=NaN"),
            "--speed-kmh NaN: expected a speed above 0 km/h",
        ),
        (
            wave("--speed-kmh=2000"),
            "--speed-kmh 2000: expected a speed below the contact wire's wave speed, 459.565 \
             km/h (127.657 m/s); the method needs waves ahead of the force",
        ),
        (
            vec!["intervals", line, "--speed-kmh", "0"],
            "--speed-kmh 0: expected a speed above 0 km/h",
        ),
        (
            vec!["intervals", line, "--speed-kmh", "2000"],
            "--speed-kmh 2000: expected a speed below the contact wire's wave speed, 459.565 \
             km/h (127.657 m/s)",
        ),
        (
            vec![
                "intervals",
                "--speed-kmh",
                "300",
                "--f-c-hz",
                "0",
                "--l-c-m",
                "3",
            ],
            "--f-c-hz 0: expected a post-passage frequency between 0.01 and 1000 Hz",
        ),
        (
            vec![
                "intervals",
                "--speed-kmh",
                "300",
                "--f-c-hz",
                "1e-300",
                "--l-c-m",
                "3",
            ],
            "--f-c-hz 1e-300: expected a post-passage frequency between 0.01 and 1000 Hz",
        ),
        (
            vec!["intervals", line, "--speed-kmh", "300", "--span-m", "1e300"],
            "--span-m 1e300: expected a span length between",
        ),
        (
            vec![
                "intervals",
                "--speed-kmh",
                "300",
                "--span-m",
                "50",
                "--tension-n=-5",
                "--line-density-kg-per-m",
                "1",
            ],
            "--tension-n -5: expected a wire tension between 1 and 1e6 N",
        ),
        (
            vec!["intervals", line, "--speed-kmh", "300", "--k-max", "0"],
            "--k-max 0: expected 1 to 10000",
        ),
        (
            vec![
                "sweep",
                run,
                "--spacing-m",
                "20:60:20",
                "--speed-kmh",
                "2000",
                "--no-wave",
            ],
            "--speed-kmh 2000: expected a speed above 0 and below the contact wire's wave speed",
        ),
    ] {
        let out = catenary(&args);
        assert!(!out.status.success(), "{args:?} should fail");
        let err = text(&out.stderr);
        assert!(err.contains(expected), "{args:?}: {err}");
        // Neither the SI name nor a converted value with all its digits.
        assert!(
            !err.contains("speed_mps") && !err.contains("555.555") && !err.contains("2.777"),
            "{args:?}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The wave command refuses settings the analysis cannot use before the moving-force run,
/// naming the option (they used to fail after the run, naming an internal record).
#[test]
fn wave_settings_the_analysis_cannot_use_are_refused_naming_the_option() {
    let dir = scratch("wave-options");
    let line = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/lines/en50318-2018.toml");
    let line = line.to_str().expect("utf-8");
    let out_dir = dir.join("wave");
    let out_dir = out_dir.to_str().expect("utf-8");
    for (extra, expected) in [
        (
            &["--force-n", "0"][..],
            "--force-n 0: expected an upward force, finite and positive",
        ),
        (
            &["--force-n=-150"][..],
            "--force-n -150: expected an upward force",
        ),
        (
            &["--time-step-s", "1e6"][..],
            "--time-step-s 1e6: expected at most 0.01 s",
        ),
        (
            &["--start-m", "1040"][..],
            "--start-m 1040: expected a position at least half a span before the observation support",
        ),
        (&["--k-max", "0"][..], "--k-max 0: expected 1 to 10000"),
        (
            &["--lowpass-cutoff-hz", "1e9"][..],
            "--lowpass-cutoff-hz 1e9: expected below the record's Nyquist frequency, 1000 Hz",
        ),
        (
            &["--element-length-m", "1e6"][..],
            "--element-length-m 1e6: expected an element length between 0.001 and 10 m",
        ),
    ] {
        let args = [
            &[
                "wave",
                line,
                "--speed-kmh",
                "300",
                "--out",
                out_dir,
                "--no-modes",
            ][..],
            extra,
        ]
        .concat();
        let out = catenary(&args);
        assert!(!out.status.success(), "{extra:?} was accepted");
        let err = text(&out.stderr);
        assert!(err.contains(expected), "{extra:?}: {err}");
        // Refused, not run: the run takes tens of seconds on this line.
        assert!(
            !std::path::Path::new(out_dir).join("report.json").exists(),
            "{extra:?} wrote a report"
        );
    }
}
