//! The rig's actuator: a pure delay, then a second-order low-pass, then the hardware limits.
//!
//! [`ActuatorDynamics`] is the model (shared with the emulator's delay compensation);
//! [`Actuator`] is its allocation-free time-stepped state at a fixed cycle period.
//!
//! The low-pass ω²/(s² + 2ζωs + ω²) is discretised exactly for a zero-order-hold input: with
//! x = (y, ẏ) and ẋ = A x + B u, A = [[0, 1], [−ω², −2ζω]], B = (0, ω²), one cycle is
//! x ← Φ x + (I − Φ)(u, 0) with Φ = exp(A·dt) (the error x − (u, 0) obeys ė = A e while u is
//! held). Φ is the closed-form exponential of the 2×2 matrix, computed once at construction;
//! its eigenvalues exp(λ·dt) lie inside the unit circle for every ζ > 0, ω > 0 and dt > 0, so
//! the step is stable at any period.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Dynamics of an actuator from set-point to output: a pure delay of `delay_s` followed by the
/// second-order low-pass ω²/(s² + 2ζωs + ω²) with ω = 2π·`bandwidth_hz` and
/// ζ = `damping_ratio` (unit static gain).
///
/// The simulated rig runs it, and the emulator's delay compensation predicts with it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorDynamics {
    /// Pure (transport) delay from set-point to the low-pass input \[s\], ≥ 0.
    pub delay_s: f64,
    /// Natural frequency of the low-pass, f = ω/2π \[Hz\], > 0.
    pub bandwidth_hz: f64,
    /// Damping ratio ζ of the low-pass, > 0 (< 1 oscillates, 1 is critical).
    pub damping_ratio: f64,
}

/// Longest actuator delay a config may give \[s\]: the delay line holds one sample per cycle,
/// and a coupling through a second of delay is no coupling (docs/hil.md: unstable from 10 ms).
pub const MAX_DELAY_S: f64 = 1.0;

/// An invalid actuator parameter: names the field, what was expected and what was found.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("actuator `{field}`: expected {expected}, found {found}")]
pub struct ActuatorError {
    /// The offending field (`delay_s`, `bandwidth_hz`, `damping_ratio`, `dt_s`, `lower`,
    /// `upper`, `max_rate_per_s`, `initial`).
    pub field: &'static str,
    /// What the field must be.
    pub expected: &'static str,
    /// The value found.
    pub found: f64,
}

impl ActuatorError {
    fn new(field: &'static str, expected: &'static str, found: f64) -> Self {
        Self {
            field,
            expected,
            found,
        }
    }
}

fn non_negative(field: &'static str, v: f64) -> Result<(), ActuatorError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ActuatorError::new(field, "a finite number >= 0", v))
    }
}

fn positive(field: &'static str, v: f64) -> Result<(), ActuatorError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ActuatorError::new(field, "a finite number > 0", v))
    }
}

impl ActuatorDynamics {
    /// Checks every field: `delay_s` finite, ≥ 0 and at most [`MAX_DELAY_S`], `bandwidth_hz` and `damping_ratio`
    /// finite and > 0.
    ///
    /// # Errors
    ///
    /// [`ActuatorError`] naming the first invalid field.
    pub fn validate(&self) -> Result<(), ActuatorError> {
        non_negative("delay_s", self.delay_s)?;
        if self.delay_s > MAX_DELAY_S {
            return Err(ActuatorError::new(
                "delay_s",
                "a delay of at most 1 s",
                self.delay_s,
            ));
        }
        positive("bandwidth_hz", self.bandwidth_hz)?;
        positive("damping_ratio", self.damping_ratio)
    }

    /// Natural angular frequency ω = 2π·`bandwidth_hz` [rad/s].
    pub fn angular_bandwidth_rad_per_s(&self) -> f64 {
        2.0 * PI * self.bandwidth_hz
    }

    /// The delay as a whole number of cycles of period `dt_s`: round(`delay_s`/`dt_s`), to
    /// the nearest integer with halves away from zero (of the floating-point quotient). A
    /// delay that is not a multiple of the period is realised to within ±dt/2: 2 ms at 0.5 ms
    /// is 4 samples, 2.2 ms also 4.
    pub fn delay_samples(&self, dt_s: f64) -> usize {
        (self.delay_s / dt_s).round() as usize
    }

