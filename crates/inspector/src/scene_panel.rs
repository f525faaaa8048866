//! The scene panel: built-in scenes and files, the lighting, the animation clock, and the
//! proxies (PG07 section 3) with their overlays, selection and radius; [`SceneState`] is
//! the scene it shows, restored at startup from the command line or the saved settings.

use std::path::{Path, PathBuf};

use proxygi_scene::{load_environment, Environment, Scene, SceneError, ScenePose};

use super::errors::ErrorLog;
use super::files::FileKind;
use super::settings::{InspectorSettings, SceneSource};
use super::InspectorOptions;

/// Where the startup scene comes from: the command line's `--scene`, loaded before the
/// window opens.
pub type StartupScene = Option<(PathBuf, Result<Scene, SceneError>)>;

/// Loads the scene the options name. An automated run fails here on a bad file (so the
/// command exits non-zero); an interactive run shows the error in the window.
///
/// # Errors
/// The loader's error, for automated runs only.
pub fn startup_scene(options: &InspectorOptions) -> anyhow::Result<StartupScene> {
    let Some(path) = &options.scene else { return Ok(None) };
    let loaded = Scene::load(path);
    if options.is_automated() {
        if let Err(e) = loaded {
            return Err(e.into());
        }
    }
    Ok(Some((path.clone(), loaded)))
}

/// The scene a persisted source names, if it can still be loaded.
fn load_source(source: &SceneSource) -> Result<Scene, SceneError> {
    match source {
        SceneSource::Default => Ok(Scene::default_scene()),
        SceneSource::Builtin(name) => Ok(Scene::builtin(name).unwrap_or_else(Scene::default_scene)),
        SceneSource::File(path) => Scene::load(path),
    }
}

/// The scene shown, where its lighting comes from, the animation clock and the pose.
pub struct SceneState {
    /// The scene, with the environment file's lighting when one is open.
    pub scene: Scene,
    /// The scene's own lighting, restored by "Scene lighting".
    own_environment: Environment,
    /// The environment file lighting the scene instead of its own.
    pub environment_file: Option<PathBuf>,
    /// One label per proxy.
    pub labels: Vec<String>,
    /// The animation clock.
    pub clock: Clock,
    /// The pose at the clock's time (see [`Self::update_pose`]).
    pub pose: ScenePose,
}

impl SceneState {
    /// `scene` under its own lighting, at its time.
    #[must_use]
    pub fn new(scene: Scene) -> Self {
        let clock = Clock { time: scene.time, duration: scene.animation_duration() };
        Self {
            own_environment: scene.environment.clone(),
            environment_file: None,
            labels: scene.proxy_labels(),
            pose: scene.pose_at(clock.time),
            clock,
            scene,
        }
    }

    /// The scene the inspector starts with: the command line's, else the one `settings`
    /// saved, with the saved environment file. A scene or environment that fails to load
    /// is reported, and `settings` fall back to the default scene or its own lighting.
    #[must_use]
    pub fn restore(startup: StartupScene, settings: &mut InspectorSettings, errors: &mut ErrorLog) -> Self {
        let scene = match startup {
            Some((path, Ok(scene))) => {
                settings.scene = SceneSource::File(path);
                settings.camera = None;
                scene
            }
            Some((path, Err(e))) => {
                errors.report("Opening scene", Some(path), &e);
                settings.scene = SceneSource::Default;
                settings.camera = None;
                Scene::default_scene()
            }
            None => load_source(&settings.scene).unwrap_or_else(|e| {
                errors.report("Reopening the last scene", Some(e.path().to_owned()), &e);
                settings.scene = SceneSource::Default;
                settings.camera = None;
                Scene::default_scene()
            }),
        };
        let mut state = Self::new(scene);
        if let Some(path) = settings.environment.clone() {
            match load_environment(&path, 1.0, 0.0) {
                Ok(env) => {
                    state.scene.set_environment(env);
                    state.environment_file = Some(path);
                }
                Err(e) => {
                    errors.report("Reopening the environment", Some(path), &e);
                    settings.environment = None;
                }
            }
        }
        state
    }

    /// The lighting of environment file `path`, or the scene's own for `None`.
    ///
    /// # Errors
    /// The loader's, for an unreadable file.
    pub fn environment(&self, path: Option<&Path>) -> Result<Environment, SceneError> {
        match path {
            Some(p) => load_environment(p, 1.0, 0.0),
            None => Ok(self.own_environment.clone()),
        }
    }

    /// Whether proxy `index` is one of the scene's spheres ("sphere K"), which are
    /// geometry too.
    #[must_use]
    pub fn is_scene_sphere(&self, index: usize) -> bool {
        self.labels.get(index).is_some_and(|l| l.starts_with("sphere ") && !l.contains('/'))
    }

    /// Poses the scene at the clock's time.
    pub fn update_pose(&mut self) {
        self.pose = self.scene.pose_at(self.clock.time);
    }
}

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
pub fn scene_ui(
    ui: &mut egui::Ui,
    shown: &mut SceneState,
    settings: &mut InspectorSettings,
    selected: &mut Option<usize>,
) -> SceneActions {
    let SceneState { scene, environment_file, labels, clock, pose, .. } = shown;
    let proxies = &pose.proxies;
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
    match environment_file.as_deref() {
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
