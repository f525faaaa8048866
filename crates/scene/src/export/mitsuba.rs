//! A [`Scene`] as a Mitsuba 3 scene (`<scene version="3.0.0">`), for rendering the same
//! light transport with an independent renderer (`scripts/mitsuba-check.sh`).
//!
//! Written into one folder:
//!
//! * `scene.xml`: a `path` integrator whose `max_depth` is the default parameter
//!   `$max_depth` (-1, all bounces; `mitsuba -Dmax_depth=2 scene.xml` gives one bounce,
//!   1 only the environment seen directly), the scene's camera as a `perspective` sensor
//!   (eye, target and up as a `lookat`, the vertical field of view with `fov_axis` `y`,
//!   an `hdrfilm` of the export's size with a box filter, an `independent` sampler of
//!   `$spp` samples), the environment as an `envmap` emitter, and one `ply` shape per
//!   render mesh with a two-sided `diffuse` BSDF of the mesh's constant albedo.
//! * `environment.exr`: the environment converted to Mitsuba's lat-long layout
//!   ([`MitsubaEnvmap`]).
//! * `meshes/NNN.ply`: every render mesh of [`Scene::meshes`] (index `NNN`) posed at the
//!   export's time by the CPU skinning ([`posed_triangles`]), positions and normals.
//!
//! The geometry is exactly what the Monte Carlo reference traces ([`crate::reference`]):
//! every render mesh, the scene's planes and its spheres as their tessellated meshes (an
//! analytic sphere would lie up to `r (1 - cos(pi/24))` outside the facets that the
//! reference's receiver points lie on, and rays leaving those points would start inside
//! it), textures replaced by the mesh's constant albedo ([`PosedMesh::albedo`]), and
//! surfaces two-sided (the reference's hits face the ray).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};

use super::{create_dir, ply, write_file, write_rgb_exr, ExportError};
use crate::envmap::equirect_direction;
use crate::model::{EnvImage, Environment, PosedMesh};
use crate::reference::eval_sh;
use crate::skinning::posed_triangles;
use crate::Scene;

/// Width of the lat-long image an SH-only environment is evaluated to (height half of it).
pub const SH_IMAGE_WIDTH: u32 = 256;

/// File name of the scene description in the export folder.
pub const SCENE_FILE: &str = "scene.xml";
/// File name of the environment image in the export folder.
pub const ENVIRONMENT_FILE: &str = "environment.exr";
/// Folder of the meshes in the export folder.
pub const MESH_FOLDER: &str = "meshes";

/// What the export writes besides the scene itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MitsubaSettings {
    /// Film size, pixels.
    pub width: u32,
    pub height: u32,
    /// The sampler's default sample count (`$spp`).
    pub spp: u32,
    /// Scene time the meshes are posed at, seconds.
    pub time: f32,
}

/// The environment as Mitsuba's `envmap` emitter reads it.
///
/// Mitsuba's lat-long convention (`src/emitters/envmap.cpp`): a direction `d` in the
/// emitter's frame sits at `u = atan2(d.x, -d.z) / (2 pi)` (taken modulo 1), `v = acos(d.y)
/// / pi`; the image gets a copy of its first column appended (`W + 1` columns in all) and
/// is read bilinearly at `x = u W - 1/2` (column centres at `(i + 1/2) / W`, as in the
/// project's mapping) but `y = v (H - 1)`: the first and last rows sit *on* the poles.
/// Mitsuba's `-Z` is therefore the left edge of the image and `+Z` its centre, half a turn
/// from the project's (`-Z` at the centre, [`crate::envmap::equirect_uv`]).
///
/// The conversion keeps the source's columns and turns the emitter instead: its `to_world`
/// is the rotation about +Y by [`Self::to_world_y_deg`] = the environment's
/// `rotation_y_deg` + 180 degrees (exact for any width). The rows are resampled to `2 H +
/// 1`, row `j` at `v = j / (2 H)`: odd rows are the source's rows, even rows the mean of
/// their neighbours, the first and last copies of the source's first and last rows, so
/// that Mitsuba's piecewise-linear reading equals the project's bilinear lookup
/// ([`EnvImage::sample`], clamped half a texel from the poles) everywhere. The emitter's
/// `scale` is the environment's intensity.
///
/// An SH-only environment is evaluated at the texel centres of a [`SH_IMAGE_WIDTH`] x
/// [`SH_IMAGE_WIDTH`] / 2 image in the project's layout (its SH has intensity and rotation
/// applied: scale 1, no turn besides the half turn) and converted the same way. Negative
/// radiance of the order-4 SH (its ringing) is clamped to 0: Mitsuba's emitter and its
/// importance sampling assume non-negative radiance. `proxygi reference --lighting sh`
/// keeps the negative lobes, so it differs from such an export where the SH rings below
/// zero; compare image-lit environments (`--lighting image`).
#[derive(Clone, Debug, PartialEq)]
pub struct MitsubaEnvmap {
    /// The image in Mitsuba's layout: the source's width, `2 H + 1` rows.
    pub image: EnvImage,
    /// The emitter's `scale`.
    pub scale: f32,
    /// The emitter's `to_world`: a right-handed rotation about +Y, degrees.
    pub to_world_y_deg: f32,
}

