//! Static equilibrium of one tensioned wire on its own, with prescribed heights at some
//! stations: the building block of shape finding.

use crate::fem::FemError;
use crate::fem::element::{beam_stiffness, uniform_load};
use crate::fem::factor::Cholesky;
use crate::fem::sparse::{Triplets, matvec_into};
use crate::model::Wire;

/// Result of a single-wire static solve.
#[derive(Debug, Clone)]
pub struct WireSolution {
    /// Height at each station \[m\].
    pub height_m: Vec<f64>,
    /// Slope at each station [-].
    pub slope: Vec<f64>,
    /// Upward reaction at each prescribed station, in the order given \[N\].
    pub reactions_n: Vec<f64>,
}

/// Solves the heights of `wire` over stations `x_m` under `point_loads_n` (upward, per
/// station) and its own weight, with heights prescribed at `prescribed` (station, height) and,
/// if `clamp_end_rotation`, zero slope at both ends.
pub fn solve_wire(
    wire: &Wire,
    x_m: &[f64],
    gravity_mps2: f64,
    point_loads_n: &[f64],
    prescribed: &[(usize, f64)],
    clamp_end_rotation: bool,
) -> Result<WireSolution, FemError> {
    let n_st = x_m.len();
    let n = 2 * n_st;
    // Map every DOF to free index or prescribed value.
    let mut fixed: Vec<Option<f64>> = vec![None; n];
    for &(st, h) in prescribed {
        fixed[2 * st] = Some(h);
    }
    if clamp_end_rotation {
        fixed[1] = Some(0.0);
        fixed[n - 1] = Some(0.0);
    }
    let mut free_index = vec![usize::MAX; n];
    let mut n_free = 0;
    for i in 0..n {
        if fixed[i].is_none() {
            free_index[i] = n_free;
            n_free += 1;
        }
    }
    let mut full = Triplets::new(n);
    let mut f = vec![0.0; n];
    for e in 0..n_st - 1 {
        let h = x_m[e + 1] - x_m[e];
        let k = beam_stiffness(h, wire.tension_n, wire.bending_stiffness_n_m2);
        let dofs = [
            Some(2 * e),
            Some(2 * e + 1),
            Some(2 * e + 2),
            Some(2 * e + 3),
        ];
        full.add_element(&dofs, &k);
        let q = uniform_load(h, wire.line_density_kg_per_m * gravity_mps2);
        for a in 0..4 {
            f[2 * e + a] += q[a];
        }
    }
    for st in 0..n_st {
        f[2 * st] += point_loads_n[st];
    }
    let k_full = full.to_matrix()?;

    // Free system K_ff u_f = f_f − K_fp u_p.
    let mut u_p = vec![0.0; n];
    for i in 0..n {
        if let Some(v) = fixed[i] {
            u_p[i] = v;
        }
    }
    let mut kp = vec![0.0; n];
    matvec_into(&k_full, &u_p, &mut kp, 0.0, 1.0);
    let mut kff = Triplets::new(n_free);
    {
        let r = k_full.as_ref();
        let cp = r.symbolic().col_ptr();
        let ri = r.symbolic().row_idx();
        let v = r.val();
        for j in 0..n {
            if fixed[j].is_some() {
                continue;
            }
            for p in cp[j]..cp[j + 1] {
                let i = ri[p];
                if fixed[i].is_none() {
                    kff.add(free_index[i], free_index[j], v[p]);
                }
            }
        }
    }
    let kff = kff.to_matrix()?;
    let chol = Cholesky::new(&kff)?;
    let mut rhs = vec![0.0; n_free];
    for i in 0..n {
        if fixed[i].is_none() {
            rhs[free_index[i]] = f[i] - kp[i];
        }
    }
    chol.solve_in_place(&mut rhs);
    let mut u = u_p;
    for i in 0..n {
        if fixed[i].is_none() {
            u[i] = rhs[free_index[i]];
        }
    }
    // Reactions: R = K u − f at prescribed DOFs.
    let mut ku = vec![0.0; n];
    matvec_into(&k_full, &u, &mut ku, 0.0, 1.0);
    let reactions_n = prescribed
        .iter()
        .map(|&(st, _)| ku[2 * st] - f[2 * st])
        .collect();
    Ok(WireSolution {
        height_m: (0..n_st).map(|s| u[2 * s]).collect(),
        slope: (0..n_st).map(|s| u[2 * s + 1]).collect(),
        reactions_n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cable (no bending) of span L under its own weight sags by ρgL²/(8T) at mid-span:
    /// the parabola, exact for the linearised catenary.
    #[test]
    fn cable_sag_matches_parabola() {
        let wire = Wire {
            tension_n: 16_000.0,
            line_density_kg_per_m: 1.08,
            axial_stiffness_n: 1e7,
            bending_stiffness_n_m2: 0.0,
        };
        let l = 60.0;
        let n = 61;
        let x: Vec<f64> = (0..n).map(|i| l * i as f64 / (n - 1) as f64).collect();
        let loads = vec![0.0; n];
        let s = solve_wire(&wire, &x, 9.81, &loads, &[(0, 0.0), (n - 1, 0.0)], false).unwrap();
        let expected = 1.08 * 9.81 * l * l / (8.0 * 16_000.0);
        let sag = -s.height_m[n / 2];
        assert!(
            (sag - expected).abs() / expected < 1e-9,
            "{sag} vs {expected}"
        );
        // Each support carries half the weight.
        for r in &s.reactions_n {
            assert!((r - 1.08 * 9.81 * l / 2.0).abs() < 1e-6);
        }
        // The exact catenary differs from the parabola by a relative (sag/L)² term: < 1e-5 here.
        let a = 16_000.0 / (1.08 * 9.81);
        let catenary = a * ((l / (2.0 * a)).cosh() - 1.0);
        assert!((sag - catenary).abs() / catenary < 1e-4);
    }

    /// With bending stiffness the sag of a tensioned beam with pinned ends is the parabola
    /// less a small correction; it must stay within EI/(T·L²)-order of the cable sag.
    #[test]
    fn beam_sag_close_to_cable_for_small_bending() {
        let wire = Wire {
            tension_n: 22_000.0,
            line_density_kg_per_m: 1.35,
            axial_stiffness_n: 1.5e7,
            bending_stiffness_n_m2: 195.0,
        };
        let l = 55.0;
        let n = 111;
        let x: Vec<f64> = (0..n).map(|i| l * i as f64 / (n - 1) as f64).collect();
        let s = solve_wire(
            &wire,
            &x,
            9.81,
            &vec![0.0; n],
            &[(0, 0.0), (n - 1, 0.0)],
            false,
        )
        .unwrap();
        let cable = 1.35 * 9.81 * l * l / (8.0 * 22_000.0);
        let sag = -s.height_m[n / 2];
        let rel = (cable - sag) / cable;
        assert!(rel > 0.0 && rel < 1e-2, "{rel}");
    }
}
