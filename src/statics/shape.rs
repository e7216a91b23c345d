//! Static shape finding: the dropper lengths for which the contact wire, under gravity, has its
//! design heights at the droppers; the messenger shape and dropper forces that follow.
//!
//! Method (constant wire tensions, small slopes): the contact wire alone is solved with its
//! heights prescribed at the droppers (and at the supports if the steady arm holds it there);
//! the reactions are the dropper tensions at their lower ends. The messenger, held at its
//! supports, is then loaded with those tensions, its own weight, its clamps and the upper half
//! of each dropper's weight. Dropper lengths follow as the height difference; since dropper
//! weight depends on length, the two steps repeat until the lengths settle.

use super::wire::solve_wire;
use crate::fem::FemError;
use crate::fem::mesh::{DropperSite, Mesh};
use crate::model::{Anchoring, GRAVITY_MPS2, Line, SteadyArmStatic};

/// The static state of one dropper.
#[derive(Debug, Clone, serde::Serialize)]
pub struct DropperState {
    /// Span index.
    pub span: usize,
    /// Dropper index within its span.
    pub index: usize,
    /// Station in the mesh.
    #[serde(skip)]
    pub station: usize,
    /// Position along the line \[m\].
    pub x_m: f64,
    /// Length between the clamps in the static state \[m\].
    pub length_m: f64,
    /// Tension at the contact-wire clamp \[N\].
    pub tension_n: f64,
    /// Axial stiffness [N/m].
    pub stiffness_n_per_m: f64,
    /// Mass of the dropper wire \[kg\].
    pub mass_kg: f64,
    /// Length to cut (unstretched, at zero tension) \[m\].
    pub unstretched_length_m: f64,
}

/// The static equilibrium of a line under gravity: the reference state of every later analysis.
#[derive(Debug, Clone)]
pub struct StaticState {
    /// Contact-wire height at each station \[m\].
    pub cw_height_m: Vec<f64>,
    /// Messenger height at each station \[m\].
    pub mw_height_m: Vec<f64>,
    /// Every dropper.
    pub droppers: Vec<DropperState>,
    /// Upward force of each messenger support \[N\].
    pub messenger_support_force_n: Vec<f64>,
    /// Upward force of each steady arm on the contact wire \[N\].
    pub steady_arm_force_n: Vec<f64>,
    /// Iterations of the length/weight fixed point.
    pub iterations: usize,
}

/// Finds the static shape of `line` on `mesh`.
pub fn find_shape(line: &Line, mesh: &Mesh) -> Result<StaticState, FemError> {
    let g = GRAVITY_MPS2;
    let n_st = mesh.station_count();
    let h_cw = line.contact_wire_height_m;
    let h_mw = h_cw + line.encumbrance_m;
    let clamp = line.anchoring == Anchoring::Clamped;
    let first = 0;
    let last = n_st - 1;

    let design_cw = |d: &DropperSite| h_cw - line.dropper_presag_m[d.index];
    let mut cw_prescribed: Vec<(usize, f64)> = mesh
        .droppers
        .iter()
        .map(|d| (d.station, design_cw(d)))
        .collect();
    let n_droppers = cw_prescribed.len();
    let holds = line.steady_arm.static_load == SteadyArmStatic::HoldsDesignHeight;
    // Support stations whose CW height is prescribed (the ends always are: anchors).
    let cw_support_fixed: Vec<usize> = mesh
        .support_stations
        .iter()
        .copied()
        .filter(|&s| holds || s == first || s == last)
        .collect();
    for &s in &cw_support_fixed {
        cw_prescribed.push((s, h_cw));
    }
    let mw_prescribed: Vec<(usize, f64)> =
        mesh.support_stations.iter().map(|&s| (s, h_mw)).collect();

    let mut lengths: Vec<f64> = vec![line.encumbrance_m; n_droppers];
    let mut iterations = 0;
    loop {
        iterations += 1;
        let dropper_weight: Vec<f64> = lengths
            .iter()
            .map(|l| line.dropper_line_density_kg_per_m * l * g)
            .collect();
        let mut cw_loads = vec![0.0; n_st];
        for (d, w) in mesh.droppers.iter().zip(&dropper_weight) {
            cw_loads[d.station] -= line.clamp_mass_contact_kg * g + 0.5 * w;
        }
        let cw = solve_wire(
            &line.contact,
            &mesh.x_m,
            g,
            &cw_loads,
            &cw_prescribed,
            clamp,
        )?;
        let tension: Vec<f64> = cw.reactions_n[..n_droppers].to_vec();
        let mut mw_loads = vec![0.0; n_st];
        for ((d, w), t) in mesh.droppers.iter().zip(&dropper_weight).zip(&tension) {
            mw_loads[d.station] -= line.clamp_mass_messenger_kg * g + 0.5 * w + t;
        }
        let mw = solve_wire(
            &line.messenger,
            &mesh.x_m,
            g,
            &mw_loads,
            &mw_prescribed,
            clamp,
        )?;
        let new_lengths: Vec<f64> = mesh
            .droppers
            .iter()
            .map(|d| mw.height_m[d.station] - cw.height_m[d.station])
            .collect();
        let change = new_lengths
            .iter()
            .zip(&lengths)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        lengths = new_lengths;
        if change >= 1e-12 && iterations >= 50 {
            return Err(FemError::NoConvergence {
                what: "shape finding (dropper length / weight)",
                iterations,
            });
        }
        if change < 1e-12 {
            if let Some((i, l)) = lengths.iter().enumerate().find(|(_, l)| **l <= 0.0) {
                return Err(FemError::ShapeFinding(format!(
                    "dropper {} of span {} would have length {l:.4} m: the messenger hangs below the contact wire (encumbrance too small for the pre-sag and loads)",
                    mesh.droppers[i].index + 1,
                    mesh.droppers[i].span + 1
                )));
            }
            if let Some((i, t)) = tension.iter().enumerate().find(|(_, t)| **t < 0.0) {
                return Err(FemError::ShapeFinding(format!(
                    "dropper {} of span {} would be in compression ({t:.1} N) in the static state: the design pre-sag cannot be held by tension-only droppers",
                    mesh.droppers[i].index + 1,
                    mesh.droppers[i].span + 1
                )));
            }
            let droppers = mesh
                .droppers
                .iter()
                .zip(&lengths)
                .zip(&tension)
                .map(|((d, &l), &t)| {
                    let k = line.dropper_stiffness.stiffness_n_per_m(l);
                    // Mean tension along the dropper stretches it by T_mean / k.
                    let t_mean = t + 0.5 * line.dropper_line_density_kg_per_m * l * g;
                    DropperState {
                        span: d.span,
                        index: d.index,
                        station: d.station,
                        x_m: mesh.x_m[d.station],
                        length_m: l,
                        tension_n: t,
                        stiffness_n_per_m: k,
                        mass_kg: line.dropper_line_density_kg_per_m * l,
                        unstretched_length_m: l - t_mean / k,
                    }
                })
                .collect();
            let mut steady_arm_force_n = vec![0.0; mesh.support_stations.len()];
            for (i, &s) in mesh.support_stations.iter().enumerate() {
                if let Some(p) = cw_support_fixed.iter().position(|&f| f == s) {
                    steady_arm_force_n[i] = cw.reactions_n[n_droppers + p];
                }
            }
            return Ok(StaticState {
                cw_height_m: cw.height_m,
                mw_height_m: mw.height_m,
                droppers,
                messenger_support_force_n: mw.reactions_n,
                steady_arm_force_n,
                iterations,
            });
        }
    }
}
