//! Replays the handcrafted corpus in `fuzz/corpus/<target>/` through the same entry points
//! as the cargo-fuzz targets: every file must come back as an error (they are all broken)
//! naming the input, and none may panic (not even inside a decoder, where the loaders
//! would catch it).

use std::path::Path;

use proxygi_scene::fuzzing::FuzzTarget;
use proxygi_scene::SceneError;

#[test]
fn every_corpus_file_is_rejected_without_panicking() {
    let corpus = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fuzz/corpus"));
    let mut replayed = 0;
    for target in FuzzTarget::ALL {
        let dir = corpus.join(target.name());
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("corpus folder {}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .collect();
        files.sort();
        assert!(files.len() >= 3, "{}: only {} corpus files", dir.display(), files.len());
        for file in files {
            let bytes = std::fs::read(&file).unwrap();
            // A panic here fails the test with the file in the message.
            let result = std::panic::catch_unwind(|| target.run(&bytes));
            let result =
                result.unwrap_or_else(|_| panic!("{} panicked on {}", target.name(), file.display()));
            let err = result
                .err()
                .unwrap_or_else(|| panic!("{} accepted broken {}", target.name(), file.display()));
            // Our own checks should reject these files before any decoder can panic.
            assert!(!matches!(err, SceneError::Panic { .. }), "{}: {err}", file.display());
            let text = err.to_string();
            assert!(text.contains("fuzz"), "{}: error does not name the input: {text}", file.display());
            replayed += 1;
        }
    }
    assert!(replayed >= 40, "{replayed} files replayed");
}
