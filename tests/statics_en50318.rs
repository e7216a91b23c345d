//! Golden tests of the EN 50318:2018 statics: shape finding, dropper forces and lengths,
//! support forces and elasticity of the span in the middle of the reference line.
//!
//! Source of every target: `shared/reference/en50318-2018.md` (and its `…-sources.toml`), as
//! carried in `catenary::reference::en50318`:
//! - pre-sag: a parabola between droppers 1 and 9, 55 mm at mid-span (exact 0, 24.06, 41.25,
//!   51.56, 55.0 mm), i.e. the `presag_m` of `configs/lines/en50318-2018.toml`;
//! - elasticity under 200 N: 0.206, 0.165, 0.273, 0.345, 0.388, 0.400, … mm/N (the study's
//!   "standard values"; the standard's own tables were not available);
//! - nominal dropper lengths: 1.017, 0.896, 0.810, 0.758, 0.741 m (public code, reproduced by an
//!   independent static calculation to 0.6 mm);
//! - dropper tensions: the reference's own calculation (inner droppers ≈ 51.5 N, end droppers
//!   191.4 N), which the nominal lengths come from.

use catenary::fem::Dof;
use catenary::model::{GRAVITY_MPS2, Line};
use catenary::reference::en50318 as en;
use catenary::statics::{StaticReport, analyse, prepare, solve_static};
use std::sync::OnceLock;

/// The reference line as shipped (20 spans).
fn line() -> Line {
    en::line().expect("built-in EN 50318 line")
}

/// The report under the standard's 200 N test force, computed once for all tests.
fn report() -> &'static StaticReport {
    static REPORT: OnceLock<StaticReport> = OnceLock::new();
    REPORT.get_or_init(|| analyse(&line(), 200.0).expect("static analysis"))
}

fn mm(m: f64) -> f64 {
    m * 1e3
}

#[test]
fn evaluation_points_are_the_eleven_of_the_standard() {
    let labels: Vec<&str> = report().points.iter().map(|p| p.label.as_str()).collect();
    assert_eq!(labels, en::STATIC_POINTS);
    assert_eq!(report().droppers.len(), 9);
    assert_eq!(report().evaluated_span, 10, "middle span of 20");
}

/// The linear model (every dropper able to push) meets the study's elasticity targets within
/// the project's 3 % criterion (`en::ELASTICITY_TOLERANCE_REL`) at all 11 points.
#[test]
fn linear_elasticity_within_3_percent_of_targets() {
    let mut worst: f64 = 0.0;
    for (p, target) in report().points.iter().zip(en::ELASTICITY_MM_PER_N) {
        let value = mm(p.linear_elasticity_m_per_n);
        let rel = (value - target) / target;
        worst = worst.max(rel.abs());
        assert!(
            rel.abs() < en::ELASTICITY_TOLERANCE_REL,
            "{}: {value:.4} mm/N vs {target} mm/N ({:+.2} %)",
            p.label,
            100.0 * rel
        );
    }
    eprintln!("worst linear elasticity error {:.2} %", 100.0 * worst);
}

/// Shape finding prescribes the design heights at the droppers: the pre-sag is reproduced
/// exactly (to 0.01 mm) at all nine.
#[test]
fn design_presag_reproduced_at_the_droppers() {
    let line = line();
    let droppers = &report().points[1..10];
    for (p, design) in droppers.iter().zip(&line.dropper_presag_m) {
        assert!(
            (mm(p.presag_m) - mm(*design)).abs() < 0.01,
            "{}: {:.4} mm vs design {:.4} mm",
            p.label,
            mm(p.presag_m),
            mm(*design)
        );
        assert!((p.design_presag_m - design).abs() < 1e-12);
    }
    // And the design values are the standard's rounded ones to 0.5 mm.
    for (p, target) in droppers.iter().zip(&en::PRESAG_MM[1..10]) {
        assert!((mm(p.presag_m) - target).abs() < 0.5, "{}", p.label);
    }
}

/// Dropper tensions against the reference's own calculation: inner droppers ≈ 51.5 N (± 1 N),
/// end droppers 191.4 N (± 2 %: they carry the 9 m of contact wire out to the support, since
/// the steady arm takes no static load). Symmetric about mid-span.
#[test]
fn dropper_tensions_match_the_reference_calculation() {
    let d = &report().droppers;
    for i in [0, 8] {
        let t = d[i].tension_n;
        assert!(
            (t - 191.4).abs() / 191.4 < 0.02,
            "dropper {}: {t:.2} N",
            i + 1
        );
    }
    for (i, dropper) in d.iter().enumerate().take(8).skip(1) {
        let t = dropper.tension_n;
        assert!((t - 51.5).abs() < 1.0, "dropper {}: {t:.2} N", i + 1);
    }
    for i in 0..9 {
        assert!(
            (d[i].tension_n - d[8 - i].tension_n).abs() < 1e-6,
            "asymmetric at dropper {}",
            i + 1
        );
    }
}

