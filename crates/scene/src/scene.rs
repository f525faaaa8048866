//! [`Scene`]: a loaded scene file (or model file, or built-in scene) and its evaluation at
//! any time into skinning palettes and world-space proxies.

use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Vec3};
use proxygi_core::bounce::BlockingPlane;
use proxygi_core::ground::GroundPlane;
use proxygi_core::shader::Lighting;
use proxygi_core::ShadeParams;
use proxygi_core::{ObjectId, Proxy};

use crate::asset::{uniform_scale, Binding, Model};
use crate::envmap::{environment_from_image, environment_from_sh, load_env_image};
use crate::limits::{self, MAX_BYTES, MAX_SCENE_OBJECTS};
use crate::mannequin::{mannequin, mannequin_rig};
use crate::model::{Camera, Environment, RenderMesh, ScenePose};
use crate::proxies::coverage::{fit_report, FitReport};
use crate::proxies::fit::{fit_proxies, node_albedos, FitOptions};
use crate::proxies::{bind_rig, load_rig, rig_entries, BoundProxy, RigSphere};
use crate::scene_file::{Check, EnvironmentFile, InlineProxy, MeshFile, SceneFile};
use crate::shapes::{plane_mesh, sphere_mesh};
use crate::skinning::{posed_triangles, skin_mesh};
use crate::sky::Sky;
use crate::SceneError;

/// The palette every plane and sphere uses: one identity matrix.
const STATIC_PALETTE: usize = 0;

const DEFAULT_JSON: &str = include_str!("../../../assets/scenes/default.json");
const SPHERES_JSON: &str = include_str!("../../../assets/scenes/spheres.json");
const CROWD_JSON: &str = include_str!("../../../assets/scenes/mannequin_crowd.json");
const BUILTINS: [(&str, &str); 3] =
    [("default", DEFAULT_JSON), ("spheres", SPHERES_JSON), ("mannequin_crowd", CROWD_JSON)];

/// Names accepted by a scene file's `"builtin"` mesh entries.
pub const BUILTIN_MODELS: [&str; 1] = ["mannequin"];

/// A scene: camera, lighting, render meshes in their bind pose, and the animated instances
/// and proxies behind them.
#[derive(Clone, Debug)]
pub struct Scene {
    pub camera: Camera,
    pub environment: Environment,
    /// Planes, then spheres, then every primitive of every mesh instance.
    pub meshes: Vec<RenderMesh>,
    /// The scene file's time, seconds: the pose shown by default.
    pub time: f32,
    pub name: String,
    source: PathBuf,
    description: Option<String>,
    planes: Vec<usize>,
    spheres: Vec<SceneSphere>,
    instances: Vec<Instance>,
    /// Object ids handed out so far ([`Scene::new_object`]).
    objects: ObjectId,
}

#[derive(Clone, Debug)]
struct SceneSphere {
    center: Vec3,
    radius: f32,
    albedo: Vec3,
    mesh: usize,
    object: ObjectId,
}

/// One entry of the scene file's `meshes`: a model placed in the world.
#[derive(Clone, Debug)]
struct Instance {
    name: String,
    model: Arc<Model>,
    world_from_model: Mat4,
    clip: Option<usize>,
    time_offset: f32,
    bindings: Vec<Binding>,
    meshes: Range<usize>,
    proxies: Vec<BoundProxy>,
    object: ObjectId,
}

impl Instance {
    fn world_from_nodes(&self, t: f32) -> Vec<Mat4> {
        let local = self.model.local_pose(self.clip, t + self.time_offset);
        self.model.model_from_nodes(&local).into_iter().map(|m| self.world_from_model * m).collect()
    }
}

impl Scene {
    /// A fresh object id (1, 2, ...; [`proxygi_core::NO_OBJECT`] is never handed out).
    fn new_object(&mut self) -> ObjectId {
        self.objects += 1;
        self.objects
    }

