//! Progress bars on stderr. indicatif draws nothing when stderr is not a terminal, so piped or
//! batch (Slurm) runs get clean logs.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar over `len` items (cases), showing `done/len`.
pub fn count_bar(len: u64, message: &str) -> ProgressBar {
    styled(len, message, "{msg} [{bar:40}] {pos}/{len} eta {eta}")
}

/// A bar over a fraction (set positions 0–1000), showing the percentage.
pub fn fraction_bar(message: &str) -> ProgressBar {
    styled(1000, message, "{msg} [{bar:40}] {percent}% eta {eta}")
}

fn styled(len: u64, message: &str, template: &str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message(message.to_owned());
    bar
}
