//! Plain-text tables for terminal reports.

/// A table with a header row; columns are right-aligned except the first.
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column titles.
    pub fn new(header: &[&str]) -> Self {
        Self {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Adds a row.
    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    /// Renders the table.
    pub fn render(&self) -> String {
        let n = self.header.len();
        let mut w = vec![0; n];
        for r in std::iter::once(&self.header).chain(&self.rows) {
            for (i, c) in r.iter().enumerate().take(n) {
                w[i] = w[i].max(c.chars().count());
            }
        }
        let mut out = String::new();
        let fmt_row = |r: &Vec<String>, out: &mut String| {
            for (i, c) in r.iter().enumerate().take(n) {
                let pad = w[i] - c.chars().count();
                if i == 0 {
                    out.push_str(c);
                    out.push_str(&" ".repeat(pad));
                } else {
                    out.push_str("  ");
                    out.push_str(&" ".repeat(pad));
                    out.push_str(c);
                }
            }
            out.push('\n');
        };
        fmt_row(&self.header, &mut out);
        let total: usize = w.iter().sum::<usize>() + 2 * (n - 1);
        out.push_str(&"-".repeat(total));
        out.push('\n');
        for r in &self.rows {
            fmt_row(r, &mut out);
        }
        out
    }
}

/// The EN 50318 statistics of each pantograph as a table (forces in N).
pub fn stats_table(pantographs: &[catenary::dynamics::run::PantographStats]) -> Table {
    let mut t = Table::new(&[
        "pantograph",
        "F_m",
        "sigma",
        "s(0-5)",
        "s(5-20)",
        "F_m+3s",
        "F_m-3s",
        "F_max",
        "F_min",
        "loss [%]",
        "uplift [mm]",
    ]);
    for p in pantographs {
        let f = &p.force;
        t.row(vec![
            format!("{} ({:.0} m behind)", p.index + 1, p.behind_leading_m),
            format!("{:.1}", f.mean_n),
            format!("{:.1}", f.std_n),
            format!("{:.1}", f.std_0_5hz_n),
            format!("{:.1}", f.std_5_20hz_n),
            format!("{:.1}", f.stat_max_n),
            format!("{:.1}", f.stat_min_n),
            format!("{:.1}", f.max_n),
            format!("{:.1}", f.min_n),
            format!("{:.2}", f.contact_loss_percent),
            format!("{:.1}", p.max_support_uplift_m * 1e3),
        ]);
    }
    t
}

/// The interval table of the three formulas: one row per formula and `k` (lengths in m).
pub fn interval_table(table: &catenary::method::intervals::IntervalTable) -> Table {
    let mut t = Table::new(&["formula", "k", "optimal [m]", "bad [m]"]);
    let cell = |v: Option<f64>| v.map_or_else(|| "-".to_owned(), |m| format!("{m:.1}"));
    for r in &table.rows {
        t.row(vec![
            r.formula.name().to_owned(),
            r.k.to_string(),
            cell(r.optimal_m),
            cell(r.bad_m),
        ]);
    }
    t
}
