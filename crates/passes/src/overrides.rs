//! The WGSL pipeline-overridable constants, named once, and [`Specialization`], the key every
//! pass builds its pipelines with ([`crate::pipeline_cache::PipelineCache`]).
//!
//! Choices fixed per frame are overrides rather than uniforms: specialization lets the driver
//! drop the other choices' code, and a uniform `switch` still costs every branch on SIMD
//! software rasterizers such as lavapipe (the exact operator's code doubled the cost of an
//! averaged-operator splat there). A naga test checks that every `override` of the crate's
//! WGSL is named here and every name here is an `override` of some module.

use proxygi_core::bounce::Bounce;
use proxygi_core::lit_cosine::TransferModel;
use proxygi_core::{IndirectOperator, ShadeParams};

use crate::composite::Background;
use crate::settings::Fallback;

/// The indirect operator (`common.wgsl`); every pipeline that calls `indirect_term` sets it.
pub(crate) const INDIRECT_OPERATOR: &str = "INDIRECT_OPERATOR";
/// What the proxies re-radiate (`proxy_terms.wgsl`).
pub(crate) const BOUNCE: &str = "BOUNCE";
/// The direct term's lighting transfer (`common.wgsl`, read by `shade.wgsl`).
pub(crate) const TRANSFER: &str = "TRANSFER";
/// What unmatched display pixels get (`resolve/inputs.wgsl`).
pub(crate) const FALLBACK: &str = "FALLBACK";
/// What pixels without a receiver show (`composite.wgsl`).
pub(crate) const BACKGROUND: &str = "BACKGROUND";
/// Whether a frame writes its intermediate images (`resolve/outputs.wgsl`,
/// `exponentiate/coarse_shade.wgsl`).
pub(crate) const CAPTURE: &str = "CAPTURE";

/// Every override name.
#[cfg(test)]
pub(crate) const ALL: [&str; 6] = [INDIRECT_OPERATOR, BOUNCE, TRANSFER, FALLBACK, BACKGROUND, CAPTURE];

/// The value of [`INDIRECT_OPERATOR`] for `op`.
fn indirect_operator(op: IndirectOperator) -> u32 {
    match op {
        IndirectOperator::Off => 0,
        IndirectOperator::Point => 1,
        IndirectOperator::Averaged => 2,
        IndirectOperator::Exact => 3,
    }
}

/// The value of [`BOUNCE`] for `bounce`.
fn bounce(bounce: Bounce) -> u32 {
    match bounce {
        Bounce::Unshadowed => 0,
        Bounce::Shadowed => 1,
    }
}

/// The value of [`TRANSFER`] for `transfer`.
fn transfer(transfer: TransferModel) -> u32 {
    match transfer {
        TransferModel::Product => 0,
        TransferModel::Exact => 1,
    }
}

/// The override values a pipeline is built with; `None` leaves the WGSL default (the
/// pipelines whose entry points do not read that override).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub(crate) struct Specialization {
    pub indirect_operator: Option<IndirectOperator>,
    pub bounce: Option<Bounce>,
    pub transfer: Option<TransferModel>,
    pub fallback: Option<Fallback>,
    pub background: Option<Background>,
    pub capture: Option<bool>,
}

impl Specialization {
    /// The shading choices of `params`: the indirect operator, the bounce model and the
    /// direct term's transfer (what `shade_point`'s passes differ in).
    pub fn shading(params: &ShadeParams) -> Self {
        Self {
            indirect_operator: Some(params.indirect),
            bounce: Some(params.bounce),
            transfer: Some(params.transfer),
            ..Self::default()
        }
    }

    /// `self` writing the intermediate images or not.
    pub fn captured(self, capture: bool) -> Self {
        Self { capture: Some(capture), ..self }
    }

    /// The pipeline constants (`PipelineCompilationOptions::constants`) of the values set.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        [
            (INDIRECT_OPERATOR, self.indirect_operator.map(indirect_operator)),
            (BOUNCE, self.bounce.map(bounce)),
            (TRANSFER, self.transfer.map(transfer)),
            (FALLBACK, self.fallback.map(|f| f as u32)),
            (BACKGROUND, self.background.map(|b| b as u32)),
            (CAPTURE, self.capture.map(u32::from)),
        ]
        .into_iter()
        .filter_map(|(name, value)| value.map(|v| (name, f64::from(v))))
        .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every `override` declared in the crate's WGSL (and `proxygi-tables`' and
    /// `proxygi-core`'s that the passes include) is named in [`ALL`], and every name in [`ALL`]
    /// is declared somewhere.
    #[test]
    fn every_wgsl_override_has_its_rust_name_and_back() {
        let mut declared = std::collections::BTreeSet::new();
        for (path, source) in crate::wgsl_sources::all() {
            let module = naga::front::wgsl::parse_str(&source)
                .unwrap_or_else(|e| panic!("{path}: {}", e.emit_to_string(&source)));
            for (_, o) in module.overrides.iter() {
                let name = o.name.clone().unwrap_or_else(|| panic!("{path}: an unnamed override"));
                assert!(ALL.contains(&name.as_str()), "{path}: override {name} has no name in overrides.rs");
                declared.insert(name);
            }
        }
        for name in ALL {
            assert!(declared.contains(name), "{name} is declared by no WGSL module");
        }
    }

    #[test]
    fn constants_name_only_the_values_set() {
        let key = Specialization { fallback: Some(Fallback::InterpolateShaded), ..Specialization::default() };
        assert_eq!(key.constants(), vec![(FALLBACK, 1.0)]);
        let shading = Specialization::shading(&ShadeParams::default()).captured(true);
        let names: Vec<&str> = shading.constants().iter().map(|c| c.0).collect();
        assert_eq!(names, [INDIRECT_OPERATOR, BOUNCE, TRANSFER, CAPTURE]);
    }
}
