//! Choosing files without a system dialog: a small in-window file browser (a path field
//! plus the folder's entries, filtered by extension) and drag-and-drop onto the window.
//!
//! A native dialog (`rfd`) needs GTK development packages or a desktop portal, neither of
//! which exists on the headless machines this project runs on, so the inspector keeps its
//! own.

use std::path::{Path, PathBuf};

use super::errors::ErrorLog;
use super::files::{FileKind, UNKNOWN_TYPE};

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
        egui::Window::new(title(kind)).open(&mut open).default_width(460.0).show(ctx, |ui| {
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

    /// The files chosen this frame, with their kind: those dropped on the window (others
    /// are reported to `errors`), then the one chosen in the browser window.
    pub fn chosen(&mut self, ctx: &egui::Context, errors: &mut ErrorLog) -> Vec<(FileKind, PathBuf)> {
        let paths: Vec<PathBuf> =
            ctx.input(|i| i.raw.dropped_files.iter().map(|f| f.path().to_path_buf()).collect());
        let mut chosen: Vec<_> =
            paths.into_iter().filter_map(|p| Some((of_dropped(&p, errors)?, p))).collect();
        chosen.extend(self.window_ui(ctx));
        chosen
    }
}

/// The browser window's title for `kind`.
fn title(kind: FileKind) -> &'static str {
    match kind {
        FileKind::Scene => "Open scene (scene .json, glTF, OBJ)",
        FileKind::Environment => "Open environment (EXR, HDR)",
    }
}

/// The kind of a dropped file, reported as unknown when its extension fits neither.
fn of_dropped(path: &Path, errors: &mut ErrorLog) -> Option<FileKind> {
    let kind = FileKind::of_path(path);
    if kind.is_none() {
        errors.report_message("Opening the dropped file", Some(path.to_path_buf()), UNKNOWN_TYPE);
    }
    kind
}
