//! A synthetic reduced model of a given size on the geometry of a real line, for timing the
//! step (benchmarks): the cost of a step depends on the number of modes, pantographs and
//! checked droppers, not on the values of the mode shapes. Not a physical model.

use super::reduced::{ReducedDropper, ReducedModel};
use super::residual::{NONE, Residual};
use crate::fem::{Dof, Structure};

/// A model with `modes` string-like modes (sine shapes over the line, frequencies spread
/// evenly from 1 to 100 Hz, M-normalised for the contact-wire mass) on the stations, droppers and
/// supports of `structure`, and a residual band of realistic width (±40 interface DOFs). The
/// dropper rows are small, so no dropper goes slack: it times the common step (contact only,
/// every dropper in the windows checked).
pub fn synthetic_model(
    structure: &Structure,
    line_density_kg_per_m: f64,
    modes: usize,
) -> ReducedModel {
    let mesh = &structure.mesh;
    let ns = mesh.station_count();
    let length_m = *mesh.x_m.last().unwrap_or(&1.0);
    let amp = (2.0 / (line_density_kg_per_m * length_m)).sqrt();
    let omega2: Vec<f64> = (0..modes)
        .map(|k| {
            let f = 1.0 + 99.0 * (k as f64 + 0.5) / modes as f64;
            (2.0 * std::f64::consts::PI * f).powi(2)
        })
        .collect();
    let damping_per_s = omega2.iter().map(|w2| 0.0125 + 1e-4 * w2).collect();
    let wave = |k: usize| (k / 2 + 1) as f64 * std::f64::consts::PI / length_m;
    let mut cw_w_rows = Vec::with_capacity(ns * modes);
    let mut cw_rot_rows = Vec::with_capacity(ns * modes);
    for s in 0..ns {
        let x = mesh.x_m[s];
        for k in 0..modes {
            let kk = wave(k);
            let free = mesh.dof(s, Dof::ContactW).is_some();
            cw_w_rows.push(if free { amp * (kk * x).sin() } else { 0.0 });
            cw_rot_rows.push(amp * kk * (kk * x).cos());
        }
    }
    let mut dropper_rows = Vec::with_capacity(structure.droppers.len() * modes);
    for d in &structure.droppers {
        let x = mesh.x_m[d.station];
        for k in 0..modes {
            dropper_rows.push(1e-3 * amp * (wave(k) * x + 0.3).sin());
        }
    }
    let mut index = vec![[NONE; 3]; ns];
    let mut dropper_station = vec![false; ns];
    for d in &structure.droppers {
        dropper_station[d.station] = true;
    }
    let mut n = 0u32;
    for s in 0..ns {
        for k in 0..3 {
            if k < 2 || dropper_station[s] {
                index[s][k] = n;
                n += 1;
            }
        }
    }
    let band = 40;
    let values = vec![1e-7; n as usize * (2 * band + 1)];
    ReducedModel {
        line_hash: [0; 32],
        max_frequency_hz: 100.0,
        pseudo_mode_count: 0,
        omega2,
        damping_per_s,
        station_x_m: mesh.x_m.clone(),
        cw_height_m: structure.cw_height_m.clone(),
        cw_slope: structure.cw_slope.clone(),
        cw_w_rows,
        cw_rot_rows,
        support_stations: mesh.support_stations.clone(),
        droppers: structure
            .droppers
            .iter()
            .map(|d| ReducedDropper {
                station: d.station,
                stiffness_n_per_m: d.stiffness_n_per_m,
                damping_n_s_per_m: d.damping_n_s_per_m,
                tension_n: d.tension_n,
            })
            .collect(),
        dropper_rows,
        residual_reach_m: 0.0,
        residual: Residual {
            index,
            band,
            values,
        },
    }
}
