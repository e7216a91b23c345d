//! The dynamic part of `catenary validate en50318`: the four reference cases.

use super::validate::Check;
use anyhow::Result;
use catenary::dynamics::run::{PantographStats, RecordOptions, simulate};
use catenary::modal::ReducedModel;
use catenary::modal::simulate::{ModalRunOptions, simulate_modal};
use catenary::reference::en50318 as en;
use rayon::prelude::*;
use serde::Serialize;

/// Results of one reference case.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    /// Case name.
    pub case: String,
    /// Speed [km/h].
    pub speed_kmh: f64,
    /// Section \[m\].
    pub section_m: (f64, f64),
    /// Statistics per pantograph.
    pub pantographs: Vec<PantographStats>,
    /// Checks against the ranges (empty for the single-pantograph cases).
    pub checks: Vec<Check>,
    /// Simulated time \[s\].
    pub simulated_s: f64,
    /// Degrees of freedom (modes for the modal model).
    pub dofs: usize,
    /// Whether the case ran on the reduced modal model.
    pub modal: bool,
}

/// Runs the four cases in parallel, on the full model or on `model` (the reduced model of the
/// reference line).
pub fn run_cases(model: Option<&ReducedModel>) -> Result<Vec<CaseResult>> {
    en::CASES
        .par_iter()
        .map(|(name, _)| -> Result<CaseResult> {
            let run = en::case(name)?;
            let record = RecordOptions { dropper_every: 0 };
            let out = match model {
                None => simulate(&run, record, &mut |_| {})?,
                Some(m) => {
                    let opts = ModalRunOptions {
                        record,
                        ..ModalRunOptions::default()
                    };
                    simulate_modal(&run, m, opts, &mut |_| {})?.outcome
                }
            };
            let mut checks = Vec::new();
            if let Some((_, ranges)) = en::DOUBLE_RANGES.iter().find(|(c, _)| c == name) {
                for (p, r) in out.stats.iter().zip(ranges) {
                    let f = &p.force;
                    let who = if p.index == 0 {
                        "pantograph 1 (leading)"
                    } else {
                        "pantograph 2 (trailing)"
                    };
                    for (q, v, range) in [
                        ("F_m", f.mean_n, r.mean_n),
                        ("sigma", f.std_n, r.std_n),
                        ("sigma(0-5 Hz)", f.std_0_5hz_n, r.std_0_5hz_n),
                        ("sigma(5-20 Hz)", f.std_5_20hz_n, r.std_5_20hz_n),
                        ("F_max", f.max_n, r.max_n),
                        ("F_min", f.min_n, r.min_n),
                    ] {
                        checks.push(Check::range(q, who, v, range, "N"));
                    }
                }
            }
            Ok(CaseResult {
                case: name.to_string(),
                speed_kmh: run.speed_mps * 3.6,
                section_m: run.section_m,
                pantographs: out.stats,
                checks,
                simulated_s: run.duration_s(),
                dofs: out.dofs,
                modal: model.is_some(),
            })
        })
        .collect()
}

/// Renders one case.
pub fn render(c: &CaseResult) -> String {
    let mut s = format!(
        "\n{} ({:.0} km/h, section {:.0}-{:.0} m, {} {}, {:.1} s simulated)\n",
        c.case,
        c.speed_kmh,
        c.section_m.0,
        c.section_m.1,
        c.dofs,
        if c.modal { "modes" } else { "DOFs" },
        c.simulated_s
    );
    if c.checks.is_empty() {
        let t = super::table::stats_table(&c.pantographs);
        s.push_str("(no acceptance ranges known: reported without a verdict)\n");
        s.push_str(&t.render());
    } else {
        let mut t = super::table::Table::new(&[
            "pantograph",
            "quantity",
            "value [N]",
            "range [N]",
            "verdict",
        ]);
        for k in &c.checks {
            t.row(vec![
                k.point.clone(),
                k.quantity.clone(),
                format!("{:.1}", k.value),
                format!(
                    "{:.1} - {:.1}",
                    k.target - k.tolerance,
                    k.target + k.tolerance
                ),
                if k.pass { "pass".into() } else { "FAIL".into() },
            ]);
        }
        s.push_str(&t.render());
        for p in &c.pantographs {
            s.push_str(&format!(
                "pantograph {}: F_m±3σ {:.1} / {:.1} N, contact loss {:.2} %, max uplift at supports {:.1} mm\n",
                p.index + 1,
                p.force.stat_max_n,
                p.force.stat_min_n,
                p.force.contact_loss_percent,
                p.max_support_uplift_m * 1e3
            ));
        }
    }
    s
}
