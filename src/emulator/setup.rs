//! Builds an [`Emulator`] and its simulated rigs from a resolved [`Emulation`], and the
//! offline reference run of the same pantograph and line.

use super::config::Emulation;
use super::cycle::{Causality, Emulator, EmulatorSettings};
use super::speed::SpeedProfile;
use crate::dynamics::Newmark;
use crate::modal::ReducedModel;
use crate::modal::step::{ModalSettings, ModalStepper};
use crate::rig::{self, SimulatedRig};

/// The Newmark rule of the run (as the offline model uses it).
pub fn newmark(e: &Emulation) -> Newmark {
    let dt = e.run.time_step_s;
    if e.run.newmark_gamma > 0.5 {
        Newmark::damped(e.run.newmark_gamma, dt)
    } else {
        Newmark::average_acceleration(dt)
    }
}

/// The emulator of `e` on `model` (which must be the run's line's model).
///
/// # Errors
/// A message naming what does not fit.
pub fn emulator<'m>(e: &Emulation, model: &'m ReducedModel) -> Result<Emulator<'m>, String> {
    let dt = e.run.time_step_s;
    let span = e.run.line.span_lengths_m[0];
    let profile = if e.spec.speed_profile.is_empty() {
        SpeedProfile::constant(e.run.speed_mps)
    } else {
        SpeedProfile::from_points(&e.spec.speed_profile)?
    };
    let mut settings = ModalSettings::for_run(profile.initial_mps(), dt, span, newmark(e));
    settings.max_iterations = e.run.max_iterations;
    let coupling = e.spec.causality.coupling();
    let slots: Vec<_> = e
        .run
        .pantographs
        .iter()
        .zip(e.run.start_positions_m())
        .map(|((p, _), x)| (p.clone(), x, coupling))
        .collect();
    let stepper = ModalStepper::with_couplings(model, &slots, &[], settings)
        .map_err(|err| format!("building the modal stepper: {err}"))?;
    Emulator::new(
        stepper,
        EmulatorSettings {
            period_ns: e.period_ns(),
            causality: e.spec.causality,
            limits: e.limits(),
            supervisor: e.spec.supervisor,
            compensation: e.compensation(),
            duration_s: e.duration_s(),
            safe_cw_height_m: e.spec.safe_cw_height_m,
            safe_force_n: e.spec.safe_force_n,
        },
        profile,
    )
}

/// One simulated rig per pantograph of the run, each starting at the emulator's static state.
///
/// # Errors
/// A message naming the rig and what is wrong.
pub fn rigs(e: &Emulation, emulator: &Emulator<'_>) -> Result<Vec<SimulatedRig>, String> {
    let s = emulator.stepper();
    (0..e.run.pantographs.len())
        .map(|i| rig(e, i, s.speed_mps(), s.cw_height_at_pantograph_m(i)))
        .collect()
}

/// The simulated rig of pantograph `i` of the run at `speed_mps`, its actuator starting at
/// `initial_cw_height_m` (a rig in its own process takes it from the emulator's first
/// command, which holds the static CW height).
///
/// # Errors
/// A message naming the rig and what is wrong.
pub fn rig(
    e: &Emulation,
    i: usize,
    speed_mps: f64,
    initial_cw_height_m: f64,
) -> Result<SimulatedRig, String> {
    let causality = match e.spec.causality {
        Causality::ForceIn => rig::Causality::ForceInDisplacementOut,
        Causality::DisplacementIn => rig::Causality::DisplacementInForceOut,
    };
    let (p, _) = e.run.pantographs.get(i).ok_or_else(|| {
        format!(
            "rig {i}: the run has {} pantographs",
            e.run.pantographs.len()
        )
    })?;
    SimulatedRig::new(
        p,
        speed_mps,
        e.run.time_step_s,
        &e.rig,
        causality,
        initial_cw_height_m,
    )
    .map(|r| r.with_pantograph_index(i as u32))
    .map_err(|err| {
        let rig_file = e.spec.rig.as_ref().map_or_else(
            || "the built-in reference rig".to_string(),
            |p| p.display().to_string(),
        );
        format!(
            "rig {i}: {err} (rig {rig_file}: stroke {}…{} m)",
            e.rig.stroke_min_m, e.rig.stroke_max_m
        )
    })
}

/// The train's initial speed of `e` (its speed profile's first point, or the run's speed).
pub fn initial_speed_mps(e: &Emulation) -> Result<f64, String> {
    Ok(if e.spec.speed_profile.is_empty() {
        e.run.speed_mps
    } else {
        SpeedProfile::from_points(&e.spec.speed_profile)?.initial_mps()
    })
}
