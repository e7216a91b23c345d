//! Unit tests of the step's set-up tables.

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
    let mut max_slack = 0;
    for step in 0..2500 {
        tabled.step().unwrap();
        untabled.step().unwrap();
        max_slack = max_slack.max(tabled.slack_count());
        for i in 0..2 {
            assert_eq!(
                tabled.contact_force_n(i).to_bits(),
                untabled.contact_force_n(i).to_bits(),
                "step {step}, pantograph {i}"
            );
        }
    }
    assert!(
        max_slack >= 2,
        "several droppers slack at once ({max_slack})"
    );
}
