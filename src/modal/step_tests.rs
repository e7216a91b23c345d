//! Unit tests of the step's set-up tables.

use super::{ModalSettings, ModalStepper};
use crate::dynamics::Newmark;
use crate::modal::reduce;
use crate::reference::en50318;

/// The dropper–dropper table is a cache: with no table at all (every pair computed when
/// needed) the run is the same bit for bit, on a case with several droppers slack at once.
#[test]
fn the_dropper_pair_table_changes_nothing_but_the_cost() {
    let mut line = en50318::line().unwrap();
    line.span_lengths_m = vec![55.0; 4];
    line.element_length_m = 1.0;
    let model = reduce(&line, 40.0).unwrap();
    let run = en50318::case("double_320").unwrap();
    let dt = run.time_step_s;
    let p = run.pantographs[0].0.clone();
    let settings =
        ModalSettings::for_run(run.speed_mps, dt, 55.0, Newmark::average_acceleration(dt));
    let starts = [(p.clone(), 60.0), (p, 10.0)];
    let mut tabled = ModalStepper::new(&model, &starts, &[], settings).unwrap();
    let mut untabled = ModalStepper::new(&model, &starts, &[], settings).unwrap();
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
