//! The Python interpreter with the pinned peers (`CATENARY_PYTHON`, set by
//! tools/test.sh): `None` with a printed reason when unset, a panic when
//! unset under CI.

use std::path::PathBuf;

pub fn python_peer(what: &str) -> Option<std::ffi::OsString> {
    match std::env::var_os("CATENARY_PYTHON") {
        Some(p) => Some(p),
        None if std::env::var_os("CI").is_some() => {
            panic!("CATENARY_PYTHON is unset under CI: run the suite through tools/test.sh")
        }
        None => {
            eprintln!("skipped {what}: CATENARY_PYTHON is unset (tools/test.sh sets it)");
            None
        }
    }
}

/// A script of `tests/python/` in the workspace root.
pub fn script(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/python")
        .join(name)
}
