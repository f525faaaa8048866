//! The GPU form of [`ShadingTables`]: one storage buffer, a fixed header then the entries.
//!
//! Layout (`tables.wgsl`'s `ShadingTables` struct mirrors it; `wgsl_validates_and_matches_the_layout`
//! below and the passes' layout test compare them):
//!
//! | bytes | contents |
//! |---|---|
//! | 0..64 | [`GpuTableLayout`]: four [`GpuLut`] descriptors, in the order `log_visibility`, `visibility`, `ol`, `exact_m` |
//! | 64.. | `data`: every table's entries, f32, entry after entry, `N` floats per entry (4, 3, 2, 16), tables back to back |
//!
//! A descriptor's `offset` counts f32 values from the start of `data` (not of the buffer),
//! so entry `k`, component `i` of a table lies at `data[offset + k * N + i]`. The WGSL
//! `lut_sample_*` functions repeat [`Lut::sample`]'s arithmetic step by step.

use bytemuck::{Pod, Zeroable};
use proxygi_core::shading_tables::ShadingTables;
use proxygi_core::Lut;

/// Where one table lives in `data`, and its abscissa range.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuLut {
    /// First f32 of the table, counted from the start of `data`.
    pub offset: u32,
    /// Number of entries (at least two).
    pub len: u32,
    /// Abscissa of the first entry.
    pub x_min: f32,
    /// Abscissa of the last entry.
    pub x_max: f32,
}

/// The buffer's header: one descriptor per table (`ShadingTables` in `tables.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuTableLayout {
    /// Order-4 ZH log visibility, 4 floats per entry, against `sin(theta)`.
    pub log_visibility: GpuLut,
    /// Order-3 ZH blocker visibility (cap), 3 floats per entry, against `sin(theta)`.
    pub visibility: GpuLut,
    /// OL coefficients `(a, b)`, 2 floats per entry, against `|fhat|`.
    pub ol: GpuLut,
    /// Packed exact indirect operator, 16 floats per entry, against `sin(theta)`.
    pub exact_m: GpuLut,
}

const _: () = assert!(std::mem::size_of::<GpuLut>() == 16);
const _: () = assert!(std::mem::size_of::<GpuTableLayout>() == GpuTableLayout::HEADER_BYTES);

impl GpuTableLayout {
    /// Size of the header in bytes; `data` starts here.
    pub const HEADER_BYTES: usize = 64;
    /// Size of the header in f32 slots.
    pub const HEADER_WORDS: usize = Self::HEADER_BYTES / 4;
}

/// The packed tables: the header and the entries, ready to upload as one storage buffer.
#[derive(Clone, Debug, PartialEq)]
pub struct GpuTables {
    /// The header, also stored (bit for bit) in the first [`GpuTableLayout::HEADER_WORDS`]
    /// slots of `blob`.
    pub layout: GpuTableLayout,
    /// The whole buffer as f32 slots: header (u32 fields bit-cast) then `data`.
    pub blob: Vec<f32>,
}

impl GpuTables {
    /// The buffer's bytes, for `wgpu::Queue::write_buffer` or `create_buffer_init`.
    #[must_use]
    pub fn bytes(&self) -> &[u8] {
        bytemuck::cast_slice(&self.blob)
    }

    /// `data`, the part after the header.
    #[must_use]
    pub fn data(&self) -> &[f32] {
        &self.blob[GpuTableLayout::HEADER_WORDS..]
    }
}

fn append<const N: usize>(data: &mut Vec<f32>, lut: &Lut<N>) -> GpuLut {
    let offset = u32::try_from(data.len()).expect("tables fit in u32 offsets");
    let len = u32::try_from(lut.len()).expect("tables fit in u32 lengths");
    data.extend(lut.values.iter().flatten());
    GpuLut { offset, len, x_min: lut.x_min, x_max: lut.x_max }
}

/// Packs the tables into one buffer with the layout documented in the module.
///
/// # Panics
/// If the tables hold more than `u32::MAX` floats (the WGSL indexes them with `u32`).
#[must_use]
pub fn pack(tables: &ShadingTables) -> GpuTables {
    let mut data = Vec::new();
    let layout = GpuTableLayout {
        log_visibility: append(&mut data, &tables.log_visibility),
        visibility: append(&mut data, &tables.visibility),
        ol: append(&mut data, &tables.ol),
        exact_m: append(&mut data, &tables.exact_m),
    };
    let mut blob: Vec<f32> = bytemuck::cast_slice(bytemuck::bytes_of(&layout)).to_vec();
    blob.extend(data);
    GpuTables { layout, blob }
}

