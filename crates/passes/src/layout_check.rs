//! The Rust/WGSL interface checked by naga reflection, without a GPU: every GPU struct's
//! field offsets and size against its WGSL struct, and every bind-group layout entry (group,
//! binding, resource type, stage) against the WGSL globals of the pipelines that bind it.

use std::collections::BTreeSet;
use std::mem::{offset_of, size_of};

use crate::bindings::LayoutSpec;

/// A Rust struct's field offsets in declaration order and its size.
struct RustLayout {
    offsets: Vec<usize>,
    size: usize,
}

macro_rules! rust_layout {
    ($ty:ty { $($field:ident),* $(,)? }) => {
        RustLayout { offsets: vec![$(offset_of!($ty, $field)),*], size: size_of::<$ty>() }
    };
}

/// The struct `name` of `module`: its members' offsets and its span.
fn wgsl_struct(module: &naga::Module, name: &str) -> (Vec<(u32, naga::Handle<naga::Type>)>, u32) {
    let ty = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no WGSL struct {name}"))
        .1;
    match &ty.inner {
        naga::TypeInner::Struct { members, span } => {
            (members.iter().map(|m| (m.offset, m.ty)).collect(), *span)
        }
        other => panic!("{name} is not a struct: {other:?}"),
    }
}

/// `rust` against the WGSL struct `name` of the module `module`: the same offsets in order and
/// the same size, or the same offsets followed by one runtime-sized array starting where the
/// Rust struct ends (a header written from Rust, as the fallback list's).
fn assert_struct(module: &str, name: &str, rust: &RustLayout) {
    let m = crate::wgsl_sources::module(module);
    let (members, span) = wgsl_struct(&m, name);
    let offsets: Vec<usize> = members.iter().map(|&(offset, _)| offset as usize).collect();
    let runtime_tail = members.last().is_some_and(|&(_, ty)| {
        matches!(m.types[ty].inner, naga::TypeInner::Array { size: naga::ArraySize::Dynamic, .. })
    });
    if runtime_tail && offsets.len() == rust.offsets.len() + 1 {
        assert_eq!(offsets[..rust.offsets.len()], rust.offsets[..], "{module}: {name}'s header offsets");
        assert_eq!(offsets[rust.offsets.len()], rust.size, "{module}: {name}'s array follows its header");
    } else {
        assert_eq!(offsets, rust.offsets, "{module}: {name}'s member offsets");
        assert_eq!(span as usize, rust.size, "{module}: {name}'s size");
    }
}

