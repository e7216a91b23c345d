//! [`remove_stale`]: outputs of an earlier run in a reused output directory that this run will
//! not rewrite (a figure per pantograph or per speed, a table written only when there is
//! something to write) would be read as this run's. Each command removes its own patterns
//! before writing; nothing else in the directory is touched.

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// A family of output files: `prefix` + a number + `suffix` (`numbered`), or the one file
/// `prefix` + `suffix`.
#[derive(Debug, Clone, Copy)]
pub struct Family {
    /// The start of the name.
    pub prefix: &'static str,
    /// The end of the name.
    pub suffix: &'static str,
    /// Between them a number (digits only), or nothing.
    pub numbered: bool,
}

impl Family {
    /// One file of this family.
    pub const fn one(prefix: &'static str, suffix: &'static str) -> Self {
        Self {
            prefix,
            suffix,
            numbered: false,
        }
    }

    /// The numbered files of this family.
    pub const fn numbered(prefix: &'static str, suffix: &'static str) -> Self {
        Self {
            prefix,
            suffix,
            numbered: true,
        }
    }

    /// `name` belongs to the family.
    fn holds(&self, name: &str) -> bool {
        let Some(middle) = name
            .strip_prefix(self.prefix)
            .and_then(|rest| rest.strip_suffix(self.suffix))
        else {
            return false;
        };
        if self.numbered {
            !middle.is_empty() && middle.bytes().all(|b| b.is_ascii_digit())
        } else {
            middle.is_empty()
        }
    }
}

/// Removes the files of `dir` (not its subdirectories) in any of `families`; returns them.
///
/// # Errors
/// The directory cannot be listed, or a file cannot be removed (named).
pub fn remove_stale(dir: &Path, families: &[Family]) -> Result<Vec<PathBuf>> {
    let mut removed = Vec::new();
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(removed),
        Err(e) => return Err(e).with_context(|| format!("listing {}", dir.display())),
    };
    for entry in entries {
        let entry = entry.with_context(|| format!("listing {}", dir.display()))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        let ours = families.iter().any(|f| f.holds(name));
        if ours && entry.file_type().is_ok_and(|t| t.is_file()) {
            let path = entry.path();
            std::fs::remove_file(&path)
                .with_context(|| format!("removing the earlier output {}", path.display()))?;
            removed.push(path);
        }
    }
    removed.sort();
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::{Family, remove_stale};

    #[test]
    fn only_the_families_files_go() {
        let dir = std::env::temp_dir().join(format!("catenary-stale-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("contact_force_p9.png")).unwrap(); // a directory
        for f in [
            "contact_force_p1.png",
            "contact_force_p2.png",
            "contact_force_p1.csv",
            "contact_force_p1b.png",
            "notes.png",
            "dropper_forces.csv",
            "dropper_forces_old.csv",
        ] {
            std::fs::write(dir.join(f), "x").unwrap();
        }
        let removed = remove_stale(
            &dir,
            &[
                Family::numbered("contact_force_p", ".png"),
                Family::one("dropper_forces", ".csv"),
            ],
        )
        .unwrap();
        let names: Vec<_> = removed
            .iter()
            .map(|p| p.file_name().unwrap().to_str().unwrap().to_string())
            .collect();
        assert_eq!(
            names,
            [
                "contact_force_p1.png",
                "contact_force_p2.png",
                "dropper_forces.csv"
            ]
        );
        for kept in [
            "notes.png",
            "contact_force_p1.csv",
            "contact_force_p1b.png",
            "dropper_forces_old.csv",
        ] {
            assert!(dir.join(kept).exists(), "{kept}");
        }
        assert!(dir.join("contact_force_p9.png").is_dir());
        assert!(remove_stale(&dir.join("absent"), &[]).unwrap().is_empty());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