/// `Lut::sample` on the packed buffer, for tests that check the layout (the WGSL repeats
/// this arithmetic).
#[must_use]
pub fn sample_packed<const N: usize>(tables: &GpuTables, lut: &GpuLut, x: f32) -> [f32; N] {
    let data = tables.data();
    let last = (lut.len - 1) as f32;
    let t = ((x - lut.x_min) / (lut.x_max - lut.x_min) * last).clamp(0.0, last);
    let k = (t.floor() as u32).min(lut.len - 2);
    let f = t - k as f32;
    let base = (lut.offset + k * N as u32) as usize;
    std::array::from_fn(|i| {
        let (a, b) = (data[base + i], data[base + N + i]);
        a + (b - a) * f
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{generate, smooth_clamp, TableSpec, TABLES_WGSL};

    fn packed() -> (ShadingTables, GpuTables) {
        let t = smooth_clamp(&generate(&TableSpec { sin_theta_len: 64, ol_len: 32 }), 15.0, 10.0);
        let p = pack(&t);
        (t, p)
    }

    #[test]
    fn layout_is_contiguous_and_the_header_is_in_the_blob() {
        let (t, p) = packed();
        let l = p.layout;
        assert_eq!((l.log_visibility.offset, l.log_visibility.len), (0, 64));
        assert_eq!((l.visibility.offset, l.visibility.len), (64 * 4, 64));
        assert_eq!((l.ol.offset, l.ol.len), (64 * 4 + 64 * 3, 32));
        assert_eq!((l.exact_m.offset, l.exact_m.len), (64 * 7 + 32 * 2, 64));
        assert_eq!(p.blob.len(), GpuTableLayout::HEADER_WORDS + 64 * (4 + 3 + 16) + 32 * 2);
        assert_eq!(&p.bytes()[..GpuTableLayout::HEADER_BYTES], bytemuck::bytes_of(&l));
        assert_eq!((l.ol.x_min, l.ol.x_max), (t.ol.x_min, t.ol.x_max));
    }

    // The packed lookup is Lut::sample bit for bit, inside and outside the range.
    #[test]
    fn packed_lookups_equal_lut_sample() {
        let (t, p) = packed();
        let l = p.layout;
        for k in -20..=1020 {
            let x = k as f32 / 1000.0;
            assert_eq!(sample_packed::<4>(&p, &l.log_visibility, x), t.log_visibility.sample(x));
            assert_eq!(sample_packed::<3>(&p, &l.visibility, x), t.visibility.sample(x));
            assert_eq!(sample_packed::<16>(&p, &l.exact_m, x), t.exact_m.sample(x));
            let n = x * 7.0;
            assert_eq!(sample_packed::<2>(&p, &l.ol, n), t.ol.sample(n));
        }
    }

    /// `tables.wgsl` with a binding and an entry point that calls every lookup.
    fn test_module_source() -> String {
        format!(
            "@group(0) @binding(0) var<storage, read> shading_tables: ShadingTables;\n\
             @group(0) @binding(1) var<storage, read_write> out: array<f32>;\n\
             {TABLES_WGSL}\n\
             @compute @workgroup_size(1)\n\
             fn main() {{\n\
                 let m = lut_sample_exact_m(0.5);\n\
                 out[0] = lut_sample_log_visibility(0.5).w + lut_sample_visibility(0.5).z\n\
                     + lut_sample_ol(1.0).y + m[3].w;\n\
             }}\n"
        )
    }

    // The WGSL is valid, and its struct layout is the Rust header's (offsets and sizes).
    #[test]
    fn wgsl_validates_and_matches_the_layout() {
        let module = naga::front::wgsl::parse_str(&test_module_source()).unwrap_or_else(|e| panic!("{e}"));
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(&module)
            .unwrap_or_else(|e| panic!("{e:?}"));
        let find = |name: &str| {
            module
                .types
                .iter()
                .find(|(_, t)| t.name.as_deref() == Some(name))
                .map(|(_, t)| t.inner.clone())
                .unwrap_or_else(|| panic!("no struct {name}"))
        };
        let naga::TypeInner::Struct { members, span } = find("LutDesc") else {
            panic!("LutDesc is not a struct")
        };
        assert_eq!(span as usize, std::mem::size_of::<GpuLut>());
        let offsets: Vec<usize> = members.iter().map(|m| m.offset as usize).collect();
        let rust = [
            std::mem::offset_of!(GpuLut, offset),
            std::mem::offset_of!(GpuLut, len),
            std::mem::offset_of!(GpuLut, x_min),
            std::mem::offset_of!(GpuLut, x_max),
        ];
        assert_eq!(offsets, rust);
        let naga::TypeInner::Struct { members, .. } = find("ShadingTables") else { panic!("not a struct") };
        let names: Vec<(&str, u32)> =
            members.iter().map(|m| (m.name.as_deref().unwrap_or(""), m.offset)).collect();
        assert_eq!(
            names,
            [
                ("log_visibility", std::mem::offset_of!(GpuTableLayout, log_visibility) as u32),
                ("visibility", std::mem::offset_of!(GpuTableLayout, visibility) as u32),
                ("ol", std::mem::offset_of!(GpuTableLayout, ol) as u32),
                ("exact_m", std::mem::offset_of!(GpuTableLayout, exact_m) as u32),
                ("data", GpuTableLayout::HEADER_BYTES as u32)
            ]
        );
    }
}
