//! The recovery and sweep of what killed runs left in a folder (see [`super`]).

use super::*;

/// Rolls back the commits killed runs left half-done, then removes stale temporary
/// files (see the module docs). Returns what it restored and removed.
pub(super) fn recover_and_sweep(folder: &Folder) -> Vec<PathBuf> {
    let mut touched = Vec::new();
    let names: Vec<String> = std::fs::read_dir(folder.base())
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .filter_map(|e| e.file_name().to_str().map(String::from))
        .collect();
    for name in names
        .iter()
        .filter(|n| n.starts_with(crate::export::stage::TEMP_PREFIX) && n.ends_with(JOURNAL_SUFFIX))
    {
        let path = folder.at(name);
        if let Ok(Some(text)) =
            safe_fs::read_bounded(&path, crate::export::stage::JOURNAL_MAX_BYTES)
        {
            for entry in crate::export::stage::parse_journal(&text) {
                let target = folder.at(&entry.target);
                match &entry.backup {
                    Some(b) if safe_fs::entry(&folder.at(b)).is_some_and(|(_, r)| r) => {
                        if std::fs::rename(folder.at(b), &target).is_ok() {
                            touched.push(folder.shown_at(&entry.target));
                        }
                    }
                    Some(_) => {}
                    None => {
                        if safe_fs::entry(&target).is_some_and(|(_, r)| r)
                            && std::fs::remove_file(&target).is_ok()
                        {
                            touched.push(folder.shown_at(&entry.target));
                        }
                    }
                }
            }
        }
        if std::fs::remove_file(&path).is_ok() {
            touched.push(folder.shown_at(name));
        }
    }
    for e in std::fs::read_dir(folder.base())
        .into_iter()
        .flatten()
        .flatten()
    {
        let name = e.file_name();
        let Some(name) = name.to_str() else { continue };
        let regular = e.file_type().map(|t| t.is_file()).unwrap_or(false);
        if regular && is_temp_name(name) && std::fs::remove_file(folder.at(name)).is_ok() {
            touched.push(folder.shown_at(name));
        }
    }
    touched
}
