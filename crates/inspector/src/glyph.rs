//! The SH glyph of a picked pixel: its occlusion vector `O_p` (PG07 eq. 4, the
//! exponentiated sum of the proxies' log-visibility vectors), the environment lighting `L`
//! and their pointwise product, drawn as small latitude-longitude images.
//!
//! Each function is evaluated on the CPU with `proxygi_core::basis::sh16` on an
//! equirectangular grid in the project's convention (direction `d` maps to `u = 0.5 +
//! atan2(d.x, -d.z) / 2pi`, `v = acos(d.y) / pi`, row 0 at +Y). [`GlyphPanel`] is the
//! panel: the pixel picked in the viewport, the read-back of its SH vector, the images.

use std::f32::consts::PI;

use glam::Vec3;
use proxygi_core::basis::sh16;

use super::buffer_browser::{BufferCatalog, EntryKind};
use super::colormap::Colormap;
use super::readback::{tag_of, texel_at, TexelProbe, TexelSource};

/// Name fragment of the SH group the glyph shows by default (the exponentiated `O_p`).
const OCCLUSION_GROUP_HINT: &str = "occlusion";

/// Glyph image width in texels (height is half of it).
pub const GLYPH_WIDTH: usize = 96;
/// Glyph image height in texels.
pub const GLYPH_HEIGHT: usize = GLYPH_WIDTH / 2;

/// Unit direction at the centre of texel `(i, j)` of a `width` x `height` lat-long image.
#[must_use]
pub fn direction_of_texel(i: usize, j: usize, width: usize, height: usize) -> Vec3 {
    let u = (i as f32 + 0.5) / width as f32;
    let v = (j as f32 + 0.5) / height as f32;
    let theta = v * PI;
    let phi = (u - 0.5) * 2.0 * PI;
    // Inverse of u = 0.5 + atan2(d.x, -d.z) / 2pi, v = acos(d.y) / pi.
    Vec3::new(theta.sin() * phi.sin(), theta.cos(), -theta.sin() * phi.cos())
}

/// `(u, v)` in `[0, 1]^2` of unit direction `d`.
#[must_use]
pub fn uv_of_direction(d: Vec3) -> (f32, f32) {
    let d = d.normalize_or(Vec3::Y);
    (0.5 + d.x.atan2(-d.z) / (2.0 * PI), d.y.clamp(-1.0, 1.0).acos() / PI)
}

/// A scalar order-4 SH function on the lat-long grid, row-major.
#[must_use]
pub fn latlong_scalar(coeffs: &[f32; 16], width: usize, height: usize) -> Vec<f32> {
    let mut out = Vec::with_capacity(width * height);
    for j in 0..height {
        for i in 0..width {
            let y = sh16(direction_of_texel(i, j, width, height));
            out.push(y.iter().zip(coeffs).map(|(b, c)| b * c).sum());
        }
    }
    out
}

/// An RGB order-4 SH function on the lat-long grid, row-major.
#[must_use]
pub fn latlong_rgb(coeffs: &[Vec3; 16], width: usize, height: usize) -> Vec<Vec3> {
    let mut out = Vec::with_capacity(width * height);
    for j in 0..height {
        for i in 0..width {
            let y = sh16(direction_of_texel(i, j, width, height));
            out.push(y.iter().zip(coeffs).map(|(b, c)| *b * *c).sum());
        }
    }
    out
}

/// Colours a scalar image over `[lo, hi]` with `map`.
#[must_use]
pub fn scalar_image(
    values: &[f32],
    width: usize,
    height: usize,
    lo: f32,
    hi: f32,
    map: Colormap,
) -> egui::ColorImage {
    let span = if hi > lo { hi - lo } else { 1.0 };
    let pixels = values.iter().map(|v| map.color32((v - lo) / span)).collect();
    egui::ColorImage::new([width, height], pixels)
}

/// Shows a linear RGB image with white at `white` (negative lobes clamp to black).
#[must_use]
pub fn rgb_image(values: &[Vec3], width: usize, height: usize, white: f32) -> egui::ColorImage {
    let scale = if white > 0.0 { 1.0 / white } else { 1.0 };
    let pixels = values
        .iter()
        .map(|v| {
            let c = (*v * scale).clamp(Vec3::ZERO, Vec3::ONE);
            egui::Color32::from(egui::Rgba::from_rgb(c.x, c.y, c.z))
        })
        .collect();
    egui::ColorImage::new([width, height], pixels)
}

/// The three glyph images of one pixel plus the numbers shown beside them.
pub struct Glyph {
    /// `O_p` over `[0, 1]` (SH ringing outside shows clamped).
    pub occlusion: egui::ColorImage,
    /// `L`, white at its maximum.
    pub lighting: egui::ColorImage,
    /// `O_p(s) L(s)`, the lighting the pixel sees, white at `L`'s maximum.
    pub visible: egui::ColorImage,
    /// Range of `O_p` over the grid.
    pub occlusion_range: (f32, f32),
    /// Largest channel of `L` over the grid.
    pub lighting_max: f32,
}

