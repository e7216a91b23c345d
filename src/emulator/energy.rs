//! [`EnergyMonitor`]: the energy that crosses the rig interface, seen from both sides, and
//! [`CreatedPowerWatch`]: the power the interface created over a sliding window.
//!
//! The pantograph does work F·dy on the actuator (rig side: the measured actuator position)
//! and the interface force does work F·dw on the emulated catenary (model side: the CW
//! displacement at the contact point). With a perfect interface the two are equal; delay and
//! lag make the interface create or absorb energy. The difference `rig − model` is the energy
//! the interface absorbed: the model received what the pantograph gave, less that. A
//! **negative** difference is energy the interface created (the model got more than the
//! pantograph gave), and a steadily falling one is the signature of an active, potentially
//! unstable coupling: the quantity a passivity observer watches. On the EN 50318 reference
//! case it ends at about −59 J with the delay compensated and −117 J without; runs whose
//! actuator delay makes the coupling unstable fall by hundreds of joules within seconds
//! (docs/hil.md, "How much delay the coupling takes").

/// Running energy balance of one interface.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnergyMonitor {
    /// Work done on the model by the interface force \[J\].
    pub model_energy_j: f64,
    /// Work done on the actuator by the interface force \[J\].
    pub rig_energy_j: f64,
    /// Largest |rig − model| seen \[J\].
    pub max_abs_difference_j: f64,
    last: Option<(f64, f64, f64, f64)>,
}

impl EnergyMonitor {
    /// Adds one cycle: the interface force and position on the model side and on the rig
    /// side. Force in: the same measured force, the model's CW height and the actuator
    /// position. Displacement in: the model's and the measured force, the same head
    /// position. Trapezoidal in the force.
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn update(
        &mut self,
        model_force_n: f64,
        model_position_m: f64,
        rig_force_n: f64,
        rig_position_m: f64,
    ) {
        if let Some((fm0, w0, fr0, y0)) = self.last {
            self.model_energy_j += 0.5 * (fm0 + model_force_n) * (model_position_m - w0);
            self.rig_energy_j += 0.5 * (fr0 + rig_force_n) * (rig_position_m - y0);
            self.max_abs_difference_j = self.max_abs_difference_j.max(self.difference_j().abs());
        }
        self.last = Some((model_force_n, model_position_m, rig_force_n, rig_position_m));
    }

    /// rig − model \[J\]: energy absorbed by the interface (negative: created).
    pub fn difference_j(&self) -> f64 {
        self.rig_energy_j - self.model_energy_j
    }
}

/// The power an interface created over the last `window` cycles: −Δ(rig − model) / window.
/// A ring of the energy balance, allocated once.
#[derive(Debug, Clone, PartialEq)]
pub struct CreatedPowerWatch {
    ring: Vec<f64>,
    next: usize,
    filled: bool,
    window_s: f64,
    largest_w: Option<f64>,
}

impl CreatedPowerWatch {
    /// A window of `window_s` (at least one cycle of `dt_s`).
    pub fn new(window_s: f64, dt_s: f64) -> Self {
        let cycles = ((window_s / dt_s).round() as usize).max(1);
        Self {
            ring: vec![0.0; cycles],
            next: 0,
            filled: false,
            window_s: cycles as f64 * dt_s,
            largest_w: None,
        }
    }

    /// The window as realised: a whole number of cycles \[s\].
    pub fn window_s(&self) -> f64 {
        self.window_s
    }

    /// Adds this cycle's balance `rig − model` \[J\]; returns the power created over the
    /// window ending now \[W\], once a whole window has been seen.
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn push(&mut self, difference_j: f64) -> Option<f64> {
        let old = std::mem::replace(&mut self.ring[self.next], difference_j);
        self.next += 1;
        if self.next == self.ring.len() {
            self.next = 0;
            if !self.filled {
                self.filled = true;
                // The first full window starts at the first sample (zero energy before it).
                return self.seen(-difference_j / self.window_s);
            }
        }
        if !self.filled {
            return None;
        }
        self.seen(-(difference_j - old) / self.window_s)
    }

