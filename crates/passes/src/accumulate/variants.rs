//! Pipelines specialized per shading variant through WGSL pipeline-overridable constants
//! (`common.wgsl`): the indirect operator (`INDIRECT_OPERATOR`), the bounce model (`BOUNCE`)
//! and the direct term's lighting transfer (`TRANSFER`), built on first use. Specialization lets the driver drop the other variants'
//! code: a uniform `switch` still costs every branch on SIMD software rasterizers such as
//! lavapipe (the exact operator's code doubled the cost of an averaged-operator splat there).

use proxygi_core::bounce::Bounce;
use proxygi_core::lit_cosine::TransferModel;
use proxygi_core::{IndirectOperator, ShadeParams};

use super::gpu_data::{
    bounce_constant, indirect_operator_constant, transfer_constant, BOUNCE, INDIRECT_OPERATOR, TRANSFER,
};

/// The choices a shading pipeline is specialized for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct ShaderVariant {
    pub operator: IndirectOperator,
    pub bounce: Bounce,
    pub transfer: TransferModel,
}

impl ShaderVariant {
    /// The variant `params` shade with.
    pub fn of(params: &ShadeParams) -> Self {
        Self { operator: params.indirect, bounce: params.bounce, transfer: params.transfer }
    }

    /// The pipeline constants (`PipelineCompilationOptions::constants`) selecting it.
    pub fn constants(self) -> [(&'static str, f64); 3] {
        [
            (INDIRECT_OPERATOR, indirect_operator_constant(self.operator)),
            (BOUNCE, bounce_constant(self.bounce)),
            (TRANSFER, transfer_constant(self.transfer)),
        ]
    }

    /// A distinct slot per variant, `0..SLOTS`.
    fn slot(self) -> usize {
        let [(_, operator), (_, bounce), (_, transfer)] = self.constants();
        (operator as usize * 2 + bounce as usize) * 2 + transfer as usize
    }
}

/// Slots of [`PerVariant`]: four operators times two bounce models times two transfers.
const SLOTS: usize = 16;

/// Up to one pipeline (render or compute) per [`ShaderVariant`].
#[derive(Debug)]
pub(crate) struct PerVariant<P> {
    pipelines: [Option<P>; SLOTS],
}

impl<P> Default for PerVariant<P> {
    fn default() -> Self {
        Self { pipelines: std::array::from_fn(|_| None) }
    }
}

impl<P> PerVariant<P> {
    /// The pipeline for `variant`, built with `build(constants)` if it does not exist yet.
    pub fn get(&mut self, variant: ShaderVariant, build: impl FnOnce(&[(&str, f64)]) -> P) -> &P {
        let constants = variant.constants();
        self.pipelines[variant.slot()].get_or_insert_with(|| build(&constants))
    }
}
