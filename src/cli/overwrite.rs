//! Output files that must not replace what the user has: a command's own inputs, or a file of
//! another kind. Checked before the work, so a refused run costs nothing.

use anyhow::{Result, bail};
use std::io::Read;
use std::path::Path;

/// Refuses `out` (given by `option`) when it is the same file as one of `inputs`.
///
/// # Errors
/// Naming the option, the file and the input it would replace.
pub fn not_an_input(option: &str, out: &Path, inputs: &[&Path]) -> Result<()> {
    let Ok(out_abs) = std::fs::canonicalize(out) else {
        return Ok(()); // Not there yet: it is no input.
    };
    for input in inputs {
        if std::fs::canonicalize(input).is_ok_and(|i| i == out_abs) {
            bail!(
                "{option} {}: that is the input {}; writing there would destroy it",
                out.display(),
                input.display()
            );
        }
    }
    Ok(())
}

/// Creates the output directory `dir` (given by `option`), refusing a file of that name: called
/// before the work, so that a result is not computed and then lost.
///
/// # Errors
/// Naming the option, the path and why.
pub fn output_dir(option: &str, dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        bail!(
            "{option} {}: is a file, expected a directory for the outputs",
            dir.display()
        );
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        anyhow::anyhow!(
            "{option} {}: cannot create the directory: {e}",
            dir.display()
        )
    })
}

/// Refuses `out` (given by `option`) when its directory does not exist (or is not a
/// directory): checked before the work, so that a result is not computed and then lost.
///
/// # Errors
/// Naming the option, the file and its directory.
pub fn directory_exists(option: &str, out: &Path) -> Result<()> {
    let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) else {
        return Ok(()); // The working directory.
    };
    if !dir.is_dir() {
        let what = if dir.exists() {
            "is not a directory"
        } else {
            "does not exist"
        };
        bail!(
            "{option} {}: its directory {} {what}",
            out.display(),
            dir.display()
        );
    }
    Ok(())
}

/// Refuses `out` (given by `option`) when it exists and does not start with `magic`, the
/// first bytes of the `kind` of file the command writes: a model file may replace a model
/// file, not a config that happens to have its name.
///
/// # Errors
/// Naming the option, the file and what it is not.
pub fn only_replaces(option: &str, out: &Path, magic: &[u8], kind: &str) -> Result<()> {
    let Ok(mut file) = std::fs::File::open(out) else {
        return Ok(());
    };
    if out.is_dir() {
        bail!(
            "{option} {}: is a directory, expected a file name",
            out.display()
        );
    }
    let mut head = vec![0u8; magic.len()];
    let is_kind = file.read_exact(&mut head).is_ok() && head == magic;
    if !is_kind {
        bail!(
            "{option} {}: the file exists and is not {kind}; refusing to overwrite it (remove it \
             or choose another name)",
            out.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inputs_and_files_of_another_kind_are_refused() {
        let dir = std::env::temp_dir().join(format!("catenary-overwrite-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let config = dir.join("line.toml");
        std::fs::write(&config, "schema_version = 1\n").unwrap();
        let model = dir.join("line.modal");
        std::fs::write(&model, b"CATMODAL and the rest").unwrap();
        let new = dir.join("new.modal");
        // The same file under another spelling is still the input.
        let spelled = dir.join(".").join("line.toml");
        let e = not_an_input("-o", &spelled, &[&model, &config]).unwrap_err();
        assert!(e.to_string().contains("that is the input"), "{e}");
        not_an_input("-o", &model, &[&config]).unwrap();
        not_an_input("-o", &new, &[&config]).unwrap();
        let e = only_replaces("-o", &config, b"CATMODAL", "a model file").unwrap_err();
        assert!(e.to_string().contains("is not a model file"), "{e}");
        only_replaces("-o", &model, b"CATMODAL", "a model file").unwrap();
        only_replaces("-o", &new, b"CATMODAL", "a model file").unwrap();
        output_dir("--out", &dir.join("outputs")).unwrap();
        let e = output_dir("--out", &config).unwrap_err();
        assert!(
            e.to_string().contains("is a file, expected a directory"),
            "{e}"
        );
        directory_exists("-o", &new).unwrap();
        directory_exists("-o", Path::new("bare-name.modal")).unwrap();
        let e = directory_exists("-o", &dir.join("missing").join("m.modal")).unwrap_err();
        assert!(e.to_string().contains("missing does not exist"), "{e}");
        let e = directory_exists("-o", &config.join("m.modal")).unwrap_err();
        assert!(
            e.to_string().contains("line.toml is not a directory"),
            "{e}"
        );
        let e = only_replaces("-o", &dir, b"CATMODAL", "a model file").unwrap_err();
        assert!(e.to_string().contains("is a directory"), "{e}");
        // An empty file is not a model file either.
        let empty = dir.join("empty");
        std::fs::write(&empty, b"").unwrap();
        assert!(only_replaces("-o", &empty, b"CATMODAL", "a model file").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
