//! Delay compensation: a predictor that cancels a known actuator model (pure delay τ followed
//! by a second-order low-pass ω²/(s² + 2ζωs + ω²)).
//!
//! To make the actuator output follow a wanted signal y(t), its input must be
//! u(t) = y(t+τ) + (2ζ/ω)·ẏ(t+τ) + ÿ(t+τ)/ω². The predictor extrapolates y to t+τ from the
//! present value, rate and acceleration (second-order Taylor), the rate and acceleration
//! coming from the model where it has them (the CW velocity) or from backward differences.
//! The catenary response is band-limited (the modes stop at the model's cut-off), so the
//! extrapolation over a few milliseconds is accurate in the 0–20 Hz band; above it the
//! inversion amplifies, which the command limiter bounds.

/// The actuator model the predictor inverts.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PredictorModel {
    /// Total delay to cancel \[s\]: the actuator's and the link's.
    pub delay_s: f64,
    /// Bandwidth of the second-order lag \[Hz\]; infinite for none.
    pub bandwidth_hz: f64,
    /// Damping ratio of the lag.
    pub damping_ratio: f64,
    /// Force-in causality: invert the lag as well ([`PredictorModel::lag_lead`]); the
    /// displacement-in predictor always inverts it.
    #[serde(default)]
    pub invert_lag: bool,
}

impl PredictorModel {
    /// The lead coefficients (2ζ/ω, 1/ω²) that invert the second-order lag: a set-point
    /// u = y + 2ζ/ω·ẏ + ÿ/ω² makes the low-pass output follow y. (0, 0) for an infinite
    /// bandwidth.
    pub fn lag_lead(&self) -> (f64, f64) {
        if self.bandwidth_hz.is_finite() {
            let w = 2.0 * std::f64::consts::PI * self.bandwidth_hz;
            (2.0 * self.damping_ratio / w, 1.0 / (w * w))
        } else {
            (0.0, 0.0)
        }
    }
}

/// The predictor state of one channel.
#[derive(Debug, Clone, Copy)]
pub struct Predictor {
    model: PredictorModel,
    dt_s: f64,
    prev_rate: Option<f64>,
    prev_value: Option<f64>,
}

impl Predictor {
    /// A predictor for cycles of `dt_s`.
    pub fn new(model: PredictorModel, dt_s: f64) -> Self {
        Self {
            model,
            dt_s,
            prev_rate: None,
            prev_value: None,
        }
    }

    /// The model.
    pub fn model(&self) -> &PredictorModel {
        &self.model
    }

    /// Forgets the history (after a jump, or when the model stops).
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn reset(&mut self) {
        self.prev_rate = None;
        self.prev_value = None;
    }

    /// The compensated command and its rate for a wanted value `y` with known rate `rate`
    /// (pass `None` to differentiate `y` itself).
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn compensate(&mut self, y: f64, rate: Option<f64>) -> (f64, f64) {
        let dt = self.dt_s;
        let rate = rate.unwrap_or_else(|| self.prev_value.map_or(0.0, |p| (y - p) / dt));
        let accel = self.prev_rate.map_or(0.0, |p| (rate - p) / dt);
        self.prev_rate = Some(rate);
        self.prev_value = Some(y);
        let tau = self.model.delay_s;
        let y_ahead = y + rate * tau + 0.5 * accel * tau * tau;
        let rate_ahead = rate + accel * tau;
        let (lead_rate, lead_accel) = self.model.lag_lead();
        (
            y_ahead + lead_rate * rate_ahead + lead_accel * accel,
            rate_ahead + lead_rate * accel,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Delay + exact second order, stepped with small sub-steps (reference actuator).
    fn actuate(u: &[f64], dt: f64, m: PredictorModel) -> Vec<f64> {
        let d = (m.delay_s / dt).round() as usize;
        let w = 2.0 * std::f64::consts::PI * m.bandwidth_hz;
        let (mut x, mut v) = (u[0], 0.0);
        let sub = 50;
        let h = dt / sub as f64;
        (0..u.len())
            .map(|k| {
                let input = u[k.saturating_sub(d)];
                for _ in 0..sub {
                    let a = w * w * (input - x) - 2.0 * m.damping_ratio * w * v;
                    v += a * h;
                    x += v * h;
                }
                x
            })
            .collect()
    }

    #[test]
    fn compensation_cancels_most_of_the_actuator_error_at_10_hz() {
        let dt = 5e-4;
        let m = PredictorModel {
            delay_s: 2e-3,
            bandwidth_hz: 40.0,
            damping_ratio: 0.7,
            invert_lag: false,
        };
        let f = 10.0;
        let n = 4000;
        let w = 2.0 * std::f64::consts::PI * f;
        let y: Vec<f64> = (0..n).map(|k| 0.01 * (w * k as f64 * dt).sin()).collect();
        let mut p = Predictor::new(m, dt);
        let u: Vec<f64> = (0..n)
            .map(|k| {
                p.compensate(y[k], Some(0.01 * w * (w * k as f64 * dt).cos()))
                    .0
            })
            .collect();
        let plain = actuate(&y, dt, m);
        let comp = actuate(&u, dt, m);
        let err = |a: &[f64]| {
            (n / 2..n)
                .map(|k| (a[k] - y[k]).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let (e_plain, e_comp) = (err(&plain), err(&comp));
        assert!(
            e_comp < 0.1 * e_plain,
            "compensated {e_comp:e} vs uncompensated {e_plain:e}"
        );
    }

    #[test]
    fn constant_input_passes_unchanged() {
        let m = PredictorModel {
            delay_s: 2e-3,
            bandwidth_hz: 40.0,
            damping_ratio: 0.7,
            invert_lag: false,
        };
        let mut p = Predictor::new(m, 5e-4);
        for _ in 0..10 {
            assert_eq!(p.compensate(5.3, None), (5.3, 0.0));
        }
    }
}
