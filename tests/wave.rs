//! The single-moving-force wave analysis (method.md §4) on a short Beijing–Tianjin line: finite
//! `L_c` and `f_c` at both observation points, and the physics the method rests on.

use catenary::method::intervals::Formula;
use catenary::method::passage::PassageSettings;
use catenary::method::wave::{
    DEFAULT_FORCE_N, WaveSettings, analyse_record, observation_points, run,
};
use catenary::spec::LineSpec;
use catenary::statics::prepare;
use std::path::Path;

/// 14 spans of the Beijing–Tianjin line, 0.5 m elements, 1 ms steps: about 3 s at opt-level 3.
fn short_line() -> catenary::model::Line {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/lines/beijing-tianjin.toml");
    LineSpec::load(&path)
        .expect("line")
        .with_span_count(14)
        .with_element_length(0.5)
}

#[test]
fn moving_force_gives_passing_stage_and_post_passage_frequency() {
    let line = short_line();
    let prepared = prepare(&line).expect("prepare");
    let speed_mps = 350.0 / 3.6;
    let settings = WaveSettings::for_line(&line, speed_mps, DEFAULT_FORCE_N, 1e-3).expect("set");
    assert_eq!((settings.start_x_m, settings.end_x_m), (50.0, 650.0));
    let record = run(&prepared.structure, &line, &settings, &mut |_| {}).expect("run");
    let [(_, support_m), (_, mid_m)] = observation_points(&line);
    assert_eq!((support_m, mid_m), (350.0, 375.0));
    let analysis =
        analyse_record(&record, &line, &PassageSettings::default(), 4).expect("analysis");

    let span_m = 50.0;
    // Fundamental span frequency of the contact wire as a string, c/(2L) = 158/(2·50) = 1.58 Hz.
    let span_hz = line.contact.wave_speed_mps() / (2.0 * span_m);
    for p in &analysis.points {
        let r = &p.report;
        assert!(
            r.l_c_m.is_finite() && r.f_c_hz.is_finite(),
            "{}: {r:?}",
            p.name
        );
        // The passing stage is the local event of the force crossing the point: it brackets the
        // passage (velocity maximum as the force approaches, minimum as it has passed) and is
        // shorter than two spans of travel.
        assert!(
            r.t_max_s <= r.pass_time_s + 1e-3,
            "{}: t_max {}",
            p.name,
            r.t_max_s
        );
        assert!(
            r.t_min_s >= r.pass_time_s - 1e-3,
            "{}: t_min {}",
            p.name,
            r.t_min_s
        );
        assert!(
            r.l_c_m > 0.0 && r.l_c_m < 2.0 * span_m,
            "{}: L_c {} m",
            p.name,
            r.l_c_m
        );
        // f_c is a natural frequency of the catenary (method.md §4.6): the low modes of a chain
        // catenary are the spans' string modes near c/(2L); the dropper-passing frequency
        // v/(10 m) = 9.7 Hz must not be picked.
        assert!(
            r.f_c_hz > 0.5 * span_hz && r.f_c_hz < 4.0 * span_hz,
            "{}: f_c {} Hz outside {}..{} Hz",
            p.name,
            r.f_c_hz,
            0.5 * span_hz,
            4.0 * span_hz
        );
        // The force pushes the wire up: the largest uplift is near the passage.
        assert!(r.peak_uplift_m > 0.0);
        assert!((r.peak_uplift_time_s - r.pass_time_s).abs() < span_m / speed_mps);
    }
    // ... and not only near one: f_c is within one bin of the post-passage spectrum of a
    // natural frequency of this line (its eigenvalues, droppers taut).
    let modes = catenary::modal::line_modes::line_modes(&prepared.structure, 4.0 * span_hz)
        .expect("modes below 4 c/(2L)");
    for p in &analysis.points {
        let r = &p.report;
        let bin_hz = 1.0 / (r.spectrum_window.end_s - r.spectrum_window.start_s);
        let nearest = modes
            .omega2
            .iter()
            .map(|w2| w2.sqrt() / (2.0 * std::f64::consts::PI))
            .fold(f64::INFINITY, |d, f| d.min((f - r.f_c_hz).abs()));
        eprintln!(
            "{}: f_c {} Hz, nearest mode {nearest} Hz away, bin {bin_hz} Hz",
            p.name, r.f_c_hz
        );
        assert!(
            nearest < bin_hz,
            "{}: f_c {} Hz is {nearest} Hz from the nearest natural frequency (bin {bin_hz} Hz)",
            p.name,
            r.f_c_hz
        );
    }
    // Robust to the choice of observation point (issue 4): the passing stage is the drop
    // through the passage at both points, so their L_c agree.
    let (support, mid) = (&analysis.points[0].report, &analysis.points[1].report);
    eprintln!("L_c support {} m, mid-span {} m", support.l_c_m, mid.l_c_m);
    assert!(
        (support.l_c_m - mid.l_c_m).abs() < 0.5 * support.l_c_m.min(mid.l_c_m),
        "L_c {} m at the support, {} m at mid-span",
        support.l_c_m,
        mid.l_c_m
    );
    assert_eq!(analysis.table.rows.len(), 12, "three formulas, k = 1..4");
    assert_eq!(analysis.table.rows_for(Formula::XuSongLiu).count(), 4);
    // The method's reading: L_c at the support, f_c at mid-span.
    assert_eq!(analysis.inputs.l_c_m, Some(analysis.points[0].report.l_c_m));
    assert_eq!(
        analysis.inputs.f_c_hz,
        Some(analysis.points[1].report.f_c_hz)
    );

    // Doppler (method.md §2): the wave behind the force is much stronger than the one ahead.
    // At the last field sample, compare the largest |uplift| more than a span ahead of the
    // force with the largest more than a span behind it (and past the first span).
    let nx = record.field_x_m.len();
    let last = record.field_time_s.len() - 1;
    let x_force = settings.start_x_m + speed_mps * record.field_time_s[last];
    let row = &record.field_uplift_m[last * nx..(last + 1) * nx];
    let max_where = |keep: &dyn Fn(f64) -> bool| {
        record
            .field_x_m
            .iter()
            .zip(row)
            .filter(|(x, _)| keep(**x))
            .fold(0.0_f64, |m, (_, u)| m.max(u.abs()))
    };
    let ahead = max_where(&|x| x > x_force + span_m);
    let behind = max_where(&|x| x < x_force - span_m && x > span_m);
    assert!(
        ahead < 0.25 * behind,
        "forward wave {ahead:e} m vs backward wave {behind:e} m"
    );
}

#[test]
fn wave_settings_are_checked() {
    let line = short_line().with_span_count(3);
    assert!(WaveSettings::for_line(&line, 90.0, 150.0, 1e-3).is_err());
    let line = short_line();
    let prepared = prepare(&line).expect("prepare");
    let mut settings = WaveSettings::for_line(&line, 90.0, 150.0, 1e-3).expect("settings");
    settings.end_x_m = 1e4;
    let err = run(&prepared.structure, &line, &settings, &mut |_| {}).expect_err("off line");
    assert!(err.to_string().contains("end_x_m"), "{err}");
    // Faster than the contact wire's waves (158 m/s here): refused before running.
    let fast = WaveSettings::for_line(&line, 200.0, 150.0, 1e-3).expect("settings");
    let err = run(&prepared.structure, &line, &fast, &mut |_| {}).expect_err("supercritical");
    assert!(
        err.to_string()
            .contains("below the contact wire's wave speed"),
        "{err}"
    );
}
