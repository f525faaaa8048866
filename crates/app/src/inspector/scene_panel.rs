//! The scene panel: built-in scenes and files, the lighting, the animation clock, and the
//! proxies (PG07 section 3) with their overlays, selection and radius.

use proxygi_core::Proxy;
use proxygi_scene::Scene;

use super::files::FileKind;
use super::settings::InspectorSettings;

/// The animation clock.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    /// Scene time, seconds.
    pub time: f32,
    /// Length of the longest clip (0: nothing moves).
    pub duration: f32,
}

impl Clock {
    /// Advances by `dt` wall-clock seconds at `speed`, looping over the duration.
    pub fn advance(&mut self, dt: f32, speed: f32) {
        if self.duration > 0.0 {
            self.time = (self.time + dt * speed).rem_euclid(self.duration);
        }
    }
}

/// What the panel asks the app to do.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SceneActions {
    /// Load this built-in scene.
    pub builtin: Option<String>,
    /// Open the file browser for this kind.
    pub browse: Option<FileKind>,
    /// Go back to the scene's own lighting.
    pub scene_lighting: bool,
    /// Set proxy `.0`'s radius to `.1`.
    pub set_radius: Option<(usize, f32)>,
}

/// Draws the panel.
#[allow(clippy::too_many_arguments)]
pub fn scene_ui(
    ui: &mut egui::Ui,
    scene: &Scene,
    environment_file: Option<&std::path::Path>,
    settings: &mut InspectorSettings,
    clock: &mut Clock,
    labels: &[String],
    proxies: &[Proxy],
    selected: &mut Option<usize>,
) -> SceneActions {
    let mut actions = SceneActions::default();
    ui.label(format!("Scene: {} ({})", scene.name, scene.source().display()));
    if let Some(description) = scene.description() {
        ui.weak(description);
    }
    ui.horizontal_wrapped(|ui| {
        ui.label("built-in:");
        for name in Scene::builtin_names() {
            if ui.button(*name).clicked() {
                actions.builtin = Some((*name).to_owned());
            }
        }
    });
    ui.horizontal(|ui| {
        if ui.button("Open scene…").clicked() {
            actions.browse = Some(FileKind::Scene);
        }
        if ui.button("Open environment…").clicked() {
            actions.browse = Some(FileKind::Environment);
        }
    });
    match environment_file {
        Some(path) => {
            ui.horizontal(|ui| {
                ui.label(format!("Lighting: {}", path.display()));
                actions.scene_lighting = ui.button("Scene lighting").clicked();
            });
        }
        None => {
            ui.label("Lighting: the scene's");
        }
    }
    ui.weak("Files can also be dropped on the window.");

    ui.separator();
    ui.horizontal(|ui| {
        let label = if settings.playing { "Pause" } else { "Play" };
        if ui.button(label).clicked() {
            settings.playing = !settings.playing;
        }
        ui.add(egui::Slider::new(&mut settings.speed, 0.0..=4.0).text("speed"));
    });
    if clock.duration > 0.0 {
        ui.add(egui::Slider::new(&mut clock.time, 0.0..=clock.duration).text("time (s)"));
    } else {
        ui.weak("Nothing in this scene is animated.");
    }

    ui.separator();
    ui.horizontal_wrapped(|ui| {
        ui.checkbox(&mut settings.overlay.proxies, "proxies");
        ui.checkbox(&mut settings.overlay.shadow_influence, "shadow spheres (η_s r)");
        ui.checkbox(&mut settings.overlay.indirect_influence, "indirect spheres (η_i r)");
    });
    ui.label(format!("{} proxies (click one here or in the viewport)", proxies.len()));
    egui::ScrollArea::vertical().id_salt("proxy_list").max_height(160.0).show(ui, |ui| {
        for (i, label) in labels.iter().enumerate() {
            if ui.selectable_label(*selected == Some(i), label).clicked() {
                *selected = if *selected == Some(i) { None } else { Some(i) };
            }
        }
    });
    if let Some(i) = *selected {
        if let Some(proxy) = proxies.get(i) {
            let mut radius = proxy.radius;
            ui.horizontal(|ui| {
                let label = ui.label(format!("{} radius", labels.get(i).map_or("proxy", String::as_str)));
                let response = ui
                    .add(
                        egui::DragValue::new(&mut radius)
                            .speed(0.002)
                            .range(1e-3..=100.0)
                            .suffix(" m")
                            .max_decimals(4),
                    )
                    .labelled_by(label.id);
                if response.changed() {
                    actions.set_radius = Some((i, radius));
                }
            });
            ui.weak(format!("centre ({:.3}, {:.3}, {:.3})", proxy.center.x, proxy.center.y, proxy.center.z));
        } else {
            *selected = None;
        }
    }
    actions
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clock_loops_over_the_duration_and_stands_still_without_animation() {
        let mut clock = Clock { time: 0.9, duration: 1.0 };
        clock.advance(0.25, 1.0);
        assert!((clock.time - 0.15).abs() < 1e-6, "{}", clock.time);
        clock.advance(0.5, -1.0);
        assert!((clock.time - 0.65).abs() < 1e-6, "backwards wraps too: {}", clock.time);
        let mut still = Clock { time: 0.0, duration: 0.0 };
        still.advance(3.0, 1.0);
        assert_eq!(still.time, 0.0);
    }
}