    /// Adds a mesh that is an object of its own (a plane, a sphere); returns its object id.
    fn push_object_mesh(&mut self, mut mesh: RenderMesh) -> ObjectId {
        let object = self.new_object();
        mesh.object = object;
        self.meshes.push(mesh);
        object
    }

    /// Loads a `.json` scene file, or a `.glb` / `.gltf` / `.obj` model placed on a ground
    /// plane under the default sky with automatically fitted proxies.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let stem = path.file_stem().map_or_else(|| "scene".to_string(), |s| s.to_string_lossy().into_owned());
        match ext.as_deref() {
            Some("json") => {
                let bytes = limits::read_file(path)?;
                let text = String::from_utf8(bytes)
                    .map_err(|_| SceneError::invalid(path, "scene", "not UTF-8 text"))?;
                Self::from_json_at(&text, path, &stem)
            }
            Some("glb" | "gltf" | "obj") => Self::from_model_file(path, &stem),
            _ => Err(SceneError::UnsupportedFormat {
                path: path.to_path_buf(),
                expected: ".json scene, .glb, .gltf or .obj",
            }),
        }
    }

    /// Parses scene-file JSON. Relative paths resolve against `base_dir`; errors name
    /// `base_dir/name`.
    pub fn from_json_str(text: &str, base_dir: &Path, name: &str) -> Result<Scene, SceneError> {
        Self::from_json_at(text, &base_dir.join(name), name)
    }

    /// The default scene: two mannequins walking a circle on a ground plane beside a red
    /// sphere, under the built-in sky. Embedded in the binary; reads no file.
    ///
    /// # Panics
    /// Never in a tested build: the embedded scene is checked by the crate's tests.
    #[must_use]
    pub fn default_scene() -> Scene {
        Self::builtin("default").expect("the embedded default scene is valid (crate tests load it)")
    }

    /// Names of the built-in scenes.
    #[must_use]
    pub fn builtin_names() -> &'static [&'static str] {
        &["default", "spheres", "mannequin_crowd"]
    }

    /// A built-in scene by name (see [`Self::builtin_names`]).
    #[must_use]
    pub fn builtin(name: &str) -> Option<Scene> {
        let (_, text) = BUILTINS.iter().find(|(n, _)| *n == name)?;
        Self::from_json_at(text, &Path::new("builtin").join(format!("{name}.json")), name).ok()
    }

    /// The file this scene came from (`builtin/NAME.json` for built-in scenes).
    #[must_use]
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// The scene file's `"description"`.
    #[must_use]
    pub fn description(&self) -> Option<&str> {
        self.description.as_deref()
    }

    /// Palettes for every [`RenderMesh::palette`] and all proxies in world space (scene
    /// spheres first, then each instance's rig in file order) at scene time `t`.
    #[must_use]
    pub fn pose_at(&self, t: f32) -> ScenePose {
        let mut palettes = vec![vec![Mat4::IDENTITY]];
        let mut proxies: Vec<Proxy> = self
            .spheres
            .iter()
            .map(|s| Proxy { center: s.center, radius: s.radius, albedo: s.albedo, object: s.object })
            .collect();
        for inst in &self.instances {
            let world = inst.world_from_nodes(t);
            palettes.extend(inst.bindings.iter().map(|&b| inst.model.palette(b, &world)));
            proxies.extend(inst.proxies.iter().map(|p| {
                let (center, radius) = p.world(&world[p.node]);
                Proxy { center, radius, albedo: p.albedo, object: inst.object }
            }));
        }
        ScenePose { palettes, proxies }
    }

    /// Length of the longest animation clip in the scene, seconds; 0 if nothing moves.
    #[must_use]
    pub fn animation_duration(&self) -> f32 {
        self.instances.iter().filter_map(|i| i.clip.map(|c| i.model.clips[c].duration())).fold(0.0, f32::max)
    }

    /// The indices in [`Scene::meshes`] of the scene's planes (the ground).
    #[must_use]
    pub fn plane_meshes(&self) -> &[usize] {
        &self.planes
    }

    /// The scene's planes as the shadowed bounce's ground ([`proxygi_core::bounce`]): each
    /// plane's point and normal (planes are static meshes).
    #[must_use]
    pub fn blocking_planes(&self) -> Vec<BlockingPlane> {
        self.planes
            .iter()
            .filter_map(|&i| self.meshes[i].vertices.first())
            .map(|v| BlockingPlane { point: v.position, normal: v.normal })
            .collect()
    }

    /// The scene's ground for the shading (`proxygi_core::ground`): its first plane, with
    /// that plane's normal and albedo.
    #[must_use]
    pub fn ground_plane(&self) -> Option<GroundPlane> {
        let mesh = &self.meshes[*self.planes.first()?];
        let vertex = mesh.vertices.first()?;
        Some(GroundPlane {
            normal: vertex.normal,
            albedo: mesh.albedo,
            offset: vertex.normal.dot(vertex.position),
        })
    }

    /// The lighting the technique shades this scene with under `params`
    /// (`Environment::lighting` above [`Self::ground_plane`]).
    #[must_use]
    pub fn lighting(&self, params: &ShadeParams) -> Lighting {
        self.environment.lighting(params, self.ground_plane().as_ref())
    }

    /// World-space bounding box of every render mesh at the scene time.
    #[must_use]
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.bounds_of(|_| true)
    }

    fn bounds_of(&self, include: impl Fn(usize) -> bool) -> (Vec3, Vec3) {
        let pose = self.pose_at(self.time);
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for (i, mesh) in self.meshes.iter().enumerate().filter(|(i, _)| include(*i)) {
            for p in skin_mesh(mesh, &pose.palettes[mesh.palette], i).positions {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        if lo.is_finite() && hi.is_finite() {
            (lo, hi)
        } else {
            (Vec3::ZERO, Vec3::ZERO)
        }
    }

    /// Replaces the lighting (the inspector's "open environment map").
    pub fn set_environment(&mut self, env: Environment) {
        self.environment = env;
    }

    /// One label per proxy in [`Self::pose_at`] order: `"sphere 0"`, or
    /// `"INSTANCE/NODE K"` for the K-th sphere on a node.
    #[must_use]
    pub fn proxy_labels(&self) -> Vec<String> {
        let mut labels: Vec<String> = (0..self.spheres.len()).map(|i| format!("sphere {i}")).collect();
        for inst in &self.instances {
            let mut per_node: HashMap<usize, usize> = HashMap::new();
            for p in &inst.proxies {
                let k = per_node.entry(p.node).or_insert(0);
                labels.push(format!("{}/{} {k}", inst.name, inst.model.nodes[p.node].name));
                *k += 1;
            }
        }
        labels
    }

    /// Sets the world-space radius (at the scene time) of proxy `index` in
    /// [`Self::pose_at`] order. A scene sphere's geometry changes with it; a rig sphere's
    /// radius is stored in its joint's units.
    pub fn set_proxy_radius(&mut self, index: usize, radius: f32) -> Result<(), SceneError> {
        let field = format!("proxy {index}");
        crate::proxies::check_radius(radius, &self.source, &field)?;
        if let Some(s) = self.spheres.get_mut(index) {
            s.radius = radius;
            let name = self.meshes[s.mesh].name.clone();
            self.meshes[s.mesh] = sphere_mesh(name, s.center, radius, s.albedo, STATIC_PALETTE);
            return Ok(());
        }
        let mut k = index - self.spheres.len();
        let time = self.time;
        for inst in &mut self.instances {
            if k < inst.proxies.len() {
                let node = inst.proxies[k].node;
                let scale = uniform_scale(&inst.world_from_nodes(time)[node]);
                inst.proxies[k].radius = radius / scale;
                return Ok(());
            }
            k -= inst.proxies.len();
        }
        let total = self.spheres.len() + self.instances.iter().map(|i| i.proxies.len()).sum::<usize>();
        Err(SceneError::invalid(&self.source, field, format!("no such proxy (the scene has {total})")))
    }

    /// How well each mesh instance's proxies cover it, at the scene time.
    #[must_use]
    pub fn fit_report(&self) -> Vec<FitReport> {
        let pose = self.pose_at(self.time);
        let posed = posed_triangles(self, &pose);
        let mut first_proxy = self.spheres.len();
        let mut reports = Vec::new();
        for inst in &self.instances {
            let triangles: Vec<[glam::Vec3; 3]> = posed[inst.meshes.clone()]
                .iter()
                .flat_map(|m| {
                    m.indices.chunks_exact(3).map(|t| [0, 1, 2].map(|k| m.positions[t[k] as usize]))
                })
                .collect();
            let proxies = &pose.proxies[first_proxy..first_proxy + inst.proxies.len()];
            first_proxy += inst.proxies.len();
            reports.push(fit_report(inst.name.clone(), &triangles, proxies));
        }
        reports
    }

    fn from_json_at(text: &str, path: &Path, name: &str) -> Result<Scene, SceneError> {
        limits::check_size(path, "scene file size", text.len() as u64, MAX_BYTES)?;
        let file: SceneFile = serde_json::from_str(text).map_err(|e| SceneError::json(path, &e))?;
        let base_dir = path.parent().unwrap_or(Path::new(""));
        let check = Check { path };
        for (what, n) in
            [("planes", file.planes.len()), ("spheres", file.spheres.len()), ("meshes", file.meshes.len())]
        {
            if n > MAX_SCENE_OBJECTS {
                return check.fail(what, format!("{n} entries, more than the limit of {MAX_SCENE_OBJECTS}"));
            }
        }
        let environment = match &file.environment {
            Some(env) => load_scene_environment(env, base_dir, &check)?,
            None => Sky::default().environment(path)?,
        };
        let mut b = Builder::new(path, base_dir, name, environment);
        b.scene.time = check.finite("time", file.time)?;
        b.scene.description = file.description.clone();
        for (i, p) in file.planes.iter().enumerate() {
            let f = |x: &str| format!("planes[{i}].{x}");
            let point = check.vec3(&f("point"), p.point)?;
            let normal = check.unit(&f("normal"), p.normal)?;
            let half = check.positive(&f("half_extent"), p.half_extent)?;
            let albedo = check.albedo(&f("albedo"), p.albedo)?;
            b.scene.planes.push(b.scene.meshes.len());
            let mesh = plane_mesh(format!("plane {i}"), point, normal, half, albedo, STATIC_PALETTE);
            b.scene.push_object_mesh(mesh);
        }
        for (i, s) in file.spheres.iter().enumerate() {
            let f = |x: &str| format!("spheres[{i}].{x}");
            let center = check.vec3(&f("center"), s.center)?;
            let radius = check.radius(&f("radius"), s.radius)?;
            let albedo = check.albedo(&f("albedo"), s.albedo)?;
            let mesh = b.scene.meshes.len();
            let object = b.scene.push_object_mesh(sphere_mesh(
                format!("sphere {i}"),
                center,
                radius,
                albedo,
                STATIC_PALETTE,
            ));
            b.scene.spheres.push(SceneSphere { center, radius, albedo, mesh, object });
        }
        for (i, m) in file.meshes.iter().enumerate() {
            b.add_mesh_entry(i, m)?;
        }
        b.scene.camera = match &file.camera {
            Some(c) => {
                let eye = check.vec3("camera.eye", c.eye)?;
                let target = check.vec3("camera.target", c.target)?;
                let up = check.unit("camera.up", c.up)?;
                let fov = check.finite("camera.fov_y_deg", c.fov_y_deg)?;
                if !(fov > 0.0 && fov < 180.0) {
                    return check.fail("camera.fov_y_deg", format!("must be in (0, 180), got {fov}"));
                }
                let view = target - eye;
                if view.length() < 1e-6 {
                    return check.fail("camera.target", "must differ from camera.eye");
                }
                if view.normalize().cross(up).length() < 1e-4 {
                    return check.fail("camera.up", "must not be parallel to the view direction");
                }
                Camera { eye, target, up, fov_y_deg: fov }
            }
            None => {
                let planes = b.scene.planes.clone();
                let (lo, hi) = b.scene.bounds_of(|i| !planes.contains(&i));
                frame(lo, hi)
            }
        };
        Ok(b.scene)
    }

    fn from_model_file(path: &Path, name: &str) -> Result<Scene, SceneError> {
        let base_dir = path.parent().unwrap_or(Path::new(""));
        let mut b = Builder::new(path, base_dir, name, Sky::default().environment(path)?);
        let model = b.model(path)?;
        let proxies = b.auto_proxies(path, &model, Vec3::ONE);
        let clip = (!model.clips.is_empty()).then_some(0);
        let placement = Placement {
            world_from_model: Mat4::IDENTITY,
            albedo: Vec3::ONE,
            clip,
            time_offset: 0.0,
            name: None,
        };
        b.add_instance(model, placement, proxies);
        let (lo, hi) = b.scene.bounds();
        let half = (hi - lo).max_element().max(1.0) * 2.0;
        let center = Vec3::new(0.5 * (lo.x + hi.x), lo.y, 0.5 * (lo.z + hi.z));
        b.scene.planes.push(b.scene.meshes.len());
        b.scene.push_object_mesh(plane_mesh(
            "ground".into(),
            center,
            Vec3::Y,
            half,
            Vec3::splat(0.5),
            STATIC_PALETTE,
        ));
        b.scene.camera = frame(lo, hi);
        Ok(b.scene)
    }
}

/// A camera looking at the box `[lo, hi]` from the front (+Z) and a little above, 40 degree
/// field of view, far enough back that the box's bounding sphere fits the view height.
fn frame(lo: Vec3, hi: Vec3) -> Camera {
    let fov_y_deg = 40.0f32;
    let center = 0.5 * (lo + hi);
    let radius = (0.5 * (hi - lo).length()).max(0.1);
    let distance = 1.05 * radius / (0.5 * fov_y_deg).to_radians().sin();
    let eye = center + distance * Vec3::new(0.0, 0.35, 1.0).normalize();
    Camera { eye, target: center, up: Vec3::Y, fov_y_deg }
}

fn load_scene_environment(
    env: &EnvironmentFile,
    base_dir: &Path,
    check: &Check,
) -> Result<Environment, SceneError> {
    let given = [env.equirect.is_some(), env.sh.is_some(), env.sky.is_some()];
    if given.iter().filter(|&&g| g).count() != 1 {
        return check.fail("environment", "give exactly one of \"equirect\", \"sh\" and \"sky\"");
    }
    if let Some(rel) = &env.equirect {
        let file = base_dir.join(rel);
        let image = load_env_image(&file)?;
        return environment_from_image(Arc::new(image), env.intensity, env.rotation_y_deg, check.path);
    }
    if let Some(sky) = &env.sky {
        sky.validate(check.path)?;
        let image = Arc::new(sky.render(crate::sky::SKY_IMAGE_WIDTH));
        return environment_from_image(image, env.intensity, env.rotation_y_deg, check.path);
    }
    let coeffs = env.sh.as_deref().unwrap_or_default();
    if env.rotation_y_deg != 0.0 {
        return check.fail("environment.rotation_y_deg", "applies to \"equirect\" and \"sky\" only");
    }
    let intensity = check.finite("environment.intensity", env.intensity)?;
    if intensity < 0.0 {
        return check.fail("environment.intensity", format!("must be >= 0, got {intensity}"));
    }
    let mut e = environment_from_sh(coeffs, check.path)?;
    for c in &mut e.sh {
        *c *= intensity;
    }
    e.intensity = intensity;
    Ok(e)
}

struct Builder<'a> {
    path: &'a Path,
    base_dir: &'a Path,
    scene: Scene,
    models: HashMap<PathBuf, Arc<Model>>,
    fits: HashMap<PathBuf, Vec<BoundProxy>>,
}

