//! Runs one run file and prints its statistics (a development aid; `catenary simulate` is the
//! full command).
use catenary::dynamics::run::{RecordOptions, simulate};
use catenary::spec::RunSpec;

fn main() -> anyhow::Result<()> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "configs/runs/en50318-double-320.toml".into());
    let run = RunSpec::load(std::path::Path::new(&path))?;
    let t0 = std::time::Instant::now();
    let out = simulate(&run, RecordOptions { dropper_every: 0 }, &mut |_| {})?;
    let wall = t0.elapsed().as_secs_f64();
    println!(
        "dofs {} steps {} wall {:.2} s simulated {:.2} s RTF {:.2}",
        out.dofs,
        out.counters.steps,
        wall,
        run.duration_s(),
        run.duration_s() / wall
    );
    println!("{:?}", out.counters);
    for s in &out.stats {
        let f = &s.force;
        println!(
            "p{} Fm {:.1} sigma {:.1} s05 {:.1} s520 {:.1} max {:.1} min {:.1} loss {:.2}% uplift {:.1} mm",
            s.index,
            f.mean_n,
            f.std_n,
            f.std_0_5hz_n,
            f.std_5_20hz_n,
            f.max_n,
            f.min_n,
            f.contact_loss_percent,
            s.max_support_uplift_m * 1e3
        );
    }
    Ok(())
}