    fn seen(&mut self, power_w: f64) -> Option<f64> {
        self.largest_w = Some(self.largest_w.map_or(power_w, |l| l.max(power_w)));
        Some(power_w)
    }

    /// The largest created power seen over any window so far \[W\] (`None` before a whole
    /// window).
    pub fn largest_w(&self) -> Option<f64> {
        self.largest_w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_paths_balance_and_a_lagging_rig_shows_the_difference() {
        let mut same = EnergyMonitor::default();
        let mut lag = EnergyMonitor::default();
        let dt = 5e-4;
        let w = 2.0 * std::f64::consts::PI * 5.0;
        for k in 0..4000 {
            let t = k as f64 * dt;
            let y = 0.01 * (w * t).sin();
            // A force in phase with the velocity: a damper absorbing energy.
            let f = 100.0 + 500.0 * (w * t).cos();
            same.update(f, y, f, y);
            lag.update(f, y, f, 0.01 * (w * (t - 0.003)).sin());
        }
        assert!(same.difference_j().abs() < 1e-12);
        // Closed forms over t ∈ [0, T] of ∫(F₀ + B cos ωt)·d(A sin ω(t − τ)), τ = 0 (model)
        // and τ = 3 ms (rig).
        let (a, f0, b, tau) = (0.01, 100.0, 500.0, 0.003);
        let t_end = 3999.0 * dt;
        let work = |tau: f64| {
            f0 * a * ((w * (t_end - tau)).sin() + (w * tau).sin())
                + b * a
                    * w
                    * (t_end * (w * tau).cos() / 2.0
                        + ((w * (2.0 * t_end - tau)).sin() + (w * tau).sin()) / (4.0 * w))
        };
        let (model_j, rig_j) = (work(0.0), work(tau));
        assert!(
            (same.model_energy_j - model_j).abs() < 1e-4 * model_j,
            "{} J, closed form {model_j} J",
            same.model_energy_j
        );
        assert!(
            (lag.rig_energy_j - rig_j).abs() < 1e-4 * rig_j,
            "{}",
            lag.rig_energy_j
        );
        // The rig lagging a damper-like load: the pantograph gives less than the model gets,
        // so the interface created energy and the balance is negative (−0.70 J here).
        let want = rig_j - model_j;
        assert!(want < -0.5, "{want}");
        assert!(
            (lag.difference_j() - want).abs() < 0.01 * want.abs(),
            "{} J, closed form {want} J",
            lag.difference_j()
        );
        assert!(lag.max_abs_difference_j >= want.abs() * 0.99);
    }

    #[test]
    fn the_watch_reports_the_power_created_over_its_window() {
        let dt = 1e-3;
        let mut w = CreatedPowerWatch::new(0.1, dt);
        assert_eq!(w.ring.len(), 100);
        assert!((w.window_s() - 0.1).abs() < 1e-12);
        // 50 W created for 0.3 s, then 10 W absorbed.
        let mut balance = 0.0;
        let mut seen = Vec::new();
        for k in 0..500 {
            balance += if k < 300 { -50.0 * dt } else { 10.0 * dt };
            seen.push(w.push(balance));
        }
        assert!(seen[..99].iter().all(Option::is_none));
        for (k, p) in seen.iter().enumerate().skip(99) {
            let p = p.expect("a whole window");
            let want = if k < 300 {
                50.0
            } else if k >= 399 {
                -10.0
            } else {
                // Partly each: (300 − (k − 99)) cycles created, the rest absorbed.
                let created = (399 - k) as f64;
                (50.0 * created - 10.0 * (100.0 - created)) / 100.0
            };
            assert!((p - want).abs() < 1e-9, "cycle {k}: {p} W, expected {want}");
        }
        assert!((w.largest_w().unwrap() - 50.0).abs() < 1e-9);
    }
}