impl Glyph {
    /// Evaluates the glyph of occlusion `o_p` under lighting `l`.
    #[must_use]
    pub fn new(o_p: &[f32; 16], l: &[Vec3; 16]) -> Self {
        let (w, h) = (GLYPH_WIDTH, GLYPH_HEIGHT);
        let occ = latlong_scalar(o_p, w, h);
        let light = latlong_rgb(l, w, h);
        let visible: Vec<Vec3> = occ.iter().zip(&light).map(|(o, l)| *o * *l).collect();
        let lighting_max = light.iter().map(|v| v.max_element()).fold(0.0f32, f32::max);
        let occlusion_range =
            occ.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        Self {
            occlusion: scalar_image(&occ, w, h, 0.0, 1.0, Colormap::Viridis),
            lighting: rgb_image(&light, w, h, lighting_max),
            visible: rgb_image(&visible, w, h, lighting_max),
            occlusion_range,
            lighting_max,
        }
    }
}

/// The SH glyph panel's state.
#[derive(Default)]
pub struct GlyphPanel {
    /// SH group shown.
    group: Option<String>,
    /// Picked point, as viewport uv.
    uv: Option<egui::Vec2>,
    probe: TexelProbe,
    /// Coefficients at the picked texel, and the texel.
    values: Option<([f32; 16], (u32, u32))>,
    textures: Option<[egui::TextureHandle; 3]>,
    /// Range of `O_p` and max of `L` over the glyph grid.
    numbers: Option<((f32, f32), f32)>,
    error: Option<String>,
}

impl GlyphPanel {
    /// The SH vector read at the picked pixel and its texel.
    #[must_use]
    pub fn values(&self) -> Option<([f32; 16], (u32, u32))> {
        self.values
    }

    /// Whether a read-back is in flight.
    #[must_use]
    pub fn busy(&self) -> bool {
        self.probe.busy()
    }

    /// Whether a pixel is picked (its `O_p` is read from every frame).
    #[must_use]
    pub fn picked(&self) -> bool {
        self.uv.is_some()
    }

    /// Picks the pixel at viewport `uv`; its values are read on the next request.
    pub fn pick(&mut self, uv: egui::Vec2) {
        self.uv = Some(uv);
        self.values = None;
    }

    /// Forgets the picked pixel (a new scene).
    pub fn clear(&mut self) {
        self.uv = None;
        self.values = None;
    }

    /// Starts reading the shown group at the picked pixel of the main renderer's `catalog`.
    pub fn request(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, catalog: &BufferCatalog) {
        let (Some(uv), Some(group)) = (self.uv, self.group.as_deref()) else { return };
        if self.probe.busy() {
            return;
        }
        let Some(textures) = catalog.entry(group).and_then(|e| catalog.sh_textures(e)) else { return };
        let (x, y) = texel_at(uv, textures[0].width(), textures[0].height());
        let sources = textures.map(|t| TexelSource { texture: t, layer: 0 });
        self.probe.request(device, queue, tag_of(group), x, y, &sources);
    }

    /// Collects a finished read-back and draws the glyph of it under `lighting` (the
    /// renderer's, [`proxygi_passes::Renderer::lighting`]).
    pub fn poll(&mut self, ctx: &egui::Context, device: &wgpu::Device, lighting: &[Vec3; 16]) {
        let Some(result) = self.probe.poll(device) else { return };
        if self.group.as_deref().map(tag_of) != Some(result.tag) {
            return;
        }
        let mut o_p = [0.0f32; 16];
        let mut error = None;
        for (k, value) in result.values.iter().enumerate() {
            match value {
                Ok(v) => {
                    for (c, x) in v.iter().take(4).enumerate() {
                        o_p[4 * k + c] = *x;
                    }
                }
                Err(e) => error = Some(e.to_string()),
            }
        }
        self.error = error;
        if self.error.is_none() && self.uv.is_some() {
            self.values = Some((o_p, (result.x, result.y)));
            self.update_images(ctx, &o_p, lighting);
        }
    }

    fn update_images(&mut self, ctx: &egui::Context, o_p: &[f32; 16], lighting: &[Vec3; 16]) {
        let glyph = Glyph::new(o_p, lighting);
        self.numbers = Some((glyph.occlusion_range, glyph.lighting_max));
        let images = [glyph.occlusion, glyph.lighting, glyph.visible];
        match &mut self.textures {
            Some(textures) => {
                for (t, image) in textures.iter_mut().zip(images) {
                    t.set(image, egui::TextureOptions::NEAREST);
                }
            }
            None => {
                let [a, b, c] = images;
                self.textures = Some([
                    ctx.load_texture("glyph_occlusion", a, egui::TextureOptions::NEAREST),
                    ctx.load_texture("glyph_lighting", b, egui::TextureOptions::NEAREST),
                    ctx.load_texture("glyph_visible", c, egui::TextureOptions::NEAREST),
                ]);
            }
        }
    }

