//! Pipelines specialized per indirect operator through the WGSL pipeline-overridable constant
//! `INDIRECT_OPERATOR` (`common.wgsl`), built on first use. Specialization lets the driver
//! drop the other operators' code: a uniform `switch` still costs every branch on SIMD
//! software rasterizers such as lavapipe (the exact operator's code doubled the cost of an
//! averaged-operator splat there).

use proxygi_core::IndirectOperator;

use super::gpu_data::pipeline_constants;

/// Up to one pipeline (render or compute) per [`IndirectOperator`].
#[derive(Debug)]
pub(crate) struct PerOperator<P> {
    pipelines: [Option<P>; 4],
}

impl<P> Default for PerOperator<P> {
    fn default() -> Self {
        Self { pipelines: [None, None, None, None] }
    }
}

impl<P> PerOperator<P> {
    /// The pipeline for `op`, built with `build(constants)` if it does not exist yet.
    pub fn get(&mut self, op: IndirectOperator, build: impl FnOnce(&[(&str, f64)]) -> P) -> &P {
        let constants = pipeline_constants(op);
        // The constant's value is the operator's index, 0..4.
        self.pipelines[constants[0].1 as usize].get_or_insert_with(|| build(&constants))
    }
}