impl<'a> Builder<'a> {
    fn new(path: &'a Path, base_dir: &'a Path, name: &str, environment: Environment) -> Self {
        let scene = Scene {
            camera: Camera {
                eye: Vec3::new(0.0, 1.0, 5.0),
                target: Vec3::ZERO,
                up: Vec3::Y,
                fov_y_deg: 40.0,
            },
            environment,
            meshes: Vec::new(),
            time: 0.0,
            name: name.to_string(),
            source: path.to_path_buf(),
            description: None,
            planes: Vec::new(),
            spheres: Vec::new(),
            instances: Vec::new(),
            objects: 0,
        };
        Self { path, base_dir, scene, models: HashMap::new(), fits: HashMap::new() }
    }

    /// A model file, loaded once per scene however many instances use it.
    fn model(&mut self, file: &Path) -> Result<Arc<Model>, SceneError> {
        if let Some(m) = self.models.get(file) {
            return Ok(m.clone());
        }
        let ext = file.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let model = match ext.as_deref() {
            Some("glb" | "gltf") => crate::gltf_loader::load_gltf(file)?,
            Some("obj") => crate::obj_loader::load_obj(file)?,
            _ => {
                return Err(SceneError::UnsupportedFormat {
                    path: file.to_path_buf(),
                    expected: ".glb, .gltf or .obj",
                })
            }
        };
        let model = Arc::new(model);
        self.models.insert(file.to_path_buf(), model.clone());
        Ok(model)
    }