    /// Frequency response of the continuous model (delay and low-pass) at `frequency_hz`:
    /// (gain, phase \[rad\], negative for a lag).
    pub fn frequency_response(&self, frequency_hz: f64) -> (f64, f64) {
        let w = self.angular_bandwidth_rad_per_s();
        let s = 2.0 * PI * frequency_hz;
        // ω² / (ω² − s² + i·2ζωs)
        let re = w * w - s * s;
        let im = 2.0 * self.damping_ratio * w * s;
        let gain = w * w / re.hypot(im);
        let phase = -im.atan2(re) - s * self.delay_s;
        (gain, phase)
    }

    /// Φ = exp(A·dt_s) of the low-pass, row-major.
    fn transition(&self, dt_s: f64) -> [[f64; 2]; 2] {
        let w = self.angular_bandwidth_rad_per_s();
        let z = self.damping_ratio;
        let h = dt_s;
        // A·h = s·I + N with s = −ζωh and N² = δ·I, δ = (ωh)²(ζ² − 1):
        // exp(A·h) = e^s (cosh√δ · I + sinh√δ/√δ · N).
        let s = -z * w * h;
        let delta = (w * h) * (w * h) * (z * z - 1.0);
        let (c, k) = exp_cosh_sinhc(s, delta);
        [
            [c + k * z * w * h, k * h],
            [-k * w * w * h, c - k * z * w * h],
        ]
    }
}

/// (e^s·cosh√δ, e^s·sinh√δ/√δ) for real δ of either sign, without overflow for large
/// arguments (for δ < 0, cosh and sinh/√ become cos and sin/√ of √−δ).
fn exp_cosh_sinhc(s: f64, delta: f64) -> (f64, f64) {
    if delta.abs() < 1e-6 {
        // Series about δ = 0 (critical damping); the next terms are below 1e-27.
        let e = s.exp();
        let c = 1.0 + delta / 2.0 + delta * delta / 24.0 + delta * delta * delta / 720.0;
        let k = 1.0 + delta / 6.0 + delta * delta / 120.0 + delta * delta * delta / 5040.0;
        (e * c, e * k)
    } else if delta < 0.0 {
        let r = (-delta).sqrt();
        let e = s.exp();
        (e * r.cos(), e * r.sin() / r)
    } else {
        // s + r < 0 for ζ > 1: both exponentials are ≤ 1.
        let r = delta.sqrt();
        let (ep, em) = ((s + r).exp(), (s - r).exp());
        ((ep + em) / 2.0, (ep - em) / (2.0 * r))
    }
}

/// Hardware limits of an actuator's output, in the output's unit (m for a position actuator,
/// N for a force actuator). Infinite values mean no limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorLimits {
    /// Lowest output (lower stop) [m or N].
    pub lower: f64,
    /// Highest output (upper stop) [m or N].
    pub upper: f64,
    /// Largest output rate magnitude [m/s or N/s].
    pub max_rate_per_s: f64,
}

impl ActuatorLimits {
    /// No limits at all.
    pub const NONE: Self = Self {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        max_rate_per_s: f64::INFINITY,
    };

    /// A position actuator: stroke [`min_m`, `max_m`] (absolute heights) and a maximum
    /// velocity.
    pub fn stroke(min_m: f64, max_m: f64, max_velocity_mps: f64) -> Self {
        Self {
            lower: min_m,
            upper: max_m,
            max_rate_per_s: max_velocity_mps,
        }
    }

    /// A force actuator: force within ±`max_force_n`, no rate limit.
    pub fn force(max_force_n: f64) -> Self {
        Self {
            lower: -max_force_n,
            upper: max_force_n,
            max_rate_per_s: f64::INFINITY,
        }
    }

    fn validate(&self) -> Result<(), ActuatorError> {
        if self.lower.is_nan() || self.lower == f64::INFINITY {
            return Err(ActuatorError::new(
                "lower",
                "a number below +infinity",
                self.lower,
            ));
        }
        if self.upper.is_nan() || self.upper <= self.lower {
            return Err(ActuatorError::new(
                "upper",
                "a number above `lower`",
                self.upper,
            ));
        }
        if self.max_rate_per_s.is_nan() || self.max_rate_per_s <= 0.0 {
            return Err(ActuatorError::new(
                "max_rate_per_s",
                "a number > 0 (may be infinite)",
                self.max_rate_per_s,
            ));
        }
        Ok(())
    }
}