/// Dropper lengths 3.5–4.5 mm longer than the nominal ones (measured 3.9–4.2 mm): our messenger
/// carries its bending stiffness (EI = 131.7 N·m²), which the nominal (cable) calculation did
/// not, so the messenger sags less between its supports; the difference is in the model, not in
/// the shape-finding.
#[test]
fn dropper_lengths_4_mm_longer_than_nominal() {
    for (d, nominal) in report().droppers.iter().zip(en::NOMINAL_DROPPER_LENGTHS_M) {
        let diff = mm(d.length_m - nominal);
        assert!(
            (3.5..4.5).contains(&diff),
            "dropper {}: {:.4} m vs {nominal} m ({diff:+.2} mm)",
            d.index + 1,
            d.length_m
        );
    }
}

/// The nominal lengths are those of a messenger without bending stiffness: with EI = 0 the
/// lengths come within 1.5 mm (most of the 4 mm above is the bending stiffness, not an error).
#[test]
fn dropper_lengths_without_messenger_bending_are_closer_to_nominal() {
    let mut cable = line();
    cable.messenger.bending_stiffness_n_m2 = 0.0;
    let p = prepare(&cable).expect("prepare");
    let span = cable.middle_span();
    let droppers = &p.state.droppers[9 * span..9 * span + 9];
    let with_ei = &report().droppers;
    for ((d, e), nominal) in droppers
        .iter()
        .zip(with_ei)
        .zip(en::NOMINAL_DROPPER_LENGTHS_M)
    {
        let cable_diff = (d.length_m - nominal).abs();
        let beam_diff = (e.length_m - nominal).abs();
        assert!(
            cable_diff < beam_diff,
            "dropper {}: {cable_diff} vs {beam_diff}",
            d.index + 1
        );
        // Measured: 1.0–1.5 mm with EI = 0, against 3.9–4.2 mm with it.
        assert!(
            mm(cable_diff) < 2.0 && mm(beam_diff - cable_diff) > 2.0,
            "dropper {}: {:.2} mm without bending stiffness, {:.2} mm with",
            d.index + 1,
            mm(cable_diff),
            mm(beam_diff)
        );
    }
}

/// Far from the ends, each messenger support carries one span's weight of everything: both
/// wires, the clamps and the droppers (the steady arm carries no static load).
#[test]
fn messenger_support_carries_one_span_of_weight() {
    let line = line();
    let r = report();
    let span = line.span_lengths_m[0];
    let wires = (line.contact.line_density_kg_per_m + line.messenger.line_density_kg_per_m) * span;
    let clamps = 9.0 * (line.clamp_mass_contact_kg + line.clamp_mass_messenger_kg);
    let droppers: f64 = r.droppers.iter().map(|d| d.mass_kg).sum();
    let weight = (wires + clamps + droppers) * GRAVITY_MPS2;
    let force = r.messenger_support_force_n;
    assert!(
        (force - weight).abs() / weight < 1e-3,
        "support {force:.2} N vs weight {weight:.2} N"
    );
    assert_eq!(r.steady_arm_force_n, 0.0);
}

/// Regression snapshot of the tension-only (nonlinear) elasticity under 200 N [mm/N].
///
/// KNOWN GAP, documented rather than hidden: the standard's targets are met by the LINEAR model
/// (see above), but with tension-only droppers the dropper next to the force goes slack (it
/// would have to push: its static tension ≈ 51.5 N is less than the share of 200 N it takes),
/// and the elasticity is 4–6 % high at droppers 2–8 (measured: +5.56 % at droppers 2 and 8,
/// +4.16 % at 3 and 7, +3.75 % at 4 and 6, +4.24 % at mid-span). At the
/// supports and droppers 1 and 9, whose droppers carry 191 N, nothing slackens and both
/// models agree. Update these values only with an explanation of what changed.
/// Updated for the 0.25 m default element length (was 0.5 m: 0.204111, 0.167878, 0.288182,
/// 0.359366, 0.402541, 0.416963; the refinement moved every value by < 0.4 %).
const NONLINEAR_ELASTICITY_MM_PER_N: [f64; 11] = [
    0.204763, 0.168313, 0.288562, 0.359764, 0.402917, 0.417332, 0.402917, 0.359764, 0.288562,
    0.168313, 0.204763,
];

