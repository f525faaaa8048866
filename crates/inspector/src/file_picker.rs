//! Files in a browser, which has no file system: the page's file picker and files dropped
//! on the canvas are read into [`proxygi_scene::memory_files`] under their names, then the
//! main one (a scene `.json` before a model, a model before an environment) is opened, so a
//! scene picked or dropped together with the models and environments it names finds them.

use std::cell::RefCell;
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::Arc;

use wasm_bindgen::closure::Closure;
use wasm_bindgen::JsCast as _;
use wasm_bindgen_futures::JsFuture;

use super::errors::ErrorLog;
use super::files::FileKind;

/// A file read into memory (its name), or why it could not be read.
type Read = Result<PathBuf, (PathBuf, String)>;

/// Reads arriving asynchronously: one batch per pick or drop.
type Arrived = Rc<RefCell<Vec<(Option<FileKind>, Vec<Read>)>>>;

/// The browser's file chooser: a hidden `<input type=file>` per pick, and the page's drops.
#[derive(Default)]
pub struct FilePicker {
    arrived: Arrived,
    ctx: Option<egui::Context>,
}

impl FilePicker {
    /// Opens the browser's file picker for `kind` (several files may be chosen: a scene
    /// and what it names).
    pub fn open(&mut self, kind: FileKind) {
        let Some(document) = web_sys::window().and_then(|w| w.document()) else { return };
        let Ok(input) = document.create_element("input") else { return };
        let Ok(input) = input.dyn_into::<web_sys::HtmlInputElement>() else { return };
        input.set_type("file");
        input.set_multiple(true);
        let accept = match kind {
            // A scene's resources: glTF buffers and textures, OBJ materials, environments.
            FileKind::Scene => ".json,.gltf,.glb,.bin,.obj,.mtl,.png,.jpg,.jpeg,.exr,.hdr",
            FileKind::Environment => ".exr,.hdr",
        };
        input.set_accept(accept);
        let arrived = Rc::clone(&self.arrived);
        let ctx = self.ctx.clone();
        let picked = input.clone();
        // Called once, after which wasm-bindgen frees it (a cancelled pick keeps it).
        let on_change = Closure::once_into_js(move || {
            let files = picked.files().map_or_else(Vec::new, |list| {
                (0..list.length()).filter_map(|i| list.get(i)).collect::<Vec<web_sys::File>>()
            });
            wasm_bindgen_futures::spawn_local(async move {
                let mut reads = Vec::with_capacity(files.len());
                for file in files {
                    reads.push(read_web_file(file).await);
                }
                deliver(&arrived, ctx.as_ref(), Some(kind), reads);
            });
        });
        input.set_onchange(Some(on_change.unchecked_ref()));
        input.click();
    }

    /// The files chosen this frame, with their kind: the main file of each pick or drop
    /// whose reading finished. Starts reading the files dropped on the page this frame;
    /// unreadable and unknown files are reported to `errors`.
    pub fn chosen(&mut self, ctx: &egui::Context, errors: &mut ErrorLog) -> Vec<(FileKind, PathBuf)> {
        self.ctx = Some(ctx.clone());
        let files: Vec<egui::DroppedFileHandle> = ctx.input(|i| i.raw.dropped_files.clone());
        if !files.is_empty() {
            let arrived = Rc::clone(&self.arrived);
            let ctx = ctx.clone();
            wasm_bindgen_futures::spawn_local(async move {
                let mut reads = Vec::with_capacity(files.len());
                for file in files {
                    let path = file.path().to_path_buf();
                    reads.push(match file.bytes_async().await {
                        Ok(bytes) => {
                            proxygi_scene::memory_files::insert(path.clone(), Arc::from(bytes));
                            Ok(path)
                        }
                        Err(message) => Err((path, message)),
                    });
                }
                deliver(&arrived, Some(&ctx), None, reads);
            });
        }
        let batches = std::mem::take(&mut *self.arrived.borrow_mut());
        batches.into_iter().filter_map(|(kind, reads)| main_file(kind, reads, errors)).collect()
    }
}

/// Reads `file` into memory under its name.
async fn read_web_file(file: web_sys::File) -> Read {
    let path = PathBuf::from(file.name());
    match JsFuture::from(file.array_buffer()).await {
        Ok(buffer) => {
            let bytes = js_sys::Uint8Array::new(&buffer).to_vec();
            proxygi_scene::memory_files::insert(path.clone(), Arc::from(bytes));
            Ok(path)
        }
        Err(err) => Err((path, format!("the browser could not read the file: {err:?}"))),
    }
}

fn deliver(arrived: &Arrived, ctx: Option<&egui::Context>, kind: Option<FileKind>, reads: Vec<Read>) {
    arrived.borrow_mut().push((kind, reads));
    if let Some(ctx) = ctx {
        ctx.request_repaint();
    }
}

/// The file of a batch to open: for a pick of `kind`, the first `.json` scene (a scene
/// names its resources) else the first file of that kind; for a drop, the first scene,
/// else the first environment. Unreadable files, and a drop of only unknown files, are
/// reported.
fn main_file(kind: Option<FileKind>, reads: Vec<Read>, errors: &mut ErrorLog) -> Option<(FileKind, PathBuf)> {
    let mut paths = Vec::new();
    for read in reads {
        match read {
            Ok(path) => paths.push(path),
            Err((path, message)) => errors.report_message("Reading the file", Some(path), message),
        }
    }
    let first = |wanted: FileKind| {
        let json = paths.iter().find(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("json")));
        let json = json.filter(|_| wanted == FileKind::Scene);
        json.or_else(|| paths.iter().find(|p| FileKind::of_path(p) == Some(wanted)))
            .map(|p| (wanted, p.clone()))
    };
    let chosen = match kind {
        Some(kind) => first(kind),
        None => first(FileKind::Scene).or_else(|| first(FileKind::Environment)),
    };
    if chosen.is_none() {
        if let Some(path) = paths.first() {
            errors.report_message("Opening the file", Some(path.clone()), super::files::UNKNOWN_TYPE);
        }
    }
    chosen
}