/// The actuator's output at the end of one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorOutput {
    /// Output (position \[m\] or force \[N\]).
    pub value: f64,
    /// Output rate [m/s or N/s].
    pub rate: f64,
    /// Output second derivative at the end of the cycle [m/s² or N/s²]: the low-pass's
    /// ω²(u − y) − 2ζω ẏ with this cycle's (delayed) input, 0 while rate-limited, and not
    /// pointing into a stop the output rests on.
    pub acceleration: f64,
    /// A limit clipped the output or its rate in this cycle.
    pub saturated: bool,
}

/// Time-stepped state of an actuator with [`ActuatorDynamics`] at a fixed period, and its
/// [`ActuatorLimits`]. Allocation-free per cycle: the delay line is sized at construction.
///
/// Each [`step`](Self::step) takes the set-point of cycle n and returns the output at the end
/// of the cycle: the set-point reaches the low-pass `delay_samples` cycles later and is held
/// over its cycle (zero-order hold).
///
/// Limits act after the low-pass: the output moves at most `max_rate_per_s`·dt per cycle and
/// its rate is clipped to ±`max_rate_per_s`; at a stop the output is clipped to the stop and
/// its rate into the stop zeroed. Either sets [`ActuatorOutput::saturated`].
#[derive(Debug, Clone)]
pub struct Actuator {
    dynamics: ActuatorDynamics,
    limits: ActuatorLimits,
    dt_s: f64,
    /// Φ = exp(A·dt), row-major.
    phi: [[f64; 2]; 2],
    /// Delayed set-points, oldest at `next`; empty for a delay of zero samples.
    delay_line: Box<[f64]>,
    next: usize,
    out: ActuatorOutput,
}

impl Actuator {
    /// An actuator at rest at `initial` (output and every set-point in the delay line), with
    /// cycle period `dt_s`.
    ///
    /// # Errors
    ///
    /// [`ActuatorError`] for invalid dynamics or limits, a `dt_s` that is not finite and
    /// > 0, or an `initial` outside the limits.
    pub fn new(
        dynamics: ActuatorDynamics,
        limits: ActuatorLimits,
        dt_s: f64,
        initial: f64,
    ) -> Result<Self, ActuatorError> {
        dynamics.validate()?;
        limits.validate()?;
        positive("dt_s", dt_s)?;
        if !(initial.is_finite() && initial >= limits.lower && initial <= limits.upper) {
            return Err(ActuatorError::new(
                "initial",
                "a finite number within [lower, upper]",
                initial,
            ));
        }
        let n = dynamics.delay_samples(dt_s);
        Ok(Self {
            dynamics,
            limits,
            dt_s,
            phi: dynamics.transition(dt_s),
            delay_line: vec![initial; n].into_boxed_slice(),
            next: 0,
            out: ActuatorOutput {
                value: initial,
                rate: 0.0,
                acceleration: 0.0,
                saturated: false,
            },
        })
    }

    /// The dynamics.
    pub fn dynamics(&self) -> &ActuatorDynamics {
        &self.dynamics
    }

    /// The limits.
    pub fn limits(&self) -> &ActuatorLimits {
        &self.limits
    }

    /// Cycle period \[s\].
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Length of the delay line \[cycles\] (see [`ActuatorDynamics::delay_samples`]).
    pub fn delay_samples(&self) -> usize {
        self.delay_line.len()
    }

    /// The output at the end of the last cycle (the initial state before the first).
    pub fn output(&self) -> ActuatorOutput {
        self.out
    }