#[test]
fn gpu_structs_match_their_wgsl() {
    use crate::accumulate::gpu_data::{
        GpuCoarseSample, GpuFarCluster, GpuLighting, GpuParams, GpuProxy, GpuProxyIrradiance,
    };
    use crate::composite::GpuComposite;
    use crate::receivers::materials::GpuMaterial;
    use crate::receivers::GpuCamera;
    use crate::skinning::{GpuSkinParams, GpuSkinVertex};
    use crate::vertex_baseline::GpuVertexShade;
    use proxygi_tables::gpu::{GpuLut, GpuTableLayout};

    let params = rust_layout!(GpuParams {
        clip_from_world,
        eta_shadow,
        eta_indirect,
        exp_squarings,
        proxy_count,
        shadows,
        rules,
        normalization,
        upsample,
        sample_offset,
        scale,
        depth_epsilon,
        fallback_threshold,
        far_cluster_count,
        _pad0,
        _pad1,
        _pad2,
    });
    assert_struct("shadow_splat", "Params", &params);
    let lighting = rust_layout!(GpuLighting {
        sh,
        irradiance,
        transfer,
        sun_direction,
        sun_irradiance,
        sun_shape,
        ground_radiance,
        ground_normal,
        sky
    });
    assert_struct("shadow_splat", "Lighting", &lighting);
    assert_struct("shadow_splat", "Proxy", &rust_layout!(GpuProxy { center_radius, albedo }));
    assert_struct("shadow_splat", "ProxyIrradiance", &rust_layout!(GpuProxyIrradiance { irradiance }));
    assert_struct("shadow_splat", "FarCluster", &rust_layout!(GpuFarCluster { center, reach, levels }));
    assert_struct("resolve", "CoarseSample", &rust_layout!(GpuCoarseSample { words }));
    assert_struct("shadow_splat", "LutDesc", &rust_layout!(GpuLut { offset, len, x_min, x_max }));
    let tables = rust_layout!(GpuTableLayout { log_visibility, visibility, ol, exact_m });
    assert_struct("shadow_splat", "ShadingTables", &tables);
    let composite = rust_layout!(GpuComposite { world_from_clip, eye, exposure_env, size, sh });
    assert_struct("resolve", "Composite", &composite);
    // The fallback list's header, written from `LIST_HEADER` every frame, as the resolve
    // appends to it and as the reshade reads it.
    let header = RustLayout {
        offsets: (0..4).map(|i| i * size_of::<u32>()).collect(),
        size: size_of_val(&crate::accumulate::resolve::LIST_HEADER),
    };
    assert_struct("resolve", "FallbackList", &header);
    assert_struct("refine", "TileList", &header);
    assert_struct("refine", "TileListOut", &header);
    let level = rust_layout!(crate::accumulate::pyramid::GpuLevel {
        scale,
        index,
        sample_offset,
        tiles_x,
        size,
        tolerance,
        tile_count
    });
    assert_struct("refine", "Level", &level);
    assert_struct("reshade", "FallbackPixels", &header);
    assert_struct("receivers", "Camera", &rust_layout!(GpuCamera { clip_from_world, eye, view_dir }));
    assert_struct("receivers", "Material", &rust_layout!(GpuMaterial { albedo, object }));
    // The reduction's uniform: the scale, the first `u32` of the 16 bytes
    // `ReceiverPass::place` writes.
    assert_struct("reduce", "Reduce", &RustLayout { offsets: vec![0], size: size_of::<u32>() });
    let vertex = rust_layout!(GpuSkinVertex { position, palette, normal, _pad, joints, weights });
    assert_struct("skinning", "SkinVertex", &vertex);
    let skin = rust_layout!(GpuSkinParams { vertex_count, matrix_count, palette_count, _pad });
    assert_struct("skinning", "Params", &skin);
    assert_struct("vertex_baseline", "VertexShade", &rust_layout!(GpuVertexShade { direct, indirect }));
}

/// One pipeline: its module, the entry points it runs, and its bind-group layouts by group.
struct Pipeline {
    module: &'static str,
    entry_points: &'static [&'static str],
    groups: Vec<LayoutSpec>,
}