impl MitsubaEnvmap {
    /// The environment of `env` in Mitsuba's layout (see the type's docs).
    #[must_use]
    pub fn new(env: &Environment) -> Self {
        match &env.image {
            Some(image) => Self {
                image: pole_rows(image),
                scale: env.intensity,
                to_world_y_deg: env.rotation_y_deg + 180.0,
            },
            None => Self { image: pole_rows(&sh_image(&env.sh)), scale: 1.0, to_world_y_deg: 180.0 },
        }
    }
}

/// The SH radiance at the texel centres of a project-layout image, negative values
/// clamped to 0.
fn sh_image(sh: &[Vec3; 16]) -> EnvImage {
    let (w, h) = (SH_IMAGE_WIDTH, SH_IMAGE_WIDTH / 2);
    let pixels = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let uv = Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            eval_sh(sh, equirect_direction(uv)).max(Vec3::ZERO).to_array()
        })
        .collect();
    EnvImage { width: w, height: h, pixels }
}

/// The rows of `image` resampled to `2 H + 1` rows from pole to pole (see
/// [`MitsubaEnvmap`]); a one-column image gets its column twice (Mitsuba needs two).
fn pole_rows(image: &EnvImage) -> EnvImage {
    let (w, h) = (image.width as usize, image.height as usize);
    let width = w.max(2);
    let texel = |x: usize, y: usize| image.pixels[y * w + x % w];
    let mut pixels = Vec::with_capacity(width * (2 * h + 1));
    for j in 0..=2 * h {
        for x in 0..width {
            let value = if j == 0 {
                texel(x, 0)
            } else if j == 2 * h {
                texel(x, h - 1)
            } else if j % 2 == 1 {
                texel(x, j / 2)
            } else {
                let (a, b) = (texel(x, j / 2 - 1), texel(x, j / 2));
                [0, 1, 2].map(|c| 0.5 * (a[c] + b[c]))
            };
            pixels.push(value);
        }
    }
    EnvImage { width: width as u32, height: (2 * h + 1) as u32, pixels }
}

/// One shape of the export.
#[derive(Clone, Debug, PartialEq)]
pub struct MitsubaMesh {
    /// Path of its PLY file relative to the export folder (`meshes/NNN.ply`).
    pub file: String,
    /// The render mesh's name (for the XML's comments).
    pub name: String,
    pub albedo: Vec3,
    /// The PLY file's bytes.
    pub ply: Vec<u8>,
}

/// A whole export in memory: [`MitsubaScene::write`] puts it in a folder.
#[derive(Clone, Debug, PartialEq)]
pub struct MitsubaScene {
    /// The text of `scene.xml`.
    pub xml: String,
    pub environment: MitsubaEnvmap,
    /// Every render mesh with at least one triangle, in [`Scene::meshes`] order.
    pub meshes: Vec<MitsubaMesh>,
}

impl MitsubaScene {
    /// The export of `scene` (see the module docs).
    #[must_use]
    pub fn new(scene: &Scene, settings: &MitsubaSettings) -> Self {
        let pose = scene.pose_at(settings.time);
        let meshes: Vec<MitsubaMesh> = posed_triangles(scene, &pose)
            .iter()
            .filter(|m| m.indices.len() >= 3)
            .map(|m| mesh_of(scene, m))
            .collect();
        let environment = MitsubaEnvmap::new(&scene.environment);
        let xml = scene_xml(scene, settings, &environment, &meshes);
        Self { xml, environment, meshes }
    }

