//! Discretisation of one modal oscillator `q̈ + c q̇ + ω² q = p(t)` over a fixed step:
//! `[q, q̇]ₙ₊₁ = A [q, q̇]ₙ + b₀ pₙ + b₁ pₙ₊₁`.
//!
//! * [`ModalScheme::Exact`]: the exact solution for a force linear over the step (first-order
//!   hold), from the exponential of the augmented 4×4 system matrix (scaling and squaring with
//!   a Taylor series, accurate to rounding). Unconditionally stable, no period error: the
//!   scheme for the fixed-rate loop.
//! * [`ModalScheme::Newmark`]: the Newmark rule of the full model applied to the mode (with
//!   the acceleration eliminated by the equation of motion at the start of the step). With all
//!   modes kept it reproduces the full FEM to rounding, which the tests use.

use crate::dynamics::Newmark;

/// Time discretisation of the modal equations.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum ModalScheme {
    /// Exact per mode for a force linear over the step.
    Exact,
    /// The Newmark rule of the full model.
    Newmark(Newmark),
}

/// The eight coefficients of one mode for one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ModeStep {
    /// A = [[a11, a12], [a21, a22]] on (q, q̇).
    pub a: [[f64; 2]; 2],
    /// Response (q, q̇) to the force at the start of the step.
    pub b0: [f64; 2],
    /// Response (q, q̇) to the force at the end of the step.
    pub b1: [f64; 2],
}

/// Coefficients of the mode with eigenvalue `omega2` [rad²/s²] and damping `c_per_s` (= 2ζω)
/// for a step `dt_s` with `scheme`.
pub fn mode_step(omega2: f64, c_per_s: f64, dt_s: f64, scheme: ModalScheme) -> ModeStep {
    match scheme {
        ModalScheme::Exact => exact(omega2, c_per_s, dt_s),
        ModalScheme::Newmark(nm) => newmark(omega2, c_per_s, &nm),
    }
}

