//! Pipelines specialized per shading variant through WGSL pipeline-overridable constants
//! (`common.wgsl`): the indirect operator (`INDIRECT_OPERATOR`) and the bounce model
//! (`BOUNCE`), built on first use. Specialization lets the driver drop the other variants'
//! code: a uniform `switch` still costs every branch on SIMD software rasterizers such as
//! lavapipe (the exact operator's code doubled the cost of an averaged-operator splat there).

use proxygi_core::bounce::Bounce;
use proxygi_core::{IndirectOperator, ShadeParams};

use super::gpu_data::{bounce_constant, indirect_operator_constant, BOUNCE, INDIRECT_OPERATOR};

/// The choices a shading pipeline is specialized for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct ShaderVariant {
    pub operator: IndirectOperator,
    pub bounce: Bounce,
}

impl ShaderVariant {
    /// The variant `params` shade with.
    pub fn of(params: &ShadeParams) -> Self {
        Self { operator: params.indirect, bounce: params.bounce }
    }

    /// The pipeline constants (`PipelineCompilationOptions::constants`) selecting it.
    pub fn constants(self) -> [(&'static str, f64); 2] {
        [
            (INDIRECT_OPERATOR, indirect_operator_constant(self.operator)),
            (BOUNCE, bounce_constant(self.bounce)),
        ]
    }

    /// A distinct slot per variant, `0..SLOTS`.
    fn slot(self) -> usize {
        let [(_, operator), (_, bounce)] = self.constants();
        operator as usize * 2 + bounce as usize
    }
}

/// Slots of [`PerVariant`]: four operators times two bounce models.
const SLOTS: usize = 8;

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
