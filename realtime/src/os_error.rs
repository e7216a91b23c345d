//! Small helpers turning `errno` values into reportable text.

/// The calling thread's current `errno`.
pub(crate) fn last_errno() -> i32 {
    std::io::Error::last_os_error().raw_os_error().unwrap_or(0)
}

/// The OS description of `errno` (e.g. "Operation not permitted").
pub(crate) fn errno_text(errno: i32) -> String {
    std::io::Error::from_raw_os_error(errno).to_string()
}