/// Every pipeline of the crate with the layouts it is built with.
fn pipelines() -> Vec<Pipeline> {
    use crate::accumulate::{exponentiate, pyramid, resolve, splat, tiled};
    let globals = crate::shading_inputs::layout;
    let pipeline = |module, entry_points, groups| Pipeline { module, entry_points, groups };
    let mut out = vec![
        pipeline("shadow_splat", &["vs", "fs"][..], vec![globals(), splat::receivers_layout()]),
        pipeline("indirect_splat", &["vs", "fs"], vec![globals(), splat::receivers_layout()]),
        pipeline(
            "exponentiate",
            &["fullscreen_vs", "fs"],
            vec![globals(), exponentiate::exponentiate_layout()],
        ),
        pipeline("coarse_shade", &["coarse_shade"], vec![globals(), exponentiate::coarse_shade_layout()]),
        pipeline(
            "resolve",
            &["resolve"],
            vec![globals(), resolve::inputs_layout("resolve", false), resolve::outputs_layout()],
        ),
        pipeline(
            "reshade",
            &["reshade"],
            vec![globals(), resolve::reshade_inputs_layout(), resolve::outputs_layout()],
        ),
        pipeline(
            "resolve_weights",
            &["resolve_weights"],
            vec![globals(), resolve::inputs_layout("resolve", false), resolve::weights_layout()],
        ),
        pipeline(
            "receivers",
            &["vs", "fs_display", "fs_coarse"],
            vec![crate::receivers::camera_layout(), crate::receivers::material_layout()],
        ),
        pipeline("reduce", &["reduce_receivers"], vec![crate::receivers::reduce_layout()]),
        pipeline("skinning", &["skin"], vec![crate::skinning::layout()]),
        pipeline(
            "vertex_baseline",
            &["shade_vertices"],
            vec![globals(), crate::vertex_baseline::mesh_layout()],
        ),
        pipeline("vertex_baseline", &["raster_vs", "raster_fs"], vec![globals()]),
    ];
    out.extend([
        pipeline("refine", &["refine_all", "refine_listed"], vec![globals(), pyramid::refine_layout()]),
        pipeline("tiled_level", &["tiled_level"], vec![globals(), tiled::level_layout()]),
        pipeline(
            "resolve_level",
            &["resolve_level"],
            vec![globals(), resolve::level_inputs_layout(), resolve::outputs_layout()],
        ),
        pipeline("levels_map", &["levels_map"], vec![pyramid::map_layout()]),
    ]);
    for group in tiled::Intermediates::ALL {
        let entry_point = match group {
            tiled::Intermediates::None => &["tiled"][..],
            tiled::Intermediates::LogSh => &["tiled_log_sh"],
            tiled::Intermediates::Occlusion => &["tiled_occlusion"],
            tiled::Intermediates::Shading => &["tiled_shading"],
            tiled::Intermediates::Extras => &["tiled_extras"],
        };
        out.push(pipeline("tiled", entry_point, vec![globals(), tiled::layout(group)]));
    }
    out
}

fn storage_format(format: wgpu::TextureFormat) -> naga::StorageFormat {
    match format {
        wgpu::TextureFormat::Rgba32Float => naga::StorageFormat::Rgba32Float,
        wgpu::TextureFormat::R32Float => naga::StorageFormat::R32Float,
        wgpu::TextureFormat::Rg32Float => naga::StorageFormat::Rg32Float,
        wgpu::TextureFormat::Rgba8Unorm => naga::StorageFormat::Rgba8Unorm,
        other => panic!("no storage format for {other:?} in this test"),
    }
}

fn dimension(dim: wgpu::TextureViewDimension) -> (naga::ImageDimension, bool) {
    match dim {
        wgpu::TextureViewDimension::D2 => (naga::ImageDimension::D2, false),
        wgpu::TextureViewDimension::D2Array => (naga::ImageDimension::D2, true),
        wgpu::TextureViewDimension::Cube => (naga::ImageDimension::Cube, false),
        wgpu::TextureViewDimension::CubeArray => (naga::ImageDimension::Cube, true),
        other => panic!("no dimension for {other:?} in this test"),
    }
}

/// Whether the layout entry `ty` is the WGSL global `var`.
fn binding_matches(module: &naga::Module, var: &naga::GlobalVariable, ty: &wgpu::BindingType) -> bool {
    let inner = &module.types[var.ty].inner;
    match ty {
        wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, .. } => {
            var.space == naga::AddressSpace::Uniform
        }
        wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only }, .. } => {
            matches!(var.space, naga::AddressSpace::Storage { access }
                if access.contains(naga::StorageAccess::STORE) != *read_only)
        }
        wgpu::BindingType::Texture { sample_type, view_dimension, multisampled } => {
            let (dim, arrayed) = dimension(*view_dimension);
            let kind = match sample_type {
                wgpu::TextureSampleType::Float { .. } => naga::ScalarKind::Float,
                wgpu::TextureSampleType::Sint => naga::ScalarKind::Sint,
                wgpu::TextureSampleType::Uint => naga::ScalarKind::Uint,
                wgpu::TextureSampleType::Depth => return false,
            };
            *inner
                == naga::TypeInner::Image {
                    dim,
                    arrayed,
                    class: naga::ImageClass::Sampled { kind, multi: *multisampled },
                }
        }
        wgpu::BindingType::StorageTexture { access, format, view_dimension } => {
            let (dim, arrayed) = dimension(*view_dimension);
            let access = match access {
                wgpu::StorageTextureAccess::WriteOnly => naga::StorageAccess::STORE,
                wgpu::StorageTextureAccess::ReadOnly => naga::StorageAccess::LOAD,
                _ => naga::StorageAccess::LOAD | naga::StorageAccess::STORE,
            };
            *inner
                == naga::TypeInner::Image {
                    dim,
                    arrayed,
                    class: naga::ImageClass::Storage { format: storage_format(*format), access },
                }
        }
        wgpu::BindingType::Sampler(kind) => {
            *inner == naga::TypeInner::Sampler { comparison: *kind == wgpu::SamplerBindingType::Comparison }
        }
        _ => false,
    }
}

