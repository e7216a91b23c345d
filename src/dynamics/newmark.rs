//! Newmark time integration coefficients.
//!
//! Average acceleration (β = 1/4, γ = 1/2) is unconditionally stable and adds no numerical
//! damping. Choosing γ > 1/2 with β = (γ + 1/2)²/4 keeps unconditional stability and damps
//! high frequencies (the numerical damping selectable in the run config).

/// Newmark parameters and the derived coefficients for a fixed time step.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Newmark {
    /// β.
    pub beta: f64,
    /// γ.
    pub gamma: f64,
    /// Time step \[s\].
    pub dt_s: f64,
    /// 1/(β·dt²).
    pub a0: f64,
    /// γ/(β·dt).
    pub a1: f64,
    /// 1/(β·dt).
    pub a2: f64,
    /// 1/(2β) − 1.
    pub a3: f64,
    /// γ/β − 1.
    pub a4: f64,
    /// dt·(γ/(2β) − 1).
    pub a5: f64,
}

impl Newmark {
    /// The average-acceleration (trapezoidal) rule.
    pub fn average_acceleration(dt_s: f64) -> Self {
        Self::new(0.25, 0.5, dt_s)
    }

    /// Numerically damped Newmark: γ ≥ 1/2 and β = (γ + 1/2)²/4.
    pub fn damped(gamma: f64, dt_s: f64) -> Self {
        Self::new(0.25 * (gamma + 0.5) * (gamma + 0.5), gamma, dt_s)
    }

    /// General Newmark parameters.
    pub fn new(beta: f64, gamma: f64, dt_s: f64) -> Self {
        Self {
            beta,
            gamma,
            dt_s,
            a0: 1.0 / (beta * dt_s * dt_s),
            a1: gamma / (beta * dt_s),
            a2: 1.0 / (beta * dt_s),
            a3: 1.0 / (2.0 * beta) - 1.0,
            a4: gamma / beta - 1.0,
            a5: dt_s * (gamma / (2.0 * beta) - 1.0),
        }
    }

    /// Acceleration at n+1 from the new displacement.
    #[inline]
    pub fn acceleration(&self, u_new: f64, u: f64, v: f64, a: f64) -> f64 {
        self.a0 * (u_new - u) - self.a2 * v - self.a3 * a
    }

    /// Velocity at n+1 from the accelerations.
    #[inline]
    pub fn velocity(&self, v: f64, a: f64, a_new: f64) -> f64 {
        v + self.dt_s * ((1.0 - self.gamma) * a + self.gamma * a_new)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrates m ẍ + k x = 0 from x = 1 and compares period and amplitude with the exact
    /// solution; the average-acceleration rule keeps the amplitude and elongates the period
    /// by (ω·dt)²/12.
    fn oscillate(nm: Newmark, omega: f64, periods: f64) -> (f64, f64) {
        let (m, k) = (2.0, 2.0 * omega * omega);
        let khat = k + nm.a0 * m;
        let (mut x, mut v, mut a) = (1.0, 0.0, -k / m);
        let steps = (periods * 2.0 * std::f64::consts::PI / omega / nm.dt_s).round() as usize;
        let mut crossings = Vec::new();
        let mut amp: f64 = 0.0;
        for s in 0..steps {
            let rhs = m * (nm.a0 * x + nm.a2 * v + nm.a3 * a);
            let xn = rhs / khat;
            let an = nm.acceleration(xn, x, v, a);
            let vn = nm.velocity(v, a, an);
            if x > 0.0 && xn <= 0.0 {
                // linear interpolation of the downward zero crossing
                crossings.push((s as f64 + x / (x - xn)) * nm.dt_s);
            }
            x = xn;
            v = vn;
            a = an;
            // Energy amplitude √(x² + (v/ω)²): exactly conserved by the average-acceleration
            // rule for a linear undamped oscillator.
            amp = (x * x + (v / omega) * (v / omega)).sqrt();
        }
        let n = crossings.len();
        let period = (crossings[n - 1] - crossings[0]) / (n - 1) as f64;
        (period, amp)
    }

    #[test]
    fn average_acceleration_period_and_amplitude() {
        let omega = 2.0 * std::f64::consts::PI * 5.0;
        let dt = 1e-3;
        let (period, amp) = oscillate(Newmark::average_acceleration(dt), omega, 50.0);
        let exact = 2.0 * std::f64::consts::PI / omega;
        let predicted = exact * (1.0 + (omega * dt).powi(2) / 12.0);
        assert!(
            (period - predicted).abs() / exact < 1e-5,
            "{period} vs {predicted}"
        );
        assert!((period - exact).abs() / exact < 1e-3);
        assert!((amp - 1.0).abs() < 1e-9, "{amp}");
    }

    #[test]
    fn damped_newmark_loses_amplitude() {
        let omega = 2.0 * std::f64::consts::PI * 50.0;
        let (_, amp) = oscillate(Newmark::damped(0.6, 1e-3), omega, 20.0);
        assert!(amp < 0.99, "{amp}");
        let (_, amp_aa) = oscillate(Newmark::average_acceleration(1e-3), omega, 20.0);
        assert!((amp_aa - 1.0).abs() < 1e-9);
    }
}
