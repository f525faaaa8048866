//! Pipelines specialized per indirect operator through the WGSL pipeline-overridable constant
//! `INDIRECT_OPERATOR` (`common.wgsl`), built on first use. Specialization lets the driver
//! drop the other operators' code: a uniform `switch` still costs every branch on SIMD
//! software rasterizers such as lavapipe (the exact operator's code doubled the cost of an
//! averaged-operator splat there).

use proxygi_core::IndirectOperator;

use super::gpu_data::indirect_operator_constant;

/// Up to one pipeline per [`IndirectOperator`].
#[derive(Debug, Default)]
pub(crate) struct PerOperator {
    pipelines: [Option<wgpu::RenderPipeline>; 4],
}

impl PerOperator {
    /// The pipeline for `op`, built with `build(constants)` if it does not exist yet.
    pub fn get(
        &mut self,
        op: IndirectOperator,
        build: impl FnOnce(&[(&str, f64)]) -> wgpu::RenderPipeline,
    ) -> &wgpu::RenderPipeline {
        let value = indirect_operator_constant(op);
        self.pipelines[value as usize].get_or_insert_with(|| build(&[("INDIRECT_OPERATOR", value)]))
    }
}
