//! The static report: dropper lengths and forces, pre-sag and elasticity of a span in the
//! middle of the line.

use super::nonlinear::solve_static;
use super::shape::{DropperState, StaticState, find_shape};
use crate::fem::factor::Cholesky;
use crate::fem::{Dof, FemError, Mesh, Structure};
use crate::model::Line;

/// Default test force for elasticity \[N\].
pub const DEFAULT_ELASTICITY_FORCE_N: f64 = 200.0;

/// One evaluation point of the middle span.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SpanPoint {
    /// `support`, `dropper 3`, `mid-span`, …
    pub label: String,
    /// Position from the span's first support \[m\].
    pub x_in_span_m: f64,
    /// Position along the line \[m\].
    pub x_m: f64,
    /// Pre-sag of the contact wire below its design height at the supports \[m\].
    pub presag_m: f64,
    /// Design pre-sag at this point \[m\] (0 at the supports).
    pub design_presag_m: f64,
    /// Static uplift under the test force divided by the force [m/N].
    pub elasticity_m_per_n: f64,
    /// Elasticity of the linear model (every dropper taut, able to push) [m/N], for comparison
    /// with tools that linearise.
    pub linear_elasticity_m_per_n: f64,
    /// Droppers slack under the test force at this point.
    pub slack_droppers: usize,
    /// Contact-wire height \[m\].
    pub cw_height_m: f64,
    /// Messenger height \[m\].
    pub mw_height_m: f64,
}

/// Everything `catenary static` reports.
#[derive(Debug, Clone, serde::Serialize)]
pub struct StaticReport {
    /// Line name.
    pub line: String,
    /// Number of spans and stations, DOFs.
    pub spans: usize,
    /// Mesh stations.
    pub stations: usize,
    /// Free degrees of freedom.
    pub dofs: usize,
    /// Shape-finding iterations.
    pub shape_iterations: usize,
    /// Index of the evaluated (middle) span.
    pub evaluated_span: usize,
    /// Test force for the elasticity \[N\].
    pub elasticity_force_n: f64,
    /// Droppers of the evaluated span.
    pub droppers: Vec<DropperState>,
    /// Evaluation points of the evaluated span.
    pub points: Vec<SpanPoint>,
    /// Messenger support force at the evaluated span's first support \[N\].
    pub messenger_support_force_n: f64,
    /// Steady-arm static force at the evaluated span's first support \[N\].
    pub steady_arm_force_n: f64,
}

/// A line prepared for analysis: mesh, static state and assembled structure.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The mesh.
    pub mesh: Mesh,
    /// Static state under gravity.
    pub state: StaticState,
    /// Structure linearised about it.
    pub structure: Structure,
}

/// Meshes the line, finds its static shape and assembles the structure.
pub fn prepare(line: &Line) -> Result<Prepared, FemError> {
    Mesh::check_size(line)?;
    let mesh = Mesh::new(line);
    let state = find_shape(line, &mesh)?;
    let structure = Structure::assemble(line, &mesh, &state)?;
    Ok(Prepared {
        mesh,
        state,
        structure,
    })
}

/// Evaluation points of span `span`: both supports, every dropper and the mid-span.
pub fn span_points(line: &Line, mesh: &Mesh, span: usize) -> Vec<(String, f64, usize)> {
    let len = line.span_lengths_m[span];
    let mut pts: Vec<(String, f64, usize)> =
        vec![("support".into(), 0.0, mesh.support_stations[span])];
    let mid = 0.5 * len;
    let mut mid_done = false;
    for (i, p) in line.dropper_positions_m.iter().enumerate() {
        if !mid_done && *p > mid + 1e-9 {
            pts.push(("mid-span".into(), mid, mesh.midspan_stations[span]));
            mid_done = true;
        }
        let label = if (p - mid).abs() < 1e-9 {
            mid_done = true;
            format!("dropper {} (mid-span)", i + 1)
        } else {
            format!("dropper {}", i + 1)
        };
        let st = mesh.droppers[span * line.dropper_positions_m.len() + i].station;
        pts.push((label, *p, st));
    }
    if !mid_done {
        pts.push(("mid-span".into(), mid, mesh.midspan_stations[span]));
    }
    pts.push(("support".into(), len, mesh.support_stations[span + 1]));
    pts
}

/// Full static analysis of `line`: shape, then elasticity under `force_n` at each point of the
/// middle span.
pub fn analyse(line: &Line, force_n: f64) -> Result<StaticReport, FemError> {
    // The evaluated span's supports must be inner supports: the line's ends are pinned, so a
    // point there carries no load (and one or two spans have no inner span).
    if line.span_count() < 3 {
        return Err(FemError::Unsuitable(format!(
            "the static analysis evaluates the middle span between two inner supports: \
             `spans` needs at least 3 spans, found {}",
            line.span_count()
        )));
    }
    let p = prepare(line)?;
    let span = line.middle_span();
    let x0 = line.support_positions_m()[span];
    let n = p.structure.dof_count();
    let mut points = Vec::new();
    let linear = Cholesky::new(&p.structure.stiffness)?;
    for (label, x_in, st) in span_points(line, &p.mesh, span) {
        let mut f = vec![0.0; n];
        let dof = p.mesh.dof(st, Dof::ContactW).ok_or_else(|| {
            FemError::Assembly(format!("station {st} has no free contact-wire DOF"))
        })?;
        f[dof] = force_n;
        let sol = solve_static(&p.structure, &f)?;
        let mut lin = f.clone();
        linear.solve_in_place(&mut lin);
        let design = design_presag(line, span, x_in);
        points.push(SpanPoint {
            label,
            x_in_span_m: x_in,
            x_m: x0 + x_in,
            presag_m: line.contact_wire_height_m - p.state.cw_height_m[st],
            design_presag_m: design,
            elasticity_m_per_n: sol.u[dof] / force_n,
            linear_elasticity_m_per_n: lin[dof] / force_n,
            slack_droppers: sol.slack.len(),
            cw_height_m: p.state.cw_height_m[st],
            mw_height_m: p.state.mw_height_m[st],
        });
    }
    let nd = line.dropper_positions_m.len();
    Ok(StaticReport {
        line: line.name.clone(),
        spans: line.span_count(),
        stations: p.mesh.station_count(),
        dofs: n,
        shape_iterations: p.state.iterations,
        evaluated_span: span,
        elasticity_force_n: force_n,
        droppers: p.state.droppers[span * nd..(span + 1) * nd].to_vec(),
        points,
        messenger_support_force_n: p.state.messenger_support_force_n[span],
        steady_arm_force_n: p.state.steady_arm_force_n[span],
    })
}

/// Design pre-sag at `x_in_span_m`: the given values at the droppers, 0 at the supports, and
/// linear between (only used to label points that are not droppers).
pub fn design_presag(line: &Line, span: usize, x_in_span_m: f64) -> f64 {
    let mut xs = vec![0.0];
    let mut ys = vec![0.0];
    for (x, y) in line.dropper_positions_m.iter().zip(&line.dropper_presag_m) {
        xs.push(*x);
        ys.push(*y);
    }
    xs.push(line.span_lengths_m[span]);
    ys.push(0.0);
    for i in 0..xs.len() - 1 {
        if x_in_span_m <= xs[i + 1] + 1e-12 {
            let t = (x_in_span_m - xs[i]) / (xs[i + 1] - xs[i]);
            return ys[i] + t * (ys[i + 1] - ys[i]);
        }
    }
    0.0
}