    /// One cycle with `set_point`; returns the output at the end of the cycle.
    ///
    /// # Real-time
    ///
    /// No allocation.
    pub fn step(&mut self, set_point: f64) -> ActuatorOutput {
        let u = self.delay(set_point);
        let (y0, v0) = (self.out.value, self.out.rate);
        let p = &self.phi;
        let mut y = p[0][0] * y0 + p[0][1] * v0 + (1.0 - p[0][0]) * u;
        let mut v = p[1][0] * y0 + p[1][1] * v0 - p[1][0] * u;
        let w = self.dynamics.angular_bandwidth_rad_per_s();
        let mut acc = w * w * (u - y) - 2.0 * self.dynamics.damping_ratio * w * v;
        let mut saturated = false;

        let max_rate = self.limits.max_rate_per_s;
        let max_move = max_rate * self.dt_s;
        if (y - y0).abs() > max_move {
            y = y0 + max_move.copysign(y - y0);
            saturated = true;
        }
        if v.abs() > max_rate {
            v = max_rate.copysign(v);
            acc = 0.0;
            saturated = true;
        }
        if y >= self.limits.upper && (y > self.limits.upper || v > 0.0) {
            y = self.limits.upper;
            v = v.min(0.0);
            acc = acc.min(0.0);
            saturated = true;
        } else if y <= self.limits.lower && (y < self.limits.lower || v < 0.0) {
            y = self.limits.lower;
            v = v.max(0.0);
            acc = acc.max(0.0);
            saturated = true;
        }
        self.out = ActuatorOutput {
            value: y,
            rate: v,
            acceleration: acc,
            saturated,
        };
        self.out
    }

    /// Pushes `u` into the delay line and returns the set-point that leaves it.
    fn delay(&mut self, u: f64) -> f64 {
        let n = self.delay_line.len();
        if n == 0 {
            return u;
        }
        let out = std::mem::replace(&mut self.delay_line[self.next], u);
        self.next += 1;
        if self.next == n {
            self.next = 0;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 5e-4;

    fn reference() -> ActuatorDynamics {
        ActuatorDynamics {
            delay_s: 2e-3,
            bandwidth_hz: 40.0,
            damping_ratio: 0.7,
        }
    }

    /// The textbook unit-step response of an underdamped second-order system.
    fn analytic_step(d: &ActuatorDynamics, t: f64) -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        let w = 2.0 * PI * d.bandwidth_hz;
        let z = d.damping_ratio;
        let wd = w * (1.0 - z * z).sqrt();
        1.0 - (-z * w * t).exp() * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin())
    }

    #[test]
    fn step_response_matches_the_analytic_one_after_the_delay() {
        for d in [
            reference(),
            ActuatorDynamics {
                delay_s: 0.0,
                bandwidth_hz: 1000.0,
                damping_ratio: 0.3,
            },
            ActuatorDynamics {
                delay_s: 7.5e-3,
                bandwidth_hz: 5.0,
                damping_ratio: 0.05,
            },
        ] {
            let (y0, height) = (5.3, 0.05);
            let mut act = Actuator::new(d, ActuatorLimits::NONE, DT, y0).unwrap();
            let n = d.delay_samples(DT);
            for k in 1..=4000 {
                let out = act.step(y0 + height);
                // Output at t = k·dt of a step applied at t = 0 and delayed by n cycles.
                let t = (k as f64 - n as f64) * DT;
                let expected = y0 + height * analytic_step(&d, t);
                assert!(
                    (out.value - expected).abs() < 1e-9,
                    "{d:?} k {k}: {} vs {expected}",
                    out.value
                );
                assert!(!out.saturated);
            }
        }
    }

    #[test]
    fn stable_and_exact_at_a_period_far_above_the_bandwidth() {
        // ω·dt = 2π·50: an explicit scheme would explode; the exact one settles.
        let d = ActuatorDynamics {
            delay_s: 0.0,
            bandwidth_hz: 1000.0,
            damping_ratio: 0.7,
        };
        let mut act = Actuator::new(d, ActuatorLimits::NONE, 0.05, 0.0).unwrap();
        for _ in 0..10 {
            let out = act.step(1.0);
            assert!((out.value - 1.0).abs() < 1e-12 && out.rate.abs() < 1e-9);
        }
        // Overdamped and critical cases settle too (other branches of the exponential).
        for z in [1.0, 1.0 + 1e-9, 3.0] {
            let d = ActuatorDynamics {
                damping_ratio: z,
                ..reference()
            };
            let mut act = Actuator::new(d, ActuatorLimits::NONE, DT, 0.0).unwrap();
            let mut prev = 0.0;
            for _ in 0..20000 {
                let y = act.step(1.0).value;
                assert!(y >= prev - 1e-15 && y <= 1.0 + 1e-12, "ζ {z}: no overshoot");
                prev = y;
            }
            assert!((prev - 1.0).abs() < 1e-9, "ζ {z}: {prev}");
        }
    }

