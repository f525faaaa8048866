//! The buffer browser: every intermediate buffer of the pipeline by name (from the
//! renderer's `buffers()`), shown in the viewport through the visualize pass, with a
//! colour map, a value range (manual or fitted to the buffer) and a RenderDoc-like
//! read-out of the value under the cursor.
//!
//! The 16 coefficients of an SH vector (PG07's accumulated log-visibility, eq. 4, and the
//! exponentiated occlusion `O_p`) live in four `Rgba32Float` textures; the browser groups
//! them into one entry and lets the user pick the coefficient `(l, m)`.

use proxygi_passes::{BufferKind, NamedBuffer};

use super::colormap::Colormap;
use super::settings::BufferView;
use super::visualize::{holds_linear_values, Channels, VisualizeParams};

/// One entry of the browser.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum EntryKind {
    /// A single buffer, by index into [`BufferCatalog::buffers`].
    Single(usize),
    /// The four buffers of a 16-coefficient SH vector, by `first_of_four / 4`.
    Sh16([usize; 4]),
}

/// A named entry: a buffer or an SH group.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CatalogEntry {
    /// The buffer's name, or the group's common prefix.
    pub name: String,
    /// What it refers to.
    pub kind: EntryKind,
    /// The (first) buffer's description.
    pub description: &'static str,
}

/// The renderer's buffers and the browser's entries over them.
#[derive(Clone, Debug, Default)]
pub struct BufferCatalog {
    /// Every buffer, as the renderer listed it.
    pub buffers: Vec<NamedBuffer>,
    /// Browser entries in the renderer's order (an SH group where its first member was).
    pub entries: Vec<CatalogEntry>,
}

/// `"accumulate.log_sh.2"` -> `Some("accumulate.log_sh")`; names without a numeric
/// suffix have no group.
fn group_prefix(name: &str) -> Option<&str> {
    let (prefix, suffix) = name.rsplit_once(['.', '_', '[', ' '])?;
    let digits = suffix.trim_end_matches(']');
    (!digits.is_empty() && digits.chars().all(|c| c.is_ascii_digit())).then_some(prefix)
}

impl BufferCatalog {
    /// Groups the SH16 buffers of `buffers` that share a name prefix and cover all four
    /// coefficient blocks; everything else is a single entry.
    #[must_use]
    pub fn new(buffers: Vec<NamedBuffer>) -> Self {
        let mut entries: Vec<CatalogEntry> = Vec::new();
        let mut grouped = vec![false; buffers.len()];
        for (i, b) in buffers.iter().enumerate() {
            if grouped[i] {
                continue;
            }
            if let (BufferKind::Sh16 { .. }, Some(prefix)) = (b.kind, group_prefix(&b.name)) {
                let mut members: [Option<usize>; 4] = [None; 4];
                for (j, other) in buffers.iter().enumerate() {
                    if let BufferKind::Sh16 { first_of_four } = other.kind {
                        let slot = (first_of_four / 4) as usize;
                        if group_prefix(&other.name) == Some(prefix) && slot < 4 && members[slot].is_none() {
                            members[slot] = Some(j);
                        }
                    }
                }
                if let [Some(a), Some(b2), Some(c), Some(d)] = members {
                    for m in [a, b2, c, d] {
                        grouped[m] = true;
                    }
                    entries.push(CatalogEntry {
                        name: prefix.to_owned(),
                        kind: EntryKind::Sh16([a, b2, c, d]),
                        description: b.description,
                    });
                    continue;
                }
            }
            entries.push(CatalogEntry {
                name: b.name.clone(),
                kind: EntryKind::Single(i),
                description: b.description,
            });
        }
        Self { buffers, entries }
    }

    /// The entry named `name`.
    #[must_use]
    pub fn entry(&self, name: &str) -> Option<&CatalogEntry> {
        self.entries.iter().find(|e| e.name == name)
    }

    /// The buffer kind of an entry (an SH group reports its first member's).
    #[must_use]
    pub fn kind_of(&self, entry: &CatalogEntry) -> BufferKind {
        match entry.kind {
            EntryKind::Single(i) | EntryKind::Sh16([i, ..]) => self.buffers[i].kind,
        }
    }