#[test]
fn nonlinear_elasticity_snapshot() {
    let mut failures = Vec::new();
    for ((p, snap), target) in report()
        .points
        .iter()
        .zip(NONLINEAR_ELASTICITY_MM_PER_N)
        .zip(en::ELASTICITY_MM_PER_N)
    {
        let value = mm(p.elasticity_m_per_n);
        eprintln!(
            "{:>22}: nonlinear {value:.6} mm/N (linear {:.6}), target {target}, {:+.2} %, {} slack",
            p.label,
            mm(p.linear_elasticity_m_per_n),
            100.0 * (value - target) / target,
            p.slack_droppers
        );
        if (value - snap).abs() > 1e-4 {
            failures.push(format!(
                "{}: {value:.6} mm/N, snapshot {snap:.6} mm/N",
                p.label
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // The documented gap itself: 3.5–6 % high at droppers 2–8, one dropper slack.
    for (p, target) in report().points[2..9]
        .iter()
        .zip(&en::ELASTICITY_MM_PER_N[2..9])
    {
        let rel = (mm(p.elasticity_m_per_n) - target) / target;
        assert!(
            (0.035..0.06).contains(&rel),
            "{}: {:+.2} %",
            p.label,
            100.0 * rel
        );
        assert_eq!(p.slack_droppers, 1, "{}", p.label);
    }
    for i in [0, 1, 9, 10] {
        let p = &report().points[i];
        assert_eq!(p.slack_droppers, 0, "{}", p.label);
        assert_eq!(
            p.elasticity_m_per_n, p.linear_elasticity_m_per_n,
            "{}",
            p.label
        );
    }
}

/// Uplift and slack droppers of a contact-wire force `force_n` at `station`.
fn uplift_and_slack(p: &catenary::statics::Prepared, station: usize, force_n: f64) -> (f64, usize) {
    let dof = p
        .mesh
        .dof(station, Dof::ContactW)
        .expect("free contact-wire DOF");
    let mut f = vec![0.0; p.structure.dof_count()];
    f[dof] = force_n;
    let sol = solve_static(&p.structure, &f).expect("static solve");
    (sol.u[dof], sol.slack.len())
}

/// More force at mid-span slackens more droppers: none under 100 N (the force spreads over
/// several droppers), then 1, 3 and 5 under 200, 400 and 800 N.
#[test]
fn larger_force_slackens_more_droppers() {
    let line = line();
    let p = prepare(&line).expect("prepare");
    let mid = p.mesh.midspan_stations[line.middle_span()];
    let counts: Vec<usize> = [100.0, 200.0, 400.0, 800.0]
        .iter()
        .map(|&f| uplift_and_slack(&p, mid, f).1)
        .collect();
    assert_eq!(counts, [0, 1, 3, 5]);
}

/// Under 40 N, below every dropper's static tension (≥ 50.7 N), no dropper slackens and the
/// tension-only elasticity equals the linear one.
#[test]
fn small_force_elasticity_equals_linear() {
    let r40 = analyse(&line(), 40.0).expect("static analysis at 40 N");
    let min_tension = r40
        .droppers
        .iter()
        .map(|d| d.tension_n)
        .fold(f64::INFINITY, f64::min);
    assert!(min_tension > 40.0, "{min_tension}");
    for (p, p200) in r40.points.iter().zip(&report().points) {
        assert_eq!(p.slack_droppers, 0, "{}", p.label);
        let rel = (p.elasticity_m_per_n - p.linear_elasticity_m_per_n).abs()
            / p.linear_elasticity_m_per_n;
        assert!(rel < 1e-9, "{}: {rel:e}", p.label);
        // The linear elasticity does not depend on the force.
        let rel = (p.linear_elasticity_m_per_n - p200.linear_elasticity_m_per_n).abs()
            / p.linear_elasticity_m_per_n;
        assert!(rel < 1e-9, "{}: {rel:e}", p.label);
    }
}

/// One or two spans have no span between inner supports: refused with the reason, not with
/// an assembly error about a station.
#[test]
fn the_static_analysis_needs_three_spans() {
    for spans in [1, 2] {
        let err = analyse(&line().with_span_count(spans), 200.0)
            .expect_err("no inner span")
            .to_string();
        assert!(
            err.contains(&format!("`spans` needs at least 3 spans, found {spans}")),
            "{err}"
        );
    }
    assert!(analyse(&line().with_span_count(3), 200.0).is_ok());
}
