//! A small real case for tests: the EN 50318:2018 line shortened to 4 spans of 1 m elements,
//! reduced below 40 Hz, with the double_320 pantographs at 60 m and 10 m. Cheap to build (well
//! under a second) and rich enough that several droppers go slack at once.

use super::reduce;
use super::reduced::ReducedModel;
use super::step::ModalSettings;
use crate::dynamics::Newmark;
use crate::model::Pantograph;
use crate::reference::en50318;

/// The model, the stepper settings and the two pantographs with their start positions \[m\].
#[derive(Debug, Clone)]
pub struct ShortDoubleCase {
    /// The reduced model of the 4-span line.
    pub model: ReducedModel,
    /// Settings of the double_320 case (320 km/h, its time step, average acceleration).
    pub settings: ModalSettings,
    /// The reference pantograph twice, leading at 60 m, trailing at 10 m.
    pub starts: [(Pantograph, f64); 2],
}

/// Builds the case.
///
/// # Panics
/// When the built-in EN 50318 line or case is inconsistent (a bug, not an input error).
pub fn short_double_case() -> ShortDoubleCase {
    let mut line = en50318::line().expect("the built-in EN 50318 line");
    line.span_lengths_m = vec![55.0; 4];
    line.element_length_m = 1.0;
    let model = reduce(&line, 40.0).expect("the 4-span line reduces");
    let run = en50318::case("double_320").expect("the built-in double_320 case");
    let dt = run.time_step_s;
    let p = run.pantographs[0].0.clone();
    let settings =
        ModalSettings::for_run(run.speed_mps, dt, 55.0, Newmark::average_acceleration(dt));
    ShortDoubleCase {
        model,
        settings,
        starts: [(p.clone(), 60.0), (p, 10.0)],
    }
}
