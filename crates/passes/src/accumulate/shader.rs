//! WGSL assembly: every accumulation pass's module is the shared snippets followed by the
//! pass's own file, joined in a fixed order (WGSL resolves module-scope names in any order,
//! so the order only matters for reading error messages).
//!
//! Shared code is included, never duplicated: the table lookups are `proxygi-tables`'
//! `tables.wgsl` and the SH products are `proxygi-core`'s generated `product_gen.wgsl`.

/// `tables.wgsl` of `proxygi-tables`: the packed shading tables and their lookups.
const TABLES: &str = proxygi_tables::TABLES_WGSL;
/// `product_gen.wgsl` of `proxygi-core`: `sh_mul16`, `sh_square16` (generated).
const PRODUCTS: &str = include_str!("../../../core/src/product_gen.wgsl");
const COMMON: &str = include_str!("common.wgsl");
const SH: &str = include_str!("sh.wgsl");
const PROXY_TERMS: &str = include_str!("proxy_terms.wgsl");
const SHADE: &str = include_str!("shade.wgsl");
/// The coarse samples the resolve reads (`CoarseSample`).
const COARSE_SAMPLE: &str = include_str!("coarse_sample.wgsl");
/// The splats' vertex stage and receiver bindings.
pub(crate) const SPLAT: &str = include_str!("splat.wgsl");
/// Per-workgroup proxy culling of the compute passes that loop over the proxies (the tiled
/// accumulation, the reshade fallback).
pub(crate) const CULL: &str = include_str!("cull.wgsl");

/// The full source of a pass: the shared snippets, then `parts`.
#[must_use]
pub(crate) fn source(parts: &[&str]) -> String {
    [COMMON, SH, TABLES, PRODUCTS, PROXY_TERMS, SHADE, COARSE_SAMPLE]
        .iter()
        .chain(parts)
        .copied()
        .collect::<Vec<_>>()
        .join("\n")
}

/// A shader module named `label` from [`source`]`(parts)`.
#[must_use]
pub(crate) fn module(device: &wgpu::Device, label: &str, parts: &[&str]) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source(parts).into()),
    })
}

#[cfg(test)]
mod tests {
    /// Every pass's module parses and validates with naga's default (WebGPU) capabilities.
    #[test]
    fn every_pass_validates() {
        for (name, src) in crate::wgsl_sources::all() {
            let module = naga::front::wgsl::parse_str(&src)
                .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&src)));
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::default(),
            )
            .validate(&module)
            .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&src)));
        }
    }
}
