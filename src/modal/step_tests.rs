//! Unit tests of the step's caches and screens: each must change nothing but the cost.

use super::ModalStepper;
use crate::modal::short_case::short_double_case;

/// The dropper–dropper table is a cache: with no table at all (every pair computed when
/// needed) the run is the same bit for bit, on a case with several droppers slack at once.
#[test]
fn the_dropper_pair_table_changes_nothing_but_the_cost() {
    let case = short_double_case();
    let (model, settings, starts) = (&case.model, case.settings, &case.starts);
    let mut tabled = ModalStepper::new(model, starts, &[], settings).unwrap();
    let mut untabled = ModalStepper::new(model, starts, &[], settings).unwrap();
    untabled.build_pair_table(-1.0);
    assert!(untabled.pair_val.is_empty());
    assert!(tabled.pair_val.len() > model.droppers.len());
    let max_slack = run_side_by_side(&mut tabled, &mut untabled, 2500);
    assert!(
        max_slack >= 2,
        "several droppers slack at once ({max_slack})"
    );
}

/// The screens of the dropper checks change nothing but the cost: a run with every check
/// exact is the same bit for bit, with the droppers sharing one damping ratio (the fused
/// z = q + (c/k)·q̇ check: drift and single-precision screens) and with per-dropper ratios
/// (q and q̇ screened separately in single precision).
#[test]
fn the_dropper_check_screens_change_nothing_but_the_cost() {
    let case = short_double_case();
    let mut mixed = case.model.clone();
    for (i, d) in mixed.droppers.iter_mut().enumerate() {
        d.damping_n_s_per_m *= 1.0 + 0.5 * (i % 3) as f64;
    }
    for (model, fused) in [(&case.model, true), (&mixed, false)] {
        let (settings, starts) = (case.settings, &case.starts);
        let mut screened = ModalStepper::new(model, starts, &[], settings).unwrap();
        let mut exact = ModalStepper::new(model, starts, &[], settings).unwrap();
        assert_eq!(screened.dropper_ratio_s.is_some(), fused);
        exact.checks.enabled = false;
        let max_slack = run_side_by_side(&mut screened, &mut exact, 2500);
        let (s, e) = (screened.counters(), exact.counters());
        assert!(
            max_slack >= 2,
            "several droppers slack at once ({max_slack})"
        );
        assert_eq!(e.drift_checks + e.single_checks, 0);
        let all = s.drift_checks + s.single_checks + s.exact_checks;
        assert_eq!(all, e.exact_checks);
        // The screens decide nearly every check; some land inside their bounds.
        assert!(s.exact_checks * 20 < all, "fused {fused}: {s:?}");
        if fused {
            // A third on this short line (58 % on the full EN 50318 line).
            assert!(s.drift_checks * 5 > all, "{s:?}");
        } else {
            assert_eq!(s.drift_checks, 0);
        }
    }
}

/// Steps two steppers of one model side by side, asserting that their contact forces agree
/// bit for bit and their droppers' slack states at every step; returns the most droppers
/// slack at once.
fn run_side_by_side(a: &mut ModalStepper, b: &mut ModalStepper, steps: usize) -> usize {
    let mut max_slack = 0;
    for step in 0..steps {
        a.step().unwrap();
        b.step().unwrap();
        max_slack = max_slack.max(a.slack_count());
        for i in 0..a.pantograph_count() {
            assert_eq!(
                a.contact_force_n(i).to_bits(),
                b.contact_force_n(i).to_bits(),
                "step {step}, pantograph {i}"
            );
        }
        for d in 0..a.model().droppers.len() {
            assert_eq!(
                a.dropper_slack(d),
                b.dropper_slack(d),
                "step {step}, dropper {d}"
            );
        }
    }
    max_slack
}