    /// The texture and the visualize parameters that show `entry` as `view` says.
    #[must_use]
    pub fn source<'a>(
        &'a self,
        entry: &CatalogEntry,
        view: &BufferView,
    ) -> (&'a wgpu::Texture, VisualizeParams) {
        let (index, channel) = match entry.kind {
            EntryKind::Single(i) => (i, view.coefficient.min(3)),
            EntryKind::Sh16(members) => {
                let k = view.coefficient.min(15);
                (members[(k / 4) as usize], k % 4)
            }
        };
        let texture = &self.buffers[index].texture;
        let is_sh = matches!(entry.kind, EntryKind::Sh16(_));
        let channels = if view.rgb && !is_sh {
            Channels::Rgb { linear: holds_linear_values(texture.format()) }
        } else {
            Channels::Single(channel)
        };
        (
            texture,
            VisualizeParams { channels, range_min: view.min, range_max: view.max, colormap: view.colormap },
        )
    }

    /// The textures of an SH group in coefficient order, for reading a whole vector.
    #[must_use]
    pub fn sh_textures(&self, entry: &CatalogEntry) -> Option<[&wgpu::Texture; 4]> {
        match entry.kind {
            EntryKind::Sh16(m) => Some(m.map(|i| &self.buffers[i].texture)),
            EntryKind::Single(_) => None,
        }
    }
}

/// The view a freshly selected buffer of `kind` starts with.
#[must_use]
pub fn default_view(kind: BufferKind, name: String) -> BufferView {
    // Quantities without a natural range (SH coefficients, positions, scalars) start with
    // the range fitted to the buffer.
    let (rgb, colormap, min, max, auto_range) = match kind {
        BufferKind::Rgb | BufferKind::Display => (true, Colormap::Grey, 0.0, 1.0, false),
        BufferKind::Vector | BufferKind::NormalDepth => (true, Colormap::Diverging, -1.0, 1.0, false),
        BufferKind::Position => (true, Colormap::Grey, -2.0, 2.0, true),
        BufferKind::Scalar => (false, Colormap::Viridis, 0.0, 1.0, true),
        BufferKind::Weights | BufferKind::Mask => (false, Colormap::Viridis, 0.0, 1.0, false),
        BufferKind::Sh16 { .. } => (false, Colormap::Diverging, -1.0, 1.0, true),
    };
    BufferView { buffer: Some(name), coefficient: 0, rgb, colormap, auto_range, min, max }
}

/// `(l, m)` of SH coefficient index `k` (`k = l*l + l + m`).
#[must_use]
pub fn sh_lm(k: u32) -> (u32, i32) {
    let l = (f64::from(k)).sqrt().floor() as u32;
    (l, k as i32 - (l * l + l) as i32)
}

/// What the browser asks of the app after drawing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BrowserActions {
    /// The selection changed.
    pub selection_changed: bool,
    /// "Fit" was pressed: fit the range to the buffer once.
    pub fit_range: bool,
}

/// The hovered texel's values, as last read back.
#[derive(Clone, Debug, PartialEq)]
pub struct HoverReadout {
    /// Which entry and texel they belong to.
    pub entry: String,
    /// Texel column and row in the buffer.
    pub texel: (u32, u32),
    /// Per-source values (one source; four for an SH group) or the error.
    pub values: Vec<Result<Vec<f32>, String>>,
}

impl HoverReadout {
    /// One line for the viewport: the entry, the texel and every value.
    #[must_use]
    pub fn line(&self) -> String {
        let values: Vec<String> = self
            .values
            .iter()
            .map(|v| match v {
                Ok(v) => v.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>().join(" "),
                Err(e) => e.clone(),
            })
            .collect();
        format!("{} ({}, {}): {}", self.entry, self.texel.0, self.texel.1, values.join(" | "))
    }
}

fn format_values(values: &[f32]) -> String {
    let parts: Vec<String> = values.iter().map(|v| format!("{v:.5}")).collect();
    parts.join(", ")
}