    #[test]
    fn delay_in_samples_is_exact() {
        for (delay_s, samples) in [(0.0, 0), (2e-3, 4), (2.2e-3, 4), (2.3e-3, 5), (0.1, 200)] {
            let d = ActuatorDynamics {
                delay_s,
                ..reference()
            };
            assert_eq!(d.delay_samples(DT), samples, "{delay_s}");
            let mut act = Actuator::new(d, ActuatorLimits::NONE, DT, 0.0).unwrap();
            assert_eq!(act.delay_samples(), samples);
            // An impulse on cycle 0 leaves the output untouched for exactly `samples` cycles
            // and moves it on the next.
            for k in 0..=samples {
                let y = act.step(if k == 0 { 1.0 } else { 0.0 }).value;
                if k < samples {
                    assert_eq!(y, 0.0, "cycle {k}");
                } else {
                    assert!(y > 0.0, "cycle {k}");
                }
            }
        }
    }

    #[test]
    fn stroke_and_velocity_limits_hold() {
        let limits = ActuatorLimits::stroke(5.0, 5.6, 0.5);
        let mut act = Actuator::new(reference(), limits, DT, 5.3).unwrap();
        let mut seen_stop = false;
        let mut seen_rate = false;
        let mut prev = 5.3;
        for k in 0..20000 {
            // A wild square wave far outside the stroke.
            let cmd = if (k / 1500) % 2 == 0 { 50.0 } else { -50.0 };
            let out = act.step(cmd);
            assert!((5.0..=5.6).contains(&out.value), "{}", out.value);
            assert!(out.rate.abs() <= 0.5);
            assert!((out.value - prev).abs() <= 0.5 * DT + 1e-12);
            if out.value == 5.6 || out.value == 5.0 {
                seen_stop = true;
                assert!(out.saturated);
                // Zero rate into the stop.
                assert!(out.value == 5.0 || out.rate <= 0.0);
                assert!(out.value == 5.6 || out.rate >= 0.0);
            }
            seen_rate |= out.rate.abs() == 0.5;
            prev = out.value;
        }
        assert!(seen_stop && seen_rate);
    }

    #[test]
    fn force_limit_holds() {
        let mut act = Actuator::new(reference(), ActuatorLimits::force(300.0), DT, 120.0).unwrap();
        let mut saturated = false;
        for _ in 0..2000 {
            let out = act.step(1e4);
            assert!(out.value <= 300.0);
            saturated |= out.saturated;
        }
        assert!(saturated);
        assert_eq!(act.output().value, 300.0);
    }

    #[test]
    fn validation_names_the_field() {
        let bad = [
            (
                ActuatorDynamics {
                    delay_s: -1e-3,
                    ..reference()
                },
                "delay_s",
            ),
            (
                ActuatorDynamics {
                    bandwidth_hz: 0.0,
                    ..reference()
                },
                "bandwidth_hz",
            ),
            (
                ActuatorDynamics {
                    damping_ratio: f64::NAN,
                    ..reference()
                },
                "damping_ratio",
            ),
        ];
        for (d, field) in bad {
            let e = d.validate().unwrap_err();
            assert_eq!(e.field, field);
            assert!(e.to_string().contains(field), "{e}");
        }
        assert!(reference().validate().is_ok());
        let e = Actuator::new(reference(), ActuatorLimits::NONE, 0.0, 0.0).unwrap_err();
        assert_eq!(e.field, "dt_s");
        let e =
            Actuator::new(reference(), ActuatorLimits::stroke(5.0, 5.6, 1.0), DT, 4.0).unwrap_err();
        assert_eq!(e.field, "initial");
        let e =
            Actuator::new(reference(), ActuatorLimits::stroke(5.6, 5.0, 1.0), DT, 5.3).unwrap_err();
        assert_eq!(e.field, "upper");
    }

    #[test]
    fn frequency_response_of_the_model() {
        let d = reference();
        let (g, p) = d.frequency_response(0.0);
        assert!((g - 1.0).abs() < 1e-15 && p.abs() < 1e-15);
        // At the natural frequency: gain 1/(2ζ), phase −90° minus the delay's 360°·f·τ.
        let (g, p) = d.frequency_response(40.0);
        assert!((g - 1.0 / 1.4).abs() < 1e-12);
        assert!((p + PI / 2.0 + 2.0 * PI * 40.0 * 2e-3).abs() < 1e-12);
    }
}
