//! The EN 50318:2018 double-pantograph reference cases, run in CI.
//!
//! Source of the ranges: shared/reference/en50318-2018.md (the study's Table III, quoting the
//! standard). 16 of the 24 values fall inside their ranges with the documented parameters; the
//! other 8 are KNOWN GAPS, analysed in docs/validation.md and NOT tuned away:
//! - F_m of three pantographs is 0.4–1.1 N below its range: the lower frame's roof spring
//!   (160 N/m, UNCONFIRMED reference height) is preset at each pantograph's static pose at its
//!   start, and the pantographs run on average higher than that, so the spring takes a few
//!   newtons of the uplift;
//! - F_min at 320 km/h and the trailing σ, σ(5–20 Hz), F_max at 275 km/h are outside.
//!
//! The test asserts every in-range value stays in range and every known gap stays within 2 %
//! (or 2 N) of the value documented, so a change of the physics shows up here either way.
//! The same checks run on the default reduced modal model (80 Hz with the dropper
//! pseudo-modes): it must give the full model's verdicts, value for value, and every
//! statistic within the reduced model's documented accuracy of the full model's
//! (docs/validation.md: 2 %, F_min 2.5 %).

use catenary::dynamics::run::{RecordOptions, RunOutcome, simulate};
use catenary::modal::ReducedModel;
use catenary::modal::simulate::{ModalRunOptions, simulate_modal};
use catenary::reference::en50318 as en;
use std::sync::OnceLock;

/// (case, pantograph index, quantity, documented value) of the known gaps.
const KNOWN_GAPS: [(&str, usize, &str, f64); 8] = [
    ("double_275", 0, "F_m", 140.8),
    ("double_275", 1, "sigma", 57.5),
    ("double_275", 1, "sigma(5-20 Hz)", 36.0),
    ("double_275", 1, "F_max", 314.8),
    ("double_320", 0, "F_m", 165.4),
    ("double_320", 0, "F_min", 49.6),
    ("double_320", 1, "F_m", 166.1),
    ("double_320", 1, "F_min", 46.6),
];

/// The full model's outcome of a double case, computed once per test process (the full and
/// the modal tests share it).
fn full(name: &str) -> &'static RunOutcome {
    static CASES: [(&str, OnceLock<RunOutcome>); 2] = [
        ("double_275", OnceLock::new()),
        ("double_320", OnceLock::new()),
    ];
    let (_, cell) = CASES.iter().find(|(c, _)| *c == name).unwrap();
    cell.get_or_init(|| {
        let run = en::case(name).unwrap();
        simulate(&run, RecordOptions { dropper_every: 0 }, &mut |_| {}).unwrap()
    })
}

fn check_case(name: &str) {
    check_outcome(name, full(name), 0.0);
}

/// The default reduced model of the reference line, built once for the modal tests.
fn reduced() -> &'static ReducedModel {
    static MODEL: OnceLock<ReducedModel> = OnceLock::new();
    MODEL.get_or_init(|| {
        let line = en::case("double_320").unwrap().line;
        catenary::modal::reduce(&line, catenary::modal::DEFAULT_MAX_FREQUENCY_HZ).unwrap()
    })
}

fn check_case_modal(name: &str) {
    let run = en::case(name).unwrap();
    let model = reduced();
    assert!(
        model.pseudo_mode_count > 0,
        "the default model is augmented"
    );
    let opts = ModalRunOptions {
        record: RecordOptions { dropper_every: 0 },
        ..ModalRunOptions::default()
    };
    let out = simulate_modal(&run, model, opts, &mut |_| {}).unwrap();
    assert_eq!(out.slack_outside_window, 0);
    // The full model's trailing pantograph at 275 km/h comes within 1.8 N of losing contact
    // (raw force); the modal model loses it for 4 samples (0.035 %; 12 samples without the
    // pseudo-modes). Allow that, not more.
    check_outcome(name, &out.outcome, 0.05);
    // Value for value against the full model: the accuracy docs/validation.md reports for
    // the default model (every statistic within 2 % but F_min, within 2.3 %; 2.5 % allowed).
    let reference = full(name);
    assert_eq!(out.outcome.stats.len(), reference.stats.len());
    let mut report = Vec::new();
    for (m, f) in out.outcome.stats.iter().zip(&reference.stats) {
        let (m, f, p) = (&m.force, &f.force, m.index + 1);
        for (q, modal, full, tolerance) in [
            ("F_m", m.mean_n, f.mean_n, 0.02),
            ("sigma", m.std_n, f.std_n, 0.02),
            ("sigma(0-5 Hz)", m.std_0_5hz_n, f.std_0_5hz_n, 0.02),
            ("sigma(5-20 Hz)", m.std_5_20hz_n, f.std_5_20hz_n, 0.02),
            ("F_max", m.max_n, f.max_n, 0.02),
            ("F_min", m.min_n, f.min_n, 0.025),
        ] {
            let relative = (modal - full) / full;
            if relative.abs() > tolerance {
                report.push(format!(
                    "{name} p{p} {q}: modal {modal:.2} N, full {full:.2} N ({:+.2} %)",
                    100.0 * relative
                ));
            }
        }
    }
    assert!(report.is_empty(), "{}", report.join("\n"));
}

fn check_outcome(name: &str, out: &RunOutcome, max_contact_loss_percent: f64) {
    let (_, ranges) = en::DOUBLE_RANGES.iter().find(|(c, _)| *c == name).unwrap();
    assert_eq!(
        out.stats.len(),
        ranges.len(),
        "{name}: one result per pantograph"
    );
    let mut report = Vec::new();
    for (p, r) in out.stats.iter().zip(ranges) {
        let f = &p.force;
        for (q, v, (lo, hi)) in [
            ("F_m", f.mean_n, r.mean_n),
            ("sigma", f.std_n, r.std_n),
            ("sigma(0-5 Hz)", f.std_0_5hz_n, r.std_0_5hz_n),
            ("sigma(5-20 Hz)", f.std_5_20hz_n, r.std_5_20hz_n),
            ("F_max", f.max_n, r.max_n),
            ("F_min", f.min_n, r.min_n),
        ] {
            let gap = KNOWN_GAPS
                .iter()
                .find(|g| g.0 == name && g.1 == p.index && g.2 == q);
            match gap {
                Some(&(_, _, _, documented)) => {
                    let tol = (0.02 * documented.abs()).max(2.0);
                    if (v - documented).abs() > tol {
                        report.push(format!("{name} p{} {q}: {v:.1} N moved from the documented {documented:.1} N (range {lo}-{hi})", p.index + 1));
                    }
                }
                None => {
                    if !(lo..=hi).contains(&v) {
                        report.push(format!(
                            "{name} p{} {q}: {v:.1} N outside {lo}-{hi}",
                            p.index + 1
                        ));
                    }
                }
            }
        }
        // Physical sanity: no loss of contact in the section (beyond the allowance).
        assert!(
            f.contact_loss_percent <= max_contact_loss_percent + 1e-9,
            "{name} p{}: contact loss {}",
            p.index + 1,
            f.contact_loss_percent
        );
    }
    assert!(report.is_empty(), "{}", report.join("\n"));
}

#[test]
fn en50318_double_pantograph_275_kmh() {
    check_case("double_275");
}

#[test]
fn en50318_double_pantograph_320_kmh() {
    check_case("double_320");
}

#[test]
fn en50318_double_pantograph_cases_on_the_reduced_model() {
    check_case_modal("double_275");
    check_case_modal("double_320");
}