/// Draws the browser; edits `view` and reports what the app must do.
pub fn browser_ui(
    ui: &mut egui::Ui,
    catalog: &BufferCatalog,
    view: &mut BufferView,
    hover: Option<&HoverReadout>,
) -> BrowserActions {
    let mut actions = BrowserActions::default();
    let selected_name = view.buffer.clone();
    let selected_text = selected_name.clone().unwrap_or_else(|| "final image".to_owned());
    // Tall enough for the whole catalog on a usual window.
    let combo = egui::ComboBox::from_label("buffer").selected_text(&selected_text).width(240.0).height(600.0);
    combo.show_ui(ui, |ui| {
        if ui.selectable_label(selected_name.is_none(), "final image").clicked() && selected_name.is_some() {
            view.buffer = None;
            actions.selection_changed = true;
        }
        for entry in &catalog.entries {
            let is_sh = matches!(entry.kind, EntryKind::Sh16(_));
            let label = if is_sh { format!("{} (SH16)", entry.name) } else { entry.name.clone() };
            let selected = selected_name.as_deref() == Some(entry.name.as_str());
            if ui.selectable_label(selected, label).on_hover_text(entry.description).clicked() && !selected {
                *view = default_view(catalog.kind_of(entry), entry.name.clone());
                actions.selection_changed = true;
            }
        }
    });

    let Some(entry) = view.buffer.as_deref().and_then(|n| catalog.entry(n)) else {
        ui.weak("The viewport shows the final image.");
        return actions;
    };
    ui.weak(entry.description);
    let is_sh = matches!(entry.kind, EntryKind::Sh16(_));
    if is_sh {
        ui.horizontal(|ui| {
            ui.label("coefficient");
            ui.add(egui::Slider::new(&mut view.coefficient, 0..=15));
            let (l, m) = sh_lm(view.coefficient);
            ui.label(format!("l = {l}, m = {m}"));
        });
    } else {
        ui.horizontal(|ui| {
            ui.checkbox(&mut view.rgb, "RGB");
            ui.add_enabled_ui(!view.rgb, |ui| {
                for (c, name) in ["R", "G", "B", "A"].iter().enumerate() {
                    ui.selectable_value(&mut view.coefficient, c as u32, *name);
                }
            });
        });
    }
    ui.add_enabled_ui(is_sh || !view.rgb, |ui| {
        egui::ComboBox::from_label("colour map").selected_text(view.colormap.label()).show_ui(ui, |ui| {
            for map in Colormap::ALL {
                ui.selectable_value(&mut view.colormap, map, map.label());
            }
        });
    });
    ui.horizontal(|ui| {
        let speed = ((view.max - view.min).abs() * 0.005).max(1e-4);
        ui.label("min");
        ui.add(egui::DragValue::new(&mut view.min).speed(speed).max_decimals(5));
        ui.label("max");
        ui.add(egui::DragValue::new(&mut view.max).speed(speed).max_decimals(5));
        ui.checkbox(&mut view.auto_range, "auto");
        actions.fit_range = ui.button("Fit").on_hover_text("Fit the range to the buffer's values").clicked();
    });
    colorbar_ui(ui, view);

    match hover.filter(|h| h.entry == entry.name) {
        Some(h) => {
            ui.label(format!("texel ({}, {})", h.texel.0, h.texel.1));
            for (k, value) in h.values.iter().enumerate() {
                let text = match value {
                    Ok(v) if is_sh => format!("c{}..{}: {}", 4 * k, 4 * k + 3, format_values(v)),
                    Ok(v) => format_values(v),
                    Err(e) => e.clone(),
                };
                ui.monospace(text);
            }
        }
        None => {
            ui.weak("Hover the viewport to read values.");
        }
    }
    actions
}

/// A strip showing the colour map over the range.
fn colorbar_ui(ui: &mut egui::Ui, view: &BufferView) {
    if view.rgb {
        return;
    }
    let (rect, _) =
        ui.allocate_exact_size(egui::vec2(ui.available_width().min(260.0), 12.0), egui::Sense::hover());
    let steps = 64;
    for k in 0..steps {
        let t0 = k as f32 / steps as f32;
        let x0 = rect.left() + t0 * rect.width();
        let x1 = rect.left() + (k + 1) as f32 / steps as f32 * rect.width();
        let r = egui::Rect::from_min_max(egui::pos2(x0, rect.top()), egui::pos2(x1, rect.bottom()));
        ui.painter().rect_filled(r, 0.0, view.colormap.color32(t0 + 0.5 / steps as f32));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sh_indices_map_to_bands_and_orders() {
        // k = l*l + l + m (the project's convention).
        assert_eq!(sh_lm(0), (0, 0));
        assert_eq!(sh_lm(1), (1, -1));
        assert_eq!(sh_lm(3), (1, 1));
        assert_eq!(sh_lm(6), (2, 0));
        assert_eq!(sh_lm(9), (3, -3));
        assert_eq!(sh_lm(15), (3, 3));
    }

    #[test]
    fn group_prefixes_need_a_numeric_suffix() {
        assert_eq!(group_prefix("accumulate.log_sh.2"), Some("accumulate.log_sh"));
        assert_eq!(group_prefix("o_p[3]"), Some("o_p"));
        assert_eq!(group_prefix("receivers.position"), None);
        assert_eq!(group_prefix("plain"), None);
    }
}
