//! A panic that the loaders catch prints nothing on its way: the process's panic hook is
//! skipped inside `limits::catch_panics`, and called as before outside it. One test in its
//! own binary, because it installs a process-wide hook.

use std::panic;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use proxygi_scene::limits::catch_panics;
use proxygi_scene::SceneError;

static HOOK_CALLS: AtomicUsize = AtomicUsize::new(0);

#[test]
fn a_caught_decoder_panic_skips_the_panic_hook_and_becomes_one_line() {
    // Stands in for the default hook (which prints the message and a backtrace hint).
    panic::set_hook(Box::new(|_| {
        HOOK_CALLS.fetch_add(1, Ordering::SeqCst);
    }));

    let err = catch_panics(Path::new("crash.glb"), || -> Result<(), SceneError> {
        let empty: Vec<u32> = Vec::new();
        let index = empty.len();
        Err(SceneError::Panic { path: "unused".into(), message: empty[index].to_string() })
    })
    .unwrap_err();
    assert_eq!(HOOK_CALLS.load(Ordering::SeqCst), 0, "the hook ran for a caught panic");
    let text = err.to_string();
    assert!(matches!(err, SceneError::Panic { .. }), "{text}");
    assert!(text.starts_with("crash.glb: decoder panicked: index out of bounds"), "{text}");
    assert!(text.contains("quiet_panics.rs:") && !text.contains('\n'), "{text}");

    // Outside the quiet region the previous hook still runs.
    let outside = panic::catch_unwind(|| panic!("an ordinary panic"));
    assert!(outside.is_err());
    assert_eq!(HOOK_CALLS.load(Ordering::SeqCst), 1, "the previous hook was not kept");
    let _ = panic::take_hook();
}