    /// Writes `scene.xml`, `environment.exr` and `meshes/*.ply` into `dir` (created when
    /// missing; existing files of the same names are replaced). Returns the files written.
    ///
    /// # Errors
    /// A folder that cannot be created or a file that cannot be written, named.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, ExportError> {
        let mesh_dir = dir.join(MESH_FOLDER);
        create_dir(&mesh_dir)?;
        let mut written = Vec::with_capacity(self.meshes.len() + 2);
        for mesh in &self.meshes {
            let path = dir.join(&mesh.file);
            write_file(&path, &mesh.ply)?;
            written.push(path);
        }
        let env = &self.environment.image;
        let path = dir.join(ENVIRONMENT_FILE);
        write_rgb_exr(&path, env.width as usize, env.height as usize, &env.pixels)?;
        written.push(path);
        let path = dir.join(SCENE_FILE);
        write_file(&path, self.xml.as_bytes())?;
        written.push(path);
        Ok(written)
    }
}

fn mesh_of(scene: &Scene, mesh: &PosedMesh) -> MitsubaMesh {
    MitsubaMesh {
        file: format!("{MESH_FOLDER}/{:03}.ply", mesh.mesh),
        name: scene.meshes[mesh.mesh].name.clone(),
        albedo: mesh.albedo,
        ply: ply::encode(mesh),
    }
}

