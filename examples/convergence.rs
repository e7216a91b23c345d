//! Convergence and sensitivity study of a run: time step halved, element length halved, and
//! (for the EN 50318 line) line length and evaluation section changed. Prints a Markdown table
//! of the statistics of every pantograph and the relative change against the base case.
//!
//! `cargo run --release --example convergence -- configs/runs/en50318-double-320.toml`
//! (`… sensitivity` for line length and section, `… lead-in` for the section moved 0–12
//! spans later on a line 16 spans longer, same starts, `… long-section` the same with a
//! section of 16 spans, `… parameters` for the unconfirmed line
//! parameters: clamp masses, steady arm, messenger-support damper, Rayleigh damping; `… fine`
//! for a quarter of the time step and of the element length, to see where F_min converges).
use catenary::dynamics::run::{PantographStats, RecordOptions, simulate};
use catenary::spec::{Run, RunSpec};
use rayon::prelude::*;

fn variant(base: &Run, label: &str) -> (String, Run) {
    let mut r = base.clone();
    match label {
        "dt/2" => r.time_step_s *= 0.5,
        "h/2" => r.line = r.line.with_element_length(r.line.element_length_m * 0.5),
        "dt/2, h/2" => {
            r.time_step_s *= 0.5;
            r.line = r.line.with_element_length(r.line.element_length_m * 0.5);
        }
        "dt/4" => r.time_step_s *= 0.25,
        "h/4" => r.line = r.line.with_element_length(r.line.element_length_m * 0.25),
        "dt/4, h/4" => {
            r.time_step_s *= 0.25;
            r.line = r.line.with_element_length(r.line.element_length_m * 0.25);
        }
        "+4 spans" => r.line = r.line.with_span_count(r.line.span_count() + 4),
        "section -1 span at its end" => r.section_m.1 -= r.line.span_lengths_m[0],
        "start +half span" => r.trailing_start_m += 0.5 * r.line.span_lengths_m[0],
        // A longer lead-in: the same starts, the section k spans later on a line 16 spans
        // longer (the far end then stays out of reach).
        // "…, 16-span section": the section twice as long (the line 24 spans longer).
        l if l.starts_with("lead-in +") => {
            let (shift, long) = match l.strip_suffix(", 16-span section") {
                Some(head) => (head, true),
                None => (l, false),
            };
            let k: f64 = shift["lead-in +".len()..]
                .trim_end_matches(" spans")
                .trim_end_matches(" span")
                .parse()
                .expect("lead-in +K span(s)");
            let span = r.line.span_lengths_m[0];
            r.line = r
                .line
                .with_span_count(r.line.span_count() + if long { 24 } else { 16 });
            let length = r.section_m.1 - r.section_m.0;
            r.section_m.0 += k * span;
            r.section_m.1 = r.section_m.0 + if long { 2.0 * length } else { length };
        }
        "section shifted -1 span" => {
            r.section_m.0 -= r.line.span_lengths_m[0];
            r.section_m.1 -= r.line.span_lengths_m[0];
        }
        "clamp masses swapped" => {
            let l = &mut r.line;
            std::mem::swap(&mut l.clamp_mass_contact_kg, &mut l.clamp_mass_messenger_kg);
        }
        "steady-arm stiffness x0.5" => r.line.steady_arm.vertical_stiffness_n_per_m *= 0.5,
        "steady-arm stiffness x2" => r.line.steady_arm.vertical_stiffness_n_per_m *= 2.0,
        "steady-arm mass x0.5" => r.line.steady_arm.mass_kg *= 0.5,
        "MW support damper 0" => r.line.messenger_support.damping_n_s_per_m = 0.0,
        "Rayleigh alpha 0" => r.line.rayleigh_alpha_per_s = 0.0,
        "Rayleigh beta 0" => r.line.rayleigh_beta_s = 0.0,
        _ => {}
    }
    (label.to_string(), r)
}

fn row(label: &str, s: &[PantographStats], base: Option<&[PantographStats]>) -> String {
    let mut out = format!("| {label} |");
    for (i, p) in s.iter().enumerate() {
        let f = &p.force;
        let vals = [
            f.mean_n,
            f.std_n,
            f.std_0_5hz_n,
            f.std_5_20hz_n,
            f.max_n,
            f.min_n,
        ];
        for (k, v) in vals.iter().enumerate() {
            match base {
                Some(b) => {
                    let bf = &b[i].force;
                    let bv = [
                        bf.mean_n,
                        bf.std_n,
                        bf.std_0_5hz_n,
                        bf.std_5_20hz_n,
                        bf.max_n,
                        bf.min_n,
                    ][k];
                    out.push_str(&format!(" {v:.1} ({:+.2} %) |", 100.0 * (v - bv) / bv));
                }
                None => out.push_str(&format!(" {v:.1} |")),
            }
        }
    }
    out
}

fn main() -> anyhow::Result<()> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "configs/runs/en50318-double-320.toml".into());
    let which = std::env::args()
        .nth(2)
        .unwrap_or_else(|| "convergence".into());
    let base = RunSpec::load(std::path::Path::new(&path))?;
    let labels: Vec<&str> = if which == "parameters" {
        vec![
            "base",
            "clamp masses swapped",
            "steady-arm stiffness x0.5",
            "steady-arm stiffness x2",
            "steady-arm mass x0.5",
            "MW support damper 0",
            "Rayleigh alpha 0",
            "Rayleigh beta 0",
        ]
    } else if which == "sensitivity" {
        vec![
            "base",
            "+4 spans",
            "section -1 span at its end",
            "start +half span",
            "section shifted -1 span",
        ]
    } else if which == "lead-in" {
        vec![
            "base",
            "lead-in +0 spans",
            "lead-in +1 span",
            "lead-in +2 spans",
            "lead-in +3 spans",
            "lead-in +4 spans",
            "lead-in +6 spans",
            "lead-in +8 spans",
            "lead-in +10 spans",
            "lead-in +12 spans",
        ]
    } else if which == "long-section" {
        vec![
            "base",
            "lead-in +0 spans, 16-span section",
            "lead-in +4 spans, 16-span section",
            "lead-in +6 spans, 16-span section",
            "lead-in +8 spans, 16-span section",
        ]
    } else if which == "fine" {
        vec!["base", "dt/2, h/2", "dt/4", "h/4", "dt/4, h/4"]
    } else {
        vec!["base", "dt/2", "h/2", "dt/2, h/2"]
    };
    let results: Vec<(String, Vec<PantographStats>)> = labels
        .par_iter()
        .map(|l| {
            let (label, r) = variant(&base, l);
            let out =
                simulate(&r, RecordOptions { dropper_every: 0 }, &mut |_| {}).expect("run failed");
            (label, out.stats)
        })
        .collect();
    println!(
        "{} (dt = {} s, element {} m, {} spans, section {:.0}-{:.0} m)\n",
        base.name,
        base.time_step_s,
        base.line.element_length_m,
        base.line.span_count(),
        base.section_m.0,
        base.section_m.1
    );
    let mut head = "| variant |".to_string();
    let mut sep = "|---|".to_string();
    for p in 0..results[0].1.len() {
        for q in ["F_m", "σ", "σ(0-5)", "σ(5-20)", "F_max", "F_min"] {
            head.push_str(&format!(" p{} {q} |", p + 1));
            sep.push_str("---|");
        }
    }
    println!("{head}\n{sep}");
    let b = &results[0].1;
    for (i, (label, s)) in results.iter().enumerate() {
        println!("{}", row(label, s, if i == 0 { None } else { Some(b) }));
    }
    Ok(())
}
