//! Files held in memory instead of on a file system: what a browser user picked or dropped
//! (the web build has no file system). Every loader reads through [`crate::limits`], which
//! looks here first, so a scene file opened together with the models and environments it
//! names finds them.
//!
//! A path is found by its exact name, else by its file name alone (the browser gives file
//! names without folders, so a scene's `../models/Fox.glb` finds a picked `Fox.glb`). With
//! nothing inserted (the native build), reads go to the file system as before.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, PoisonError};

static FILES: Mutex<BTreeMap<PathBuf, Arc<[u8]>>> = Mutex::new(BTreeMap::new());

/// Holds `bytes` as the file `path` (replacing an earlier one of that name).
pub fn insert(path: impl Into<PathBuf>, bytes: Arc<[u8]>) {
    FILES.lock().unwrap_or_else(PoisonError::into_inner).insert(path.into(), bytes);
}

/// The bytes held for `path`: by its exact name, else by its file name.
#[must_use]
pub fn get(path: &Path) -> Option<Arc<[u8]>> {
    let files = FILES.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some(bytes) = files.get(path) {
        return Some(Arc::clone(bytes));
    }
    let name = path.file_name()?;
    files.iter().find(|(p, _)| p.file_name() == Some(name)).map(|(_, bytes)| Arc::clone(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn found_by_exact_path_then_by_file_name() {
        insert("memory-test/scene.json", Arc::from(&b"{}"[..]));
        insert("memory-test-other.glb", Arc::from(&b"glTF"[..]));
        assert_eq!(get(Path::new("memory-test/scene.json")).as_deref(), Some(&b"{}"[..]));
        assert_eq!(get(Path::new("../models/memory-test-other.glb")).as_deref(), Some(&b"glTF"[..]));
        assert!(get(Path::new("memory-test/absent.exr")).is_none());
    }

    #[test]
    fn loaders_read_memory_files() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        insert("memory-test-triangle.obj", Arc::from(&obj[..]));
        let model = crate::load_obj(Path::new("picked/memory-test-triangle.obj")).expect("loads from memory");
        assert_eq!(model.primitives.len(), 1);
    }
}
