//! The pantograph chain on the rig: Newmark average acceleration, in place and allocation-free.
//!
//! Same equations as [`crate::pantograph::ChainState`] (displacements q from the static pose,
//! M q̈ + C q̇ + K q = −e_head·(f_c − f_c0)), with the matrices of
//! [`crate::pantograph::ChainDynamics`] copied into flat arrays once, so that a step does no
//! vector arithmetic that allocates. The step is split in two so that the caller can solve the
//! contact force at n+1 between them: [`Chain::predict`] gives the head displacement if the
//! contact force stayed static, [`Chain::finish`] completes the step with the force found.

use crate::dynamics::Newmark;
use crate::model::Pantograph;
use crate::pantograph::{ChainDynamics, ForceController, PantographError};

/// State and step matrices of one pantograph chain.
#[derive(Debug, Clone)]
pub(super) struct Chain {
    n: usize,
    nm: Newmark,
    /// Diagonal of M \[kg\].
    mass: Box<[f64]>,
    /// C, row-major [N·s/m].
    damping: Box<[f64]>,
    /// K̂⁻¹ = (K + a0 M + a1 C)⁻¹, row-major [m/N].
    khat_inv: Box<[f64]>,
    /// Static contact force f_c0 \[N\].
    static_force_n: f64,
    q: Box<[f64]>,
    v: Box<[f64]>,
    a: Box<[f64]>,
    /// Scratch: the Newmark right-hand side r.
    r: Box<[f64]>,
    /// Scratch: q̄ = K̂⁻¹ r, the displacements at n+1 if the contact force stayed f_c0.
    q_bar: Box<[f64]>,
    /// An active pantograph's controller, fed the contact force of each step (`None`:
    /// passive).
    control: Option<ForceController>,
}

impl Chain {
    /// At rest in its static pose, for `speed_mps` and period `dt_s`.
    pub(super) fn new(p: &Pantograph, speed_mps: f64, dt_s: f64) -> Result<Self, PantographError> {
        let nm = Newmark::average_acceleration(dt_s);
        let d = ChainDynamics::new(p, speed_mps, &nm)?;
        let n = d.dof_count();
        let row_major = |m: &nalgebra::DMatrix<f64>| -> Box<[f64]> {
            (0..n * n).map(|k| m[(k / n, k % n)]).collect()
        };
        let zeros = || vec![0.0; n].into_boxed_slice();
        Ok(Self {
            n,
            nm,
            mass: (0..n).map(|i| d.mass[(i, i)]).collect(),
            damping: row_major(&d.damping),
            khat_inv: row_major(&d.khat_inv),
            static_force_n: d.static_force_n,
            control: p
                .control
                .map(|c| ForceController::new(&c, d.static_force_n, dt_s)),
            q: zeros(),
            v: zeros(),
            a: zeros(),
            r: zeros(),
            q_bar: zeros(),
        })
    }

    /// Static contact force f_c0 \[N\].
    pub(super) fn static_force_n(&self) -> f64 {
        self.static_force_n
    }

    /// (K̂⁻¹)₀₀: head displacement at n+1 per newton of contact force [m/N].
    pub(super) fn head_flexibility_m_per_n(&self) -> f64 {
        self.khat_inv[0]
    }

    /// Head displacement from the static pose \[m\].
    pub(super) fn head_displacement_m(&self) -> f64 {
        self.q[0]
    }

    /// Head velocity [m/s].
    pub(super) fn head_velocity_mps(&self) -> f64 {
        self.v[0]
    }

    /// Head acceleration [m/s²].
    pub(super) fn head_acceleration_mps2(&self) -> f64 {
        self.a[0]
    }

    /// First half of a step: computes q̄ and returns its head entry, the head displacement at
    /// n+1 if the contact force stayed static \[m\].
    pub(super) fn predict(&mut self) -> f64 {
        let nm = &self.nm;
        let n = self.n;
        for i in 0..n {
            let mut ri = self.mass[i] * (nm.a0 * self.q[i] + nm.a2 * self.v[i] + nm.a3 * self.a[i]);
            for j in 0..n {
                let c = self.damping[i * n + j];
                ri += c * (nm.a1 * self.q[j] + nm.a4 * self.v[j] + nm.a5 * self.a[j]);
            }
            self.r[i] = ri;
        }
        for i in 0..n {
            let row = &self.khat_inv[i * n..(i + 1) * n];
            self.q_bar[i] = row.iter().zip(self.r.iter()).map(|(k, r)| k * r).sum();
        }
        if let Some(c) = &mut self.control {
            // An active pantograph's actuator force during this step (q̄ += K̂⁻¹ e_j u).
            let (j, u) = (c.acts_on(), c.apply());
            for i in 0..n {
                self.q_bar[i] += self.khat_inv[i * n + j] * u;
            }
        }
        self.q_bar[0]
    }

    /// Second half of a step: q = q̄ − K̂⁻¹ e_head (f − f_c0) with the contact force
    /// `force_n` at n+1, then the Newmark acceleration and velocity.
    pub(super) fn finish(&mut self, force_n: f64) {
        let nm = &self.nm;
        let n = self.n;
        let df = force_n - self.static_force_n;
        for i in 0..n {
            let q_new = self.q_bar[i] - self.khat_inv[i * n] * df;
            let a_new = nm.acceleration(q_new, self.q[i], self.v[i], self.a[i]);
            self.v[i] = nm.velocity(self.v[i], self.a[i], a_new);
            self.q[i] = q_new;
            self.a[i] = a_new;
        }
        if let Some(c) = &mut self.control {
            c.observe(force_n);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pantograph::ChainState;
    use crate::reference::en50318;

    /// The in-place step reproduces the nalgebra one of `ChainState` up to rounding.
    #[test]
    fn matches_chain_state() {
        let p = en50318::pantograph().unwrap();
        let dt = 5e-4;
        let speed = 80.0;
        let mut chain = Chain::new(&p, speed, dt).unwrap();
        let nm = Newmark::average_acceleration(dt);
        let d = ChainDynamics::new(&p, speed, &nm).unwrap();
        let mut st = ChainState::at_rest(d.dof_count());
        for k in 0..4000 {
            let f = d.static_force_n + 30.0 * (k as f64 * 0.01).sin();
            let h = chain.predict();
            st.predict(&d, &nm);
            // Summation orders differ: rounding accumulates slowly.
            assert!(
                (h - st.head_prediction_m()).abs() < 1e-11,
                "{k}: {h} {}",
                st.head_prediction_m()
            );
            chain.finish(f);
            st.finish(&d, &nm, f);
            for i in 0..d.dof_count() {
                assert!((chain.q[i] - st.q[i]).abs() < 1e-11);
                assert!((chain.v[i] - st.v[i]).abs() < 1e-9);
            }
        }
    }
}
