//! [`EnergyMonitor`]: the energy that crosses the rig interface, seen from both sides.
//!
//! The pantograph does work F·dw on the emulated catenary (model side: the CW displacement
//! at the contact point) and F·dy on the actuator (rig side: the measured actuator position).
//! With a perfect interface the two are equal; delay and lag make the interface create or
//! absorb energy. The difference `interface_energy_j = rig − model` is the energy the
//! interface itself injected: a steadily growing positive value is the signature of an
//! active (potentially unstable) coupling, the quantity a passivity observer watches.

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

    /// rig − model \[J\]: energy created by the interface.
    pub fn difference_j(&self) -> f64 {
        self.rig_energy_j - self.model_energy_j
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
        assert!(same.model_energy_j > 0.1);
        assert!(lag.max_abs_difference_j > 0.01);
    }
}
