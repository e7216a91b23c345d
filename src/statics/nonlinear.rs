//! Static solution of the linearised catenary with tension-only droppers: an active-set
//! iteration over the slack droppers, each pass an exact linear solve.

use crate::fem::factor::Cholesky;
use crate::fem::sparse::{Triplets, combine};
use crate::fem::{FemError, Structure};

/// Result of a nonlinear static solve.
#[derive(Debug, Clone)]
pub struct NonlinearStatic {
    /// Displacements from the static state \[m\].
    pub u: Vec<f64>,
    /// Indices of the droppers that are slack in the solution.
    pub slack: Vec<usize>,
    /// Active-set passes made.
    pub iterations: usize,
}

/// Solves K u = f with droppers unable to push: a slack dropper contributes no stiffness and
/// no longer carries its static tension. `f` are upward forces on the free DOFs.
pub fn solve_static(structure: &Structure, f: &[f64]) -> Result<NonlinearStatic, FemError> {
    let n = structure.dof_count();
    let mut slack = vec![false; structure.droppers.len()];
    let max_iter = 50;
    for it in 1..=max_iter {
        let mut delta = Triplets::new(n);
        let mut rhs = f.to_vec();
        for (d, s) in structure.droppers.iter().zip(&slack) {
            if *s {
                delta.add_spring(d.cw_dof, d.mw_dof, -d.stiffness_n_per_m);
                // b = e_cw − e_mw; the lost support force is T0·b.
                if let Some(i) = d.cw_dof {
                    rhs[i] -= d.tension_n;
                }
                if let Some(i) = d.mw_dof {
                    rhs[i] += d.tension_n;
                }
            }
        }
        let k = combine(1.0, &structure.stiffness, 1.0, &delta.to_matrix()?)?;
        let chol = Cholesky::new(&k)?;
        let mut u = rhs;
        chol.solve_in_place(&mut u);
        let mut changed = false;
        for (d, s) in structure.droppers.iter().zip(slack.iter_mut()) {
            let t = d.linear_tension_n(&u);
            // Taut droppers that would push go slack; slack ones that would be stretched
            // beyond their static length return.
            let want_slack = t < 0.0;
            if want_slack != *s {
                *s = want_slack;
                changed = true;
            }
        }
        if !changed {
            return Ok(NonlinearStatic {
                u,
                slack: slack
                    .iter()
                    .enumerate()
                    .filter(|(_, s)| **s)
                    .map(|(i, _)| i)
                    .collect(),
                iterations: it,
            });
        }
    }
    Err(FemError::NoConvergence {
        what: "dropper active set (static)",
        iterations: max_iter,
    })
}