fn stage(stage: naga::ShaderStage) -> wgpu::ShaderStages {
    match stage {
        naga::ShaderStage::Vertex => wgpu::ShaderStages::VERTEX,
        naga::ShaderStage::Fragment => wgpu::ShaderStages::FRAGMENT,
        _ => wgpu::ShaderStages::COMPUTE,
    }
}

/// Every global an entry point uses has a layout entry of its type, visible to its stage;
/// every layout entry that a module declares has the global's type; and every layout entry
/// is declared by some module that binds it.
#[test]
fn bind_group_layouts_match_the_wgsl_globals() {
    let mut declared: BTreeSet<(&str, u32)> = BTreeSet::new();
    let mut entries: BTreeSet<(&str, u32)> = BTreeSet::new();
    for pipeline in pipelines() {
        let module = crate::wgsl_sources::module(pipeline.module);
        let info = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}: {e:?}", pipeline.module));
        let name = pipeline.module;
        for (handle, var) in module.global_variables.iter() {
            let Some(binding) = &var.binding else { continue };
            let entry = pipeline
                .groups
                .get(binding.group as usize)
                .and_then(|layout| layout.entries.iter().find(|e| e.binding == binding.binding));
            if let Some(entry) = entry {
                let label = pipeline.groups[binding.group as usize].label;
                declared.insert((label, entry.binding));
                assert!(
                    binding_matches(&module, var, &entry.ty),
                    "{name}: {:?} (group {}, binding {}) is not {:?}",
                    var.name,
                    binding.group,
                    binding.binding,
                    entry.ty
                );
            }
            for &entry_point in pipeline.entry_points {
                let index = module
                    .entry_points
                    .iter()
                    .position(|e| e.name == entry_point)
                    .unwrap_or_else(|| panic!("{name}: no entry point {entry_point}"));
                if info.get_entry_point(index)[handle].is_empty() {
                    continue;
                }
                let entry = entry.unwrap_or_else(|| {
                    panic!(
                        "{name}: {entry_point} uses {:?} (group {}, binding {}), which its layout lacks",
                        var.name, binding.group, binding.binding
                    )
                });
                let visible = stage(module.entry_points[index].stage);
                assert!(
                    entry.visibility.contains(visible),
                    "{name}: {:?} is used by {entry_point} but not visible to {visible:?}",
                    var.name
                );
            }
        }
        for layout in &pipeline.groups {
            entries.extend(layout.entries.iter().map(|e| (layout.label, e.binding)));
        }
    }
    let undeclared: Vec<_> = entries.difference(&declared).collect();
    assert!(undeclared.is_empty(), "layout entries no WGSL declares: {undeclared:?}");
}

/// The WGSL's copies of core's constants have core's values.
#[test]
fn wgsl_constants_match_core() {
    let module = crate::wgsl_sources::module("tiled");
    let value = |name: &str| {
        let (_, constant) = module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no WGSL constant {name}"));
        match module.global_expressions[constant.init] {
            naga::Expression::Literal(naga::Literal::F32(v)) => v,
            ref other => panic!("{name} is not an f32 literal: {other:?}"),
        }
    };
    assert_eq!(value("BELOW_PLANE_TOLERANCE"), proxygi_core::rules::BELOW_PLANE_TOLERANCE);
    assert_eq!(value("MAX_GROUND_SHADOW"), proxygi_core::ground::MAX_GROUND_SHADOW);
}
