//! Every shader module of the crate as its pipelines build it, for the naga tests
//! (`overrides`, `layout_check`, the validation in `accumulate::shader`).

use crate::accumulate::shader::{source, CULL, SPLAT};
use crate::accumulate::{exponentiate, indirect_splat, pyramid, resolve, shadow_splat, tiled};

/// `(name, full WGSL source)` of every module.
pub(crate) fn all() -> Vec<(&'static str, String)> {
    let accumulate: [(&str, Vec<&str>); 11] = [
        ("shadow_splat", vec![SPLAT, shadow_splat::SHADER]),
        ("indirect_splat", vec![SPLAT, indirect_splat::SHADER]),
        ("exponentiate", vec![exponentiate::EXPONENTIATE_SHADER]),
        ("coarse_shade", vec![exponentiate::COARSE_SHADE_SHADER]),
        ("resolve", resolve::parts(&[resolve::OUTPUTS, resolve::SHADER])),
        ("reshade", resolve::parts(&[resolve::OUTPUTS, CULL, resolve::RESHADE_SHADER])),
        ("resolve_weights", resolve::parts(&[resolve::WEIGHTS_SHADER])),
        ("tiled", vec![CULL, tiled::SHADER]),
        ("refine", vec![pyramid::LEVELS, pyramid::REFINE_SHADER]),
        ("tiled_level", vec![CULL, tiled::SHADER, pyramid::LEVELS, pyramid::TILED_LEVEL_SHADER]),
        (
            "resolve_level",
            resolve::parts(&[
                resolve::OUTPUTS,
                resolve::SHADER,
                pyramid::LEVELS,
                pyramid::RESOLVE_LEVEL_SHADER,
            ]),
        ),
    ];
    let mut out: Vec<(&str, String)> =
        accumulate.into_iter().map(|(name, parts)| (name, source(&parts))).collect();
    out.extend([
        ("receivers", include_str!("receivers/receivers.wgsl").to_owned()),
        ("reduce", include_str!("receivers/reduce.wgsl").to_owned()),
        ("levels_map", pyramid::LEVELS_MAP_SHADER.to_owned()),
        ("skinning", include_str!("skinning/skinning.wgsl").to_owned()),
        ("vertex_baseline", crate::vertex_baseline::shader_source()),
    ]);
    out
}

/// The module called `name` of [`all`], parsed.
///
/// # Panics
/// If there is none or it does not parse.
pub(crate) fn module(name: &str) -> naga::Module {
    let (_, source) =
        all().into_iter().find(|(n, _)| *n == name).unwrap_or_else(|| panic!("no module {name}"));
    naga::front::wgsl::parse_str(&source).unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&source)))
}
