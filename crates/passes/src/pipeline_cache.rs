//! The passes' pipelines, built on first use per key: one [`PipelineCache`] per pipeline
//! (render or compute), keyed by the [`Specialization`] it is built with (and, for the tiled
//! pass, which intermediate images it writes).

use std::collections::HashMap;
use std::hash::Hash;

use crate::overrides::Specialization;

/// Up to one pipeline per key, built by the caller's closure the first time a key is asked for.
#[derive(Debug)]
pub(crate) struct PipelineCache<P, K = Specialization> {
    pipelines: HashMap<K, P>,
}

impl<P, K> Default for PipelineCache<P, K> {
    fn default() -> Self {
        Self { pipelines: HashMap::new() }
    }
}

impl<P, K: Copy + Eq + Hash> PipelineCache<P, K> {
    /// The pipeline of `key`, built with `build(key)` if it does not exist yet.
    pub fn get(&mut self, key: K, build: impl FnOnce(K) -> P) -> &P {
        self.pipelines.entry(key).or_insert_with(|| build(key))
    }
}