/// `value` with the five XML special characters escaped (attribute values and text).
fn escape(value: &str) -> String {
    let mut out = String::with_capacity(value.len());
    for c in value.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// `text` made safe inside an XML comment: no `--`, no trailing `-`, no control characters.
fn comment_text(text: &str) -> String {
    let mut out: String = text.chars().map(|c| if c.is_control() && c != '\n' { ' ' } else { c }).collect();
    while out.contains("--") {
        out = out.replace("--", "- -");
    }
    if out.ends_with('-') {
        out.push(' ');
    }
    out
}

fn vec3(v: Vec3) -> String {
    format!("{}, {}, {}", v.x, v.y, v.z)
}

fn scene_xml(
    scene: &Scene,
    settings: &MitsubaSettings,
    env: &MitsubaEnvmap,
    meshes: &[MitsubaMesh],
) -> String {
    let camera = &scene.camera;
    let mut header = format!(
        "Exported by proxygi {} from the scene \"{}\" ({}), posed at t = {} s.\n",
        env!("CARGO_PKG_VERSION"),
        scene.name,
        scene.source().display(),
        settings.time
    );
    if let Some(description) = scene.description() {
        let _ = writeln!(header, "Description: {description}");
    }
    header.push_str(
        "Geometry: every render mesh as proxygi's Monte Carlo reference traces it (planes, the\n\
         scene's spheres tessellated, skinned meshes posed at t), two-sided diffuse with the\n\
         mesh's constant albedo. Environment: environment.exr in Mitsuba's lat-long layout,\n\
         turned by 180 degrees plus the scene's rotation (Mitsuba puts -Z at the image's left\n\
         edge, proxygi at its centre), scaled by the scene's intensity; SH-only environments\n\
         are evaluated to the image with negative radiance clamped to 0.\n\
         Render: mitsuba -Dmax_depth=1|2|-1 scene.xml (the environment seen directly, one\n\
         bounce, all bounces); -Dspp=N sets the samples per pixel.",
    );
    let mut xml = String::new();
    let _ = writeln!(xml, "<?xml version=\"1.0\" encoding=\"utf-8\"?>");
    let _ = writeln!(xml, "<!--\n{}\n-->", comment_text(&header));
    let _ = writeln!(xml, "<scene version=\"3.0.0\">");
    let _ = writeln!(xml, "    <default name=\"max_depth\" value=\"-1\"/>");
    let _ = writeln!(xml, "    <default name=\"spp\" value=\"{}\"/>", settings.spp);
    let _ = writeln!(xml, "    <integrator type=\"path\">");
    let _ = writeln!(xml, "        <integer name=\"max_depth\" value=\"$max_depth\"/>");
    let _ = writeln!(xml, "    </integrator>");
    let _ = writeln!(xml, "    <sensor type=\"perspective\">");
    let _ = writeln!(xml, "        <string name=\"fov_axis\" value=\"y\"/>");
    let _ = writeln!(xml, "        <float name=\"fov\" value=\"{}\"/>", camera.fov_y_deg);
    let _ = writeln!(xml, "        <transform name=\"to_world\">");
    let _ = writeln!(
        xml,
        "            <lookat origin=\"{}\" target=\"{}\" up=\"{}\"/>",
        vec3(camera.eye),
        vec3(camera.target),
        vec3(camera.up)
    );
    let _ = writeln!(xml, "        </transform>");
    let _ = writeln!(xml, "        <sampler type=\"independent\">");
    let _ = writeln!(xml, "            <integer name=\"sample_count\" value=\"$spp\"/>");
    let _ = writeln!(xml, "        </sampler>");
    let _ = writeln!(xml, "        <film type=\"hdrfilm\">");
    let _ = writeln!(xml, "            <integer name=\"width\" value=\"{}\"/>", settings.width);
    let _ = writeln!(xml, "            <integer name=\"height\" value=\"{}\"/>", settings.height);
    let _ = writeln!(xml, "            <rfilter type=\"box\"/>");
    let _ = writeln!(xml, "        </film>");
    let _ = writeln!(xml, "    </sensor>");
    let _ = writeln!(xml, "    <emitter type=\"envmap\">");
    let _ = writeln!(xml, "        <string name=\"filename\" value=\"{ENVIRONMENT_FILE}\"/>");
    let _ = writeln!(xml, "        <float name=\"scale\" value=\"{}\"/>", env.scale);
    let _ = writeln!(xml, "        <transform name=\"to_world\">");
    let _ = writeln!(xml, "            <rotate y=\"1\" angle=\"{}\"/>", env.to_world_y_deg);
    let _ = writeln!(xml, "        </transform>");
    let _ = writeln!(xml, "    </emitter>");
    for (i, mesh) in meshes.iter().enumerate() {
        let _ = writeln!(xml, "    <!-- {} -->", comment_text(&mesh.name));
        let _ = writeln!(xml, "    <shape type=\"ply\" id=\"mesh-{i}\">");
        let _ = writeln!(xml, "        <string name=\"filename\" value=\"{}\"/>", escape(&mesh.file));
        let _ = writeln!(xml, "        <bsdf type=\"twosided\">");
        let _ = writeln!(xml, "            <bsdf type=\"diffuse\">");
        let _ = writeln!(xml, "                <rgb name=\"reflectance\" value=\"{}\"/>", vec3(mesh.albedo));
        let _ = writeln!(xml, "            </bsdf>");
        let _ = writeln!(xml, "        </bsdf>");
        let _ = writeln!(xml, "    </shape>");
    }
    let _ = writeln!(xml, "</scene>");
    xml
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::envmap::{environment_from_image, environment_from_sh};

    /// Radiance of a [`MitsubaEnvmap`] arriving from world direction `d`, as Mitsuba's `envmap`
    /// evaluates it (the docs of [`MitsubaEnvmap`]): the tests' model of the emitter.
    fn mitsuba_radiance(env: &MitsubaEnvmap, d: Vec3) -> Vec3 {
        let v = glam::Quat::from_rotation_y(-env.to_world_y_deg.to_radians()) * d;
        let (w, h) = (env.image.width as usize, env.image.height as usize);
        use std::f32::consts::PI;
        let mut uv = Vec2::new(v.x.atan2(-v.z) / (2.0 * PI), v.y.clamp(-1.0, 1.0).acos() / PI);
        uv.x -= 0.5 / w as f32;
        uv -= uv.floor();
        let (x, y) = (uv.x * w as f32, uv.y * (h - 1) as f32);
        let (px, py) = ((x as usize).min(w - 1), (y as usize).min(h - 2));
        let (fx, fy) = (x - px as f32, y - py as f32);
        // The appended column `w` is a copy of column 0.
        let texel = |xx: usize, yy: usize| Vec3::from(env.image.pixels[yy * w + xx % w]);
        let top = texel(px, py).lerp(texel(px + 1, py), fx);
        let bottom = texel(px, py + 1).lerp(texel(px + 1, py + 1), fx);
        env.scale * top.lerp(bottom, fy)
    }

    /// Directions all around the sphere: the axes' neighbourhoods, near both poles, and
    /// generic ones in every octant (where left/right or front/back mistakes show).
    fn directions() -> Vec<Vec3> {
        let mut dirs = vec![
            Vec3::new(0.01, 0.02, -1.0),
            Vec3::new(1.0, 0.03, 0.02),
            Vec3::new(-0.02, 0.01, 1.0),
            Vec3::new(-1.0, -0.02, 0.03),
            Vec3::new(0.03, 0.999, 0.02),
            Vec3::new(-0.02, -0.999, 0.01),
        ];
        for k in 0..24 {
            let a = k as f32 * 0.83 + 0.2;
            let y = -0.95 + 1.9 * (k as f32 + 0.5) / 24.0;
            let r = (1.0 - y * y).sqrt();
            dirs.push(Vec3::new(r * a.cos(), y, r * a.sin()));
        }
        dirs.into_iter().map(Vec3::normalize).collect()
    }

    /// A 16 x 8 image with a distinct value in every texel and channel.
    fn test_image() -> Arc<EnvImage> {
        let (w, h) = (16u32, 8u32);
        let pixels = (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f32, (i / w) as f32);
                [1.0 + x + 17.0 * y, 0.5 + (x * 1.7).sin() + y, 3.0 + (y * 0.9).cos() * x]
            })
            .collect();
        Arc::new(EnvImage { width: w, height: h, pixels })
    }

    /// Mitsuba's reading of the converted image gives the radiance of the project's
    /// `Environment::image_radiance` (intensity and rotation applied) in every direction.
    #[test]
    fn envmap_conversion_keeps_the_radiance_of_every_direction() {
        for (intensity, rotation) in [(1.0, 0.0), (1.7, 37.0), (0.4, -120.0), (2.0, 180.0)] {
            let env =
                environment_from_image(test_image(), intensity, rotation, Path::new("test.exr")).unwrap();
            let mitsuba = MitsubaEnvmap::new(&env);
            assert_eq!((mitsuba.image.width, mitsuba.image.height), (16, 17));
            assert_eq!(mitsuba.scale, intensity);
            for d in directions() {
                let expected = env.image_radiance(d).unwrap();
                let got = mitsuba_radiance(&mitsuba, d);
                assert!(
                    (got - expected).length() < 1e-4 * expected.length(),
                    "intensity {intensity} rotation {rotation} d {d}: {got} vs {expected}"
                );
            }
        }
    }

    /// The conversion's convention in words: the source's centre column (the project's -Z)
    /// is Mitsuba's +Z column before the half turn, and the to_world turn brings it back.
    #[test]
    fn the_project_front_is_the_centre_of_the_image_turned_by_half_a_turn() {
        let (w, h) = (8u32, 4u32);
        let mut pixels = vec![[0.0; 3]; (w * h) as usize];
        for y in 0..h as usize {
            pixels[y * w as usize + 3] = [1.0, 0.0, 0.0];
            pixels[y * w as usize + 4] = [1.0, 0.0, 0.0];
        }
        let env = environment_from_image(
            Arc::new(EnvImage { width: w, height: h, pixels }),
            1.0,
            0.0,
            Path::new("t"),
        )
        .unwrap();
        let mitsuba = MitsubaEnvmap::new(&env);
        assert_eq!(mitsuba.to_world_y_deg, 180.0);
        assert!((mitsuba_radiance(&mitsuba, -Vec3::Z).x - 1.0).abs() < 1e-6);
        assert!(mitsuba_radiance(&mitsuba, Vec3::Z).x.abs() < 1e-6);
        assert!(mitsuba_radiance(&mitsuba, Vec3::X).x.abs() < 1e-6);
    }

    /// An SH-only environment becomes an image of its radiance, clamped at 0: Mitsuba's
    /// reading matches `max(0, L_sh(d))` up to the bilinear interpolation of the smooth SH.
    #[test]
    fn sh_environment_is_evaluated_and_clamped() {
        let mut coeffs = vec![[0.0f32; 3]; 16];
        coeffs[0] = [2.0, 1.5, 1.0];
        coeffs[2] = [1.2, 0.2, -0.5];
        coeffs[3] = [0.6, -0.3, 0.2];
        coeffs[6] = [-0.4, 0.3, 0.1];
        coeffs[10] = [0.2, 0.1, -0.3];
        let env = environment_from_sh(&coeffs, Path::new("sh")).unwrap();
        let mitsuba = MitsubaEnvmap::new(&env);
        assert_eq!((mitsuba.image.width, mitsuba.image.height), (SH_IMAGE_WIDTH, SH_IMAGE_WIDTH + 1));
        assert_eq!(mitsuba.scale, 1.0);
        assert!(mitsuba.image.pixels.iter().flatten().all(|&c| c >= 0.0));
        let mut negative = 0;
        for d in directions() {
            let sh = eval_sh(&env.sh, d);
            negative += usize::from(sh.min_element() < 0.0);
            let expected = sh.max(Vec3::ZERO);
            let got = mitsuba_radiance(&mitsuba, d);
            assert!((got - expected).length() < 2e-3 * env.sh[0].length(), "d {d}: {got} vs {expected}");
        }
        assert!(negative > 0, "the test SH rings below zero somewhere");
    }

    fn small_scene() -> Scene {
        let json = r#"{
            "description": "a <test> & \"quotes\" -- with dashes -",
            "camera": { "eye": [0, 1.5, 4], "target": [0, 0.4, 0], "up": [0, 1, 0], "fov_y_deg": 35 },
            "environment": { "sh": [[1.7, 1.7, 1.7], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0],
                                    [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]] },
            "planes": [ { "point": [0, 0, 0], "normal": [0, 1, 0], "half_extent": 3, "albedo": [0.5, 0.6, 0.7] } ],
            "spheres": [ { "center": [0, 0.5, 0], "radius": 0.5, "albedo": [0.8, 0.2, 0.1] } ],
            "meshes": [ { "builtin": "mannequin", "transform": { "translation": [1, 0, 0] } } ],
            "time": 0.3
        }"#;
        Scene::from_json_str(json, Path::new("."), "small.json").unwrap()
    }

    fn settings() -> MitsubaSettings {
        MitsubaSettings { width: 96, height: 64, spp: 32, time: 0.3 }
    }

    /// The element names of `xml` in document order, with their attributes, parsed by a
    /// real XML parser (fails on malformed XML).
    fn elements(xml: &str) -> Vec<(String, Vec<(String, String)>)> {
        let mut out = Vec::new();
        for event in xml::reader::EventReader::from_str(xml) {
            if let xml::reader::XmlEvent::StartElement { name, attributes, .. } = event.unwrap() {
                let attributes = attributes.into_iter().map(|a| (a.name.local_name, a.value)).collect();
                out.push((name.local_name, attributes));
            }
        }
        out
    }

    fn attribute<'a>(element: &'a (String, Vec<(String, String)>), key: &str) -> Option<&'a str> {
        element.1.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// The XML parses, has the documented structure and names every PLY file once.
    #[test]
    fn xml_parses_and_describes_the_scene() {
        let scene = small_scene();
        let export = MitsubaScene::new(&scene, &settings());
        let elements = elements(&export.xml);
        assert_eq!(elements[0].0, "scene");
        assert_eq!(attribute(&elements[0], "version"), Some("3.0.0"));
        let find = |name: &str| elements.iter().filter(|e| e.0 == name).collect::<Vec<_>>();
        let defaults = find("default");
        assert_eq!(attribute(defaults[0], "name"), Some("max_depth"));
        assert_eq!(attribute(defaults[0], "value"), Some("-1"));
        assert_eq!(attribute(find("integrator")[0], "type"), Some("path"));
        let integers = find("integer");
        assert!(integers.iter().any(|e| attribute(e, "value") == Some("$max_depth")));
        assert!(integers
            .iter()
            .any(|e| attribute(e, "name") == Some("width") && attribute(e, "value") == Some("96")));
        assert!(integers
            .iter()
            .any(|e| attribute(e, "name") == Some("height") && attribute(e, "value") == Some("64")));
        let lookat = find("lookat");
        assert_eq!(attribute(lookat[0], "origin"), Some("0, 1.5, 4"));
        assert_eq!(attribute(lookat[0], "target"), Some("0, 0.4, 0"));
        assert!(find("float")
            .iter()
            .any(|e| attribute(e, "name") == Some("fov") && attribute(e, "value") == Some("35")));
        assert_eq!(attribute(find("emitter")[0], "type"), Some("envmap"));
        assert_eq!(attribute(find("rotate")[0], "angle"), Some("180"));
        let shapes = find("shape");
        assert_eq!(shapes.len(), export.meshes.len());
        assert_eq!(export.meshes.len(), scene.meshes.len(), "every render mesh has triangles");
        let files: Vec<&str> = find("string")
            .iter()
            .filter(|e| attribute(e, "name") == Some("filename"))
            .map(|e| attribute(e, "value").unwrap())
            .collect();
        assert_eq!(files[0], ENVIRONMENT_FILE);
        for (mesh, file) in export.meshes.iter().zip(&files[1..]) {
            assert_eq!(mesh.file, *file);
        }
        // The plane's and the sphere's albedos, as the reference sees them.
        let reflectances: Vec<&str> = find("rgb").iter().map(|e| attribute(e, "value").unwrap()).collect();
        assert_eq!(&reflectances[..2], ["0.5, 0.6, 0.7", "0.8, 0.2, 0.1"]);
        assert!(export.xml.contains("Description: a <test> &"), "the comment keeps the description");
    }

    /// Each PLY has the documented header and exactly the size its counts imply; the
    /// vertices are the posed mesh's.
    #[test]
    fn ply_files_have_the_header_and_size_of_the_posed_meshes() {
        let scene = small_scene();
        let export = MitsubaScene::new(&scene, &settings());
        let posed = posed_triangles(&scene, &scene.pose_at(0.3));
        for (mesh, posed) in export.meshes.iter().zip(&posed) {
            let end = b"end_header\n";
            let header_len =
                mesh.ply.windows(end.len()).position(|w| w == end).expect("a PLY header") + end.len();
            let header = std::str::from_utf8(&mesh.ply[..header_len]).unwrap();
            let (n, f) = (posed.positions.len(), posed.indices.len() / 3);
            assert_eq!(header, ply::header(n, f));
            assert!(header.starts_with("ply\nformat binary_little_endian 1.0\n"));
            assert_eq!(mesh.ply.len(), header_len + n * ply::VERTEX_BYTES + f * ply::FACE_BYTES);
            let float = |k: usize| {
                let at = header_len + 4 * k;
                f32::from_le_bytes(mesh.ply[at..at + 4].try_into().unwrap())
            };
            let last = n - 1;
            assert_eq!(
                Vec3::new(float(6 * last), float(6 * last + 1), float(6 * last + 2)),
                posed.positions[last]
            );
            assert_eq!(Vec3::new(float(3), float(4), float(5)), posed.normals[0]);
            let first_face = header_len + n * ply::VERTEX_BYTES;
            assert_eq!(mesh.ply[first_face], 3);
            assert_eq!(mesh.albedo, posed.albedo);
        }
    }

    /// The export is posed at its time: a walking mannequin moves between two times.
    #[test]
    fn meshes_are_posed_at_the_export_time() {
        let scene = small_scene();
        let a = MitsubaScene::new(&scene, &settings());
        let b = MitsubaScene::new(&scene, &MitsubaSettings { time: 0.9, ..settings() });
        assert_eq!(a.meshes[0].ply, b.meshes[0].ply, "the plane is static");
        assert_ne!(a.meshes.last().unwrap().ply, b.meshes.last().unwrap().ply, "the mannequin walks");
    }

    #[test]
    fn writes_every_file_into_a_new_folder() {
        let dir = std::env::temp_dir().join(format!("proxygi-mitsuba-export-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let export = MitsubaScene::new(&small_scene(), &settings());
        let written = export.write(&dir.join("nested")).unwrap();
        assert_eq!(written.len(), export.meshes.len() + 2);
        let xml = std::fs::read_to_string(dir.join("nested").join(SCENE_FILE)).unwrap();
        assert_eq!(xml, export.xml);
        let env = crate::envmap::load_env_image(&dir.join("nested").join(ENVIRONMENT_FILE)).unwrap();
        assert_eq!(env, export.environment.image);
        let ply = std::fs::read(dir.join("nested").join(&export.meshes[1].file)).unwrap();
        assert_eq!(ply, export.meshes[1].ply);
        let leftovers: Vec<_> = std::fs::read_dir(dir.join("nested"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
        // A folder that cannot be created is named in the error.
        let blocker = dir.join("file");
        std::fs::write(&blocker, b"x").unwrap();
        let err = export.write(&blocker.join("sub")).unwrap_err();
        assert!(err.to_string().contains("file"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn comments_and_attributes_are_escaped() {
        assert_eq!(escape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&apos;");
        assert_eq!(comment_text("x -- y ---z-"), "x - - y - - -z- ");
    }
}