fn exact(omega2: f64, c: f64, dt: f64) -> ModeStep {
    // d/dt [q, v, p, s] = [v, −ω²q − c v + p, s, 0], s = (pₙ₊₁ − pₙ)/dt.
    let mut a = [[0.0; 4]; 4];
    a[0][1] = dt;
    a[1][0] = -omega2 * dt;
    a[1][1] = -c * dt;
    a[1][2] = dt;
    a[2][3] = dt;
    let norm = a
        .iter()
        .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let squarings = if norm > 0.5 {
        (norm / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let scale = 0.5f64.powi(squarings);
    for r in a.iter_mut() {
        for x in r.iter_mut() {
            *x *= scale;
        }
    }
    let mut e = identity4();
    let mut term = identity4();
    for k in 1..=24 {
        term = mul4(&term, &a);
        let inv = 1.0 / k as f64;
        for r in term.iter_mut() {
            for x in r.iter_mut() {
                *x *= inv;
            }
        }
        for i in 0..4 {
            for j in 0..4 {
                e[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..squarings {
        e = mul4(&e, &e);
    }
    ModeStep {
        a: [[e[0][0], e[0][1]], [e[1][0], e[1][1]]],
        b0: [e[0][2] - e[0][3] / dt, e[1][2] - e[1][3] / dt],
        b1: [e[0][3] / dt, e[1][3] / dt],
    }
}

fn identity4() -> [[f64; 4]; 4] {
    let mut m = [[0.0; 4]; 4];
    for (i, r) in m.iter_mut().enumerate() {
        r[i] = 1.0;
    }
    m
}

fn mul4(x: &[[f64; 4]; 4], y: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut z = [[0.0; 4]; 4];
    for i in 0..4 {
        for k in 0..4 {
            for j in 0..4 {
                z[i][j] += x[i][k] * y[k][j];
            }
        }
    }
    z
}

fn newmark(omega2: f64, c: f64, nm: &Newmark) -> ModeStep {
    // One Newmark step, linear in (q, v, p0, p1): evaluate it on the unit inputs.
    let step = |q: f64, v: f64, p0: f64, p1: f64| -> (f64, f64) {
        let a = p0 - c * v - omega2 * q;
        let khat = omega2 + nm.a0 + nm.a1 * c;
        let rhs =
            p1 + (nm.a0 * q + nm.a2 * v + nm.a3 * a) + c * (nm.a1 * q + nm.a4 * v + nm.a5 * a);
        let qn = rhs / khat;
        let an = nm.acceleration(qn, q, v, a);
        (qn, nm.velocity(v, a, an))
    };
    let (q_q, v_q) = step(1.0, 0.0, 0.0, 0.0);
    let (q_v, v_v) = step(0.0, 1.0, 0.0, 0.0);
    let (q_0, v_0) = step(0.0, 0.0, 1.0, 0.0);
    let (q_1, v_1) = step(0.0, 0.0, 0.0, 1.0);
    ModeStep {
        a: [[q_q, q_v], [v_q, v_v]],
        b0: [q_0, v_0],
        b1: [q_1, v_1],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(
        ms: &ModeStep,
        q0: f64,
        v0: f64,
        p: impl Fn(f64) -> f64,
        dt: f64,
        n: usize,
    ) -> (f64, f64) {
        let (mut q, mut v) = (q0, v0);
        for i in 0..n {
            let (p0, p1) = (p(i as f64 * dt), p((i + 1) as f64 * dt));
            let qn = ms.a[0][0] * q + ms.a[0][1] * v + ms.b0[0] * p0 + ms.b1[0] * p1;
            let vn = ms.a[1][0] * q + ms.a[1][1] * v + ms.b0[1] * p0 + ms.b1[1] * p1;
            q = qn;
            v = vn;
        }
        (q, v)
    }

    #[test]
    fn exact_free_response_matches_the_analytic_damped_oscillation() {
        let (w, zeta, dt) = (2.0 * std::f64::consts::PI * 7.0, 0.03, 5e-4);
        let ms = mode_step(w * w, 2.0 * zeta * w, dt, ModalScheme::Exact);
        let n = 3001;
        let (q, v) = run(&ms, 1.0, 0.0, |_| 0.0, dt, n);
        let t = n as f64 * dt;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let env = (-zeta * w * t).exp();
        let qa = env * ((wd * t).cos() + zeta * w / wd * (wd * t).sin());
        let va = -env * w * w / wd * (wd * t).sin();
        assert!((q - qa).abs() < 1e-11, "{q} vs {qa}");
        assert!((v - va).abs() < 1e-9, "{v} vs {va}");
    }

    #[test]
    fn exact_ramp_response_matches_the_analytic_solution() {
        // Undamped, p(t) = r·t from rest: q = r/ω²·(t − sin(ωt)/ω).
        let (w, r, dt) = (2.0 * std::f64::consts::PI * 3.0, 5.0, 1e-3);
        let ms = mode_step(w * w, 0.0, dt, ModalScheme::Exact);
        let n = 1234;
        let (q, v) = run(&ms, 0.0, 0.0, |t| r * t, dt, n);
        let t = n as f64 * dt;
        let qa = r / (w * w) * (t - (w * t).sin() / w);
        let va = r / (w * w) * (1.0 - (w * t).cos());
        assert!((q - qa).abs() < 1e-12 * qa.abs().max(1.0), "{q} vs {qa}");
        assert!((v - va).abs() < 1e-11, "{v} vs {va}");
    }

    #[test]
    fn exact_step_is_stable_for_stiff_overdamped_modes() {
        let w = 2.0 * std::f64::consts::PI * 5.0e4;
        let ms = mode_step(w * w, 1e-4 * w * w, 5e-4, ModalScheme::Exact);
        // Constant force: converges to the static response p/ω² (ω·dt ≈ 160: the 27 squarings
        // of the exponential cost a few 1e-9 of rounding).
        let (q, _) = run(&ms, 0.0, 0.0, |_| 1.0, 5e-4, 200);
        assert!((q * w * w - 1.0).abs() < 1e-7, "{}", q * w * w);
    }

    #[test]
    fn newmark_coefficients_reproduce_the_newmark_rule() {
        let nm = Newmark::average_acceleration(1e-3);
        let w = 40.0;
        let ms = mode_step(w * w, 0.0, 1e-3, ModalScheme::Newmark(nm));
        // Average acceleration is the trapezoidal rule on (q, v): on a free undamped
        // oscillator it rotates (q, v/ω) by exactly θ = 2·atan(ω·dt/2) per step, i.e. the
        // period elongates (0.027 rad behind the exact solution after these 5000 steps).
        let steps = 5000;
        let (q, v) = run(&ms, 1.0, 0.0, |_| 0.0, 1e-3, steps);
        let theta = 2.0 * (w * 1e-3 / 2.0).atan() * steps as f64;
        assert!((q - theta.cos()).abs() < 1e-9, "{q} vs {}", theta.cos());
        assert!(
            (v / w + theta.sin()).abs() < 1e-9,
            "{} vs {}",
            v / w,
            -theta.sin()
        );
        let exact = w * 1e-3 * steps as f64;
        assert!(
            (q - exact.cos()).abs() > 1e-3,
            "indistinguishable from the exact step"
        );
    }
}