    /// Draws the panel: the SH group picker and the glyph of the picked pixel.
    pub fn ui(&mut self, ui: &mut egui::Ui, catalog: &BufferCatalog) {
        let groups: Vec<&str> = catalog
            .entries
            .iter()
            .filter(|e| matches!(e.kind, EntryKind::Sh16(_)))
            .map(|e| e.name.as_str())
            .collect();
        if self.group.as_deref().is_none_or(|g| !groups.contains(&g)) {
            let default = groups.iter().find(|g| g.contains(OCCLUSION_GROUP_HINT)).or_else(|| groups.first());
            self.group = default.map(|g| (*g).to_owned());
        }
        egui::ComboBox::from_label("SH vector")
            .selected_text(self.group.clone().unwrap_or_default())
            .show_ui(ui, |ui| {
                for g in &groups {
                    ui.selectable_value(&mut self.group, Some((*g).to_owned()), *g);
                }
            });
        let Some((_, texel)) = self.values else {
            ui.weak("Click a pixel in the viewport to see O_p and the lighting there.");
            if let Some(e) = &self.error {
                ui.colored_label(ui.visuals().error_fg_color, e);
            }
            return;
        };
        ui.label(format!("texel ({}, {}) of the receiver buffer", texel.0, texel.1));
        if let (Some(textures), Some(((lo, hi), lmax))) = (&self.textures, self.numbers) {
            let size = egui::vec2(GLYPH_WIDTH as f32 * 2.0, GLYPH_HEIGHT as f32 * 2.0);
            let captions = [
                format!("O_p (viridis over [0, 1]; range {lo:.3} .. {hi:.3})"),
                format!("L (white = {lmax:.3})"),
                "O_p · L: the lighting the pixel sees".to_owned(),
            ];
            for (texture, caption) in textures.iter().zip(captions) {
                ui.label(caption);
                ui.add(egui::Image::new(egui::load::SizedTexture::new(texture.id(), size)));
            }
        }
    }

    /// Marks the picked pixel in the viewport `rect`.
    pub fn paint_crosshair(&self, painter: &egui::Painter, rect: egui::Rect) {
        let Some(uv) = self.uv else { return };
        let at = rect.min + uv * rect.size();
        let stroke = egui::Stroke::new(1.5, egui::Color32::from_rgb(255, 60, 200));
        for (a, b) in
            [(egui::vec2(-9.0, 0.0), egui::vec2(-3.0, 0.0)), (egui::vec2(3.0, 0.0), egui::vec2(9.0, 0.0))]
        {
            painter.line_segment([at + a, at + b], stroke);
            painter.line_segment([at + a.yx(), at + b.yx()], stroke);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // f32 trigonometry on unit vectors: a few ulps.
    const TOL: f32 = 1e-5;

    #[test]
    fn texel_directions_invert_the_equirect_mapping() {
        let (w, h) = (16, 8);
        for j in 0..h {
            for i in 0..w {
                let d = direction_of_texel(i, j, w, h);
                assert!((d.length() - 1.0).abs() < TOL);
                let (u, v) = uv_of_direction(d);
                assert!((u - (i as f32 + 0.5) / w as f32).abs() < TOL, "u at ({i}, {j})");
                assert!((v - (j as f32 + 0.5) / h as f32).abs() < TOL, "v at ({i}, {j})");
            }
        }
        // Row 0 is the +Y pole side; the image centre looks down -Z (u = 0.5).
        assert!(direction_of_texel(0, 0, w, h).y > 0.9);
        let centre = uv_of_direction(Vec3::NEG_Z);
        assert!((centre.0 - 0.5).abs() < TOL && (centre.1 - 0.5).abs() < TOL);
    }

    #[test]
    fn evaluates_known_functions() {
        // The constant 1 is sqrt(4 pi) y_00 (PG07 eq. 3); y_10 = 0.4886 z (docs/method.md section 2).
        let mut one = [0.0f32; 16];
        one[0] = (4.0 * PI).sqrt();
        assert!(latlong_scalar(&one, 8, 4).iter().all(|v| (v - 1.0).abs() < TOL));
        let mut z = [0.0f32; 16];
        z[2] = 1.0;
        let (w, h) = (8, 4);
        let values = latlong_scalar(&z, w, h);
        for j in 0..h {
            for i in 0..w {
                let expected = 0.488_602_5 * direction_of_texel(i, j, w, h).z;
                assert!((values[j * w + i] - expected).abs() < TOL);
            }
        }
    }

    #[test]
    fn unoccluded_glyph_shows_the_lighting_unchanged() {
        let mut o_p = [0.0f32; 16];
        o_p[0] = (4.0 * PI).sqrt();
        let mut l = [Vec3::ZERO; 16];
        l[0] = Vec3::new(1.0, 0.5, 0.25);
        l[2] = Vec3::splat(0.3);
        let glyph = Glyph::new(&o_p, &l);
        assert_eq!(glyph.lighting.pixels, glyph.visible.pixels);
        assert!((glyph.occlusion_range.0 - 1.0).abs() < TOL && (glyph.occlusion_range.1 - 1.0).abs() < TOL);
        assert_eq!(glyph.occlusion.size, [GLYPH_WIDTH, GLYPH_HEIGHT]);
    }
}
