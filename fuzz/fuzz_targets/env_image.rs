//! Fuzz target: `FuzzTarget::EnvImage` (corpus in `fuzz/corpus/env_image/`, replayed by
//! `crates/scene/tests/fuzz_corpus.rs`). Errors are fine; panics (caught or not) and hangs are bugs.

#![no_main]

use libfuzzer_sys::fuzz_target;
use proxygi_scene::fuzzing::FuzzTarget;

fuzz_target!(|data: &[u8]| {
    FuzzTarget::EnvImage.fuzz(data);
});
