//! Helpers of the iceoryx2 tests: service-name prefixes unique to a test,
//! a process and a run, so that parallel tests and re-runs never share
//! services (iceoryx2 keeps them in /dev/shm and /tmp/iceoryx2 while any
//! process holds them, and removes them when the last one drops).

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

/// `catenary-test/<what>-<pid>-<nanos>-<n>`.
pub fn unique_prefix(what: &str) -> String {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    format!("catenary-test/{what}-{}-{nanos}-{n}", std::process::id())
}