    /// Fitted proxies, computed once per model; albedos scaled by the instance's.
    fn auto_proxies(&mut self, key: &Path, model: &Model, albedo: Vec3) -> Vec<BoundProxy> {
        let fitted =
            self.fits.entry(key.to_path_buf()).or_insert_with(|| fit_proxies(model, &FitOptions::default()));
        fitted.iter().map(|p| BoundProxy { albedo: p.albedo * albedo, ..p.clone() }).collect()
    }

    fn add_mesh_entry(&mut self, i: usize, m: &MeshFile) -> Result<(), SceneError> {
        let check = Check { path: self.path };
        let f = |x: &str| format!("meshes[{i}].{x}");
        let (model, key, builtin) = match (&m.path, &m.builtin) {
            (Some(rel), None) => {
                let file = self.base_dir.join(rel);
                (self.model(&file)?, file, false)
            }
            (None, Some(name)) if name == "mannequin" => {
                let key = PathBuf::from("builtin:mannequin");
                let model = self.models.entry(key.clone()).or_insert_with(|| Arc::new(mannequin())).clone();
                (model, key, true)
            }
            (None, Some(name)) => {
                return check.fail(
                    &f("builtin"),
                    format!("unknown builtin {name:?}; known: {}", BUILTIN_MODELS.join(", ")),
                )
            }
            _ => return check.fail(&format!("meshes[{i}]"), "give exactly one of \"path\" and \"builtin\""),
        };
        let t = &m.transform;
        let translation = check.vec3(&f("transform.translation"), t.translation)?;
        let rotation = check.quat(&f("transform.rotation_quat"), t.rotation_quat)?;
        let scale = check.positive(&f("transform.scale"), t.scale)?;
        let world_from_model =
            Mat4::from_scale_rotation_translation(Vec3::splat(scale), rotation, translation);
        let albedo = check.albedo(&f("albedo"), m.albedo)?;
        let time_offset = check.finite(&f("time_offset"), m.time_offset)?;
        let clip = match m.animation.as_deref() {
            None => (!model.clips.is_empty()).then_some(0),
            Some(name) => match model.clip_index(name) {
                Some(c) => Some(c),
                None if name == "none" => None,
                None => {
                    let names: Vec<&str> = model.clips.iter().map(|c| c.name.as_str()).collect();
                    return check.fail(
                        &f("animation"),
                        format!("no animation {name:?} in {}; it has: {}", model.name, names.join(", ")),
                    );
                }
            },
        };
        let proxies = self.proxies(i, m.proxies.as_ref(), &model, &key, builtin, albedo)?;
        let placement = Placement { world_from_model, albedo, clip, time_offset, name: m.name.clone() };
        self.add_instance(model, placement, proxies);
        Ok(())
    }

