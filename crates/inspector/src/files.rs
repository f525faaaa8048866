//! The files the inspector opens, by kind. Natively they are chosen in a small in-window
//! file browser or dropped on the window (`file_browser`); in a browser, which has no file
//! system, with the page's file picker or dropped on the page, and read into memory
//! (`file_picker`). Both hand the inspector a path to open and its kind.

use std::path::Path;

/// What the inspector says about a dropped file it does not open.
pub(crate) const UNKNOWN_TYPE: &str = "unknown file type (expected .json, .gltf, .glb, .obj, .exr or .hdr)";

/// What a chosen file is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// A scene file, glTF or OBJ model.
    Scene,
    /// An EXR or HDR environment map.
    Environment,
}

impl FileKind {
    /// Extensions (lower case) the kind accepts.
    #[must_use]
    pub fn extensions(self) -> &'static [&'static str] {
        match self {
            Self::Scene => &["json", "gltf", "glb", "obj"],
            Self::Environment => &["exr", "hdr"],
        }
    }

    /// The kind a path's extension belongs to.
    #[must_use]
    pub fn of_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        [Self::Scene, Self::Environment].into_iter().find(|k| k.extensions().contains(&ext.as_str()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_follow_extensions_case_insensitively() {
        assert_eq!(FileKind::of_path(Path::new("a/Fox.GLB")), Some(FileKind::Scene));
        assert_eq!(FileKind::of_path(Path::new("s.json")), Some(FileKind::Scene));
        assert_eq!(FileKind::of_path(Path::new("sky.hdr")), Some(FileKind::Environment));
        assert_eq!(FileKind::of_path(Path::new("sky.exr")), Some(FileKind::Environment));
        assert_eq!(FileKind::of_path(Path::new("notes.txt")), None);
        assert_eq!(FileKind::of_path(Path::new("noext")), None);
    }
}
