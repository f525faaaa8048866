//! Fuzz target: `FuzzTarget::Texture` (corpus in `fuzz/corpus/texture/`, replayed by
//! `crates/scene/tests/fuzz_corpus.rs`). Errors are fine; panics (caught or not) and hangs are bugs.

#![no_main]

use libfuzzer_sys::fuzz_target;
use proxygi_scene::fuzzing::FuzzTarget;

fuzz_target!(|data: &[u8]| {
    FuzzTarget::Texture.fuzz(data);
});