    /// Proxies of a mesh entry: `"auto"`, `"none"`, a rig file, an inline list, or the
    /// default (the built-in rig for the mannequin, the automatic fit otherwise).
    fn proxies(
        &mut self,
        i: usize,
        spec: Option<&serde_json::Value>,
        model: &Model,
        key: &Path,
        builtin: bool,
        albedo: Vec3,
    ) -> Result<Vec<BoundProxy>, SceneError> {
        use serde_json::Value;
        let field = format!("meshes[{i}].proxies");
        let albedos = node_albedos(model);
        let mean_albedo = {
            let known: Vec<Vec3> = albedos.iter().flatten().copied().collect();
            if known.is_empty() {
                Vec3::ONE
            } else {
                known.iter().sum::<Vec3>() / known.len() as f32
            }
        };
        let default_albedo = |node: usize| albedos[node].unwrap_or(mean_albedo) * albedo;
        let rig: Vec<(String, RigSphere)> = match spec {
            None if builtin => rig_entries(&mannequin_rig()),
            None => return Ok(self.auto_proxies(key, model, albedo)),
            Some(Value::String(s)) if s == "auto" => return Ok(self.auto_proxies(key, model, albedo)),
            Some(Value::String(s)) if s == "none" => return Ok(Vec::new()),
            Some(Value::String(rel)) => {
                let file = self.base_dir.join(rel);
                let rig = load_rig(&file)?;
                return bind_rig(&rig_entries(&rig), model, &default_albedo, &file, "rig");
            }
            Some(Value::Array(items)) => {
                if items.len() > MAX_SCENE_OBJECTS {
                    return Err(SceneError::invalid(self.path, field, "too many proxies"));
                }
                let mut entries = Vec::new();
                for (k, item) in items.iter().enumerate() {
                    let p: InlineProxy = serde_json::from_value(item.clone()).map_err(|e| {
                        SceneError::invalid(self.path, format!("{field}[{k}]"), e.to_string())
                    })?;
                    entries
                        .push((p.joint, RigSphere { offset: p.offset, radius: p.radius, albedo: p.albedo }));
                }
                entries
            }
            Some(other) => {
                return Err(SceneError::invalid(
                    self.path,
                    field,
                    format!("expected \"auto\", \"none\", a rig file path or a list of proxies, got {other}"),
                ))
            }
        };
        bind_rig(&rig, model, &default_albedo, self.path, &field)
    }

