//! An active pantograph's contact-force controller in discrete time ([`ForceController`]).
//!
//! The law of [`ContactForceControl`]: the measured contact force passes a first-order
//! low-pass, the error e = F_ref − F_filtered feeds a PID, the command is limited to
//! ±`max_force_n` (the integral does not wind up while the limit holds against the error) and
//! reaches the chain through the actuator's first-order lag. Every filter is discretised
//! exactly for a zero-order hold of its input, so the law does not depend on the time step
//! beyond the sampling itself. Pure and allocation-free: the chains of the full model, the
//! modal model and the simulated rig call it once per step.

use crate::model::ContactForceControl;

/// The controller's state over a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceController {
    law: ContactForceControl,
    reference_n: f64,
    dt_s: f64,
    /// Weight of a new sample in the measurement filter, 1 − exp(−2π f_c Δt).
    filter_weight: f64,
    /// Weight of the command in the actuator's lag, 1 − exp(−Δt/τ) (1 without a lag).
    actuator_weight: f64,
    filtered_n: f64,
    /// The integral term, in actuator newtons.
    integral_n: f64,
    last_error_n: f64,
    output_n: f64,
    /// The force taken by the last [`Self::apply`] \[N\].
    applied_n: f64,
    steps: u64,
    limited_steps: u64,
}

/// What the controller did over a run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ControlSummary {
    /// The contact force it held \[N\].
    pub reference_n: f64,
    /// Steps in which the command was at its limit, in per cent of the steps.
    pub limited_pct: f64,
}

impl ForceController {
    /// At rest: the chain in its static pose with contact force `static_force_n`, no actuator
    /// force, the filter settled on `static_force_n`; steps of `dt_s`.
    pub fn new(law: &ContactForceControl, static_force_n: f64, dt_s: f64) -> Self {
        let reference_n = law.reference_n.unwrap_or(static_force_n);
        let filter_weight =
            1.0 - (-2.0 * std::f64::consts::PI * law.measurement_cutoff_hz * dt_s).exp();
        let actuator_weight = if law.actuator_time_constant_s > 0.0 {
            1.0 - (-dt_s / law.actuator_time_constant_s).exp()
        } else {
            1.0
        };
        Self {
            law: *law,
            reference_n,
            dt_s,
            filter_weight,
            actuator_weight,
            filtered_n: static_force_n,
            integral_n: 0.0,
            last_error_n: reference_n - static_force_n,
            output_n: 0.0,
            applied_n: 0.0,
            steps: 0,
            limited_steps: 0,
        }
    }

    /// Index of the mass the actuator pushes.
    pub fn acts_on(&self) -> usize {
        self.law.acts_on
    }

    /// The actuator's force during the coming step, upwards \[N\].
    pub fn output_n(&self) -> f64 {
        self.output_n
    }

    /// The actuator force for the step being taken, remembered for [`Self::applied_n`]
    /// \[N\].
    pub fn apply(&mut self) -> f64 {
        self.applied_n = self.output_n;
        self.applied_n
    }

    /// The actuator force that acted during the last step taken (0 before the first) \[N\].
    pub fn applied_n(&self) -> f64 {
        self.applied_n
    }

    /// Samples the contact force at the end of a step and updates the actuator force for the
    /// next one.
    pub fn observe(&mut self, contact_force_n: f64) {
        let law = &self.law;
        self.filtered_n += self.filter_weight * (contact_force_n - self.filtered_n);
        let error_n = self.reference_n - self.filtered_n;
        let rate_n_per_s = (error_n - self.last_error_n) / self.dt_s;
        self.last_error_n = error_n;
        let integral_n = self.integral_n + law.integral_per_s * error_n * self.dt_s;
        let unlimited = law.proportional * error_n + integral_n + law.derivative_s * rate_n_per_s;
        let command_n = unlimited.clamp(-law.max_force_n, law.max_force_n);
        let limited = command_n != unlimited;
        // Conditional integration: the integral grows only when that does not push further
        // into the limit.
        if !limited || unlimited.signum() != error_n.signum() {
            self.integral_n = integral_n;
        }
        // A convex combination of values within ±max stays within it.
        self.output_n += self.actuator_weight * (command_n - self.output_n);
        self.steps += 1;
        self.limited_steps += u64::from(limited);
    }

    /// The reference held and how often the limit was reached.
    pub fn summary(&self) -> ControlSummary {
        ControlSummary {
            reference_n: self.reference_n,
            limited_pct: if self.steps == 0 {
                0.0
            } else {
                100.0 * self.limited_steps as f64 / self.steps as f64
            },
        }
    }
}

#[cfg(test)]
#[path = "control_tests.rs"]
mod tests;
