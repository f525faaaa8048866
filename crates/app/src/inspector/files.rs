//! Choosing files without a system dialog: a small in-window file browser (a path field
//! plus the folder's entries, filtered by extension) and drag-and-drop onto the window.
//!
//! A native dialog (`rfd`) needs GTK development packages or a desktop portal, neither of
//! which exists on the headless machines this project runs on, so the inspector keeps its
//! own.

use std::path::{Path, PathBuf};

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

    fn title(self) -> &'static str {
        match self {
            Self::Scene => "Open scene (scene .json, glTF, OBJ)",
            Self::Environment => "Open environment (EXR, HDR)",
        }
    }
}

/// The in-window file browser.
#[derive(Debug)]
pub struct FileBrowser {
    kind: Option<FileKind>,
    folder: PathBuf,
    path_text: String,
    entries: Vec<(PathBuf, bool)>,
    listing_error: Option<String>,
}

impl Default for FileBrowser {
    fn default() -> Self {
        let folder = std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."));
        Self {
            kind: None,
            path_text: folder.display().to_string(),
            folder,
            entries: Vec::new(),
            listing_error: None,
        }
    }
}

impl FileBrowser {
    /// Opens the browser for `kind`.
    pub fn open(&mut self, kind: FileKind) {
        self.kind = Some(kind);
        self.refresh();
    }

    /// Whether the browser window is showing.
    #[must_use]
    pub fn is_open(&self) -> bool {
        self.kind.is_some()
    }

    fn navigate(&mut self, folder: PathBuf) {
        self.path_text = folder.display().to_string();
        self.folder = folder;
        self.refresh();
    }

    fn refresh(&mut self) {
        let Some(kind) = self.kind else { return };
        self.entries.clear();
        self.listing_error = None;
        match std::fs::read_dir(&self.folder) {
            Ok(read) => {
                for entry in read.filter_map(Result::ok) {
                    let path = entry.path();
                    let is_dir = path.is_dir();
                    if is_dir || FileKind::of_path(&path) == Some(kind) {
                        self.entries.push((path, is_dir));
                    }
                }
                self.entries.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
            }
            Err(e) => self.listing_error = Some(format!("{}: {e}", self.folder.display())),
        }
    }

    /// Shows the window while open; returns the chosen file and its kind.
    pub fn window_ui(&mut self, ctx: &egui::Context) -> Option<(FileKind, PathBuf)> {
        let kind = self.kind?;
        let mut open = true;
        let mut chosen = None;
        let mut go_to = None;
        egui::Window::new(kind.title()).open(&mut open).default_width(460.0).show(ctx, |ui| {
            ui.horizontal(|ui| {
                if ui.button("Up").clicked() {
                    go_to = self.folder.parent().map(Path::to_path_buf);
                }
                let field = ui.add(egui::TextEdit::singleline(&mut self.path_text).desired_width(320.0));
                let submitted = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                if ui.button("Open").clicked() || submitted {
                    let typed = PathBuf::from(self.path_text.trim());
                    if typed.is_dir() {
                        go_to = Some(typed);
                    } else {
                        chosen = Some(typed);
                    }
                }
            });
            if let Some(error) = &self.listing_error {
                ui.colored_label(ui.visuals().error_fg_color, error);
            }
            egui::ScrollArea::vertical().max_height(320.0).show(ui, |ui| {
                for (path, is_dir) in &self.entries {
                    let name =
                        path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
                    let label = if *is_dir { format!("{name}/") } else { name };
                    if ui.selectable_label(false, label).clicked() {
                        if *is_dir {
                            go_to = Some(path.clone());
                        } else {
                            chosen = Some(path.clone());
                        }
                    }
                }
            });
        });
        if let Some(folder) = go_to {
            self.navigate(folder);
        }
        if !open || chosen.is_some() {
            self.kind = None;
        }
        chosen.map(|path| (kind, path))
    }
}

/// Files dropped on the window this frame, with the kind their extension suggests
/// (`None` for extensions the inspector does not open).
#[must_use]
pub fn dropped_files(ctx: &egui::Context) -> Vec<(Option<FileKind>, PathBuf)> {
    ctx.input(|i| {
        i.raw
            .dropped_files
            .iter()
            .map(|f| f.path().to_path_buf())
            .map(|p| (FileKind::of_path(&p), p))
            .collect()
    })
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