    fn add_instance(&mut self, model: Arc<Model>, placement: Placement, proxies: Vec<BoundProxy>) {
        let Placement { world_from_model, albedo, clip, time_offset, name } = placement;
        let scene = &mut self.scene;
        let first_palette = 1 + scene.instances.iter().map(|i| i.bindings.len()).sum::<usize>();
        let bindings = model.bindings();
        let start = scene.meshes.len();
        let object = scene.new_object();
        for prim in &model.primitives {
            let palette = first_palette + bindings.iter().position(|b| *b == prim.binding).unwrap_or(0);
            scene.meshes.push(RenderMesh {
                name: prim.name.clone(),
                vertices: prim.vertices.clone(),
                indices: prim.indices.clone(),
                albedo: prim.albedo * albedo,
                texture: prim.texture.clone(),
                palette,
                object,
            });
        }
        let name = name.unwrap_or_else(|| {
            let same = scene.instances.iter().filter(|i| Arc::ptr_eq(&i.model, &model)).count();
            if same == 0 {
                model.name.clone()
            } else {
                format!("{} {same}", model.name)
            }
        });
        let meshes = start..scene.meshes.len();
        scene.instances.push(Instance {
            name,
            model,
            world_from_model,
            clip,
            time_offset,
            bindings,
            meshes,
            proxies,
            object,
        });
    }
}

/// Where and how a model is instantiated.
struct Placement {
    world_from_model: Mat4,
    albedo: Vec3,
    clip: Option<usize>,
    time_offset: f32,
    name: Option<String>,
}
