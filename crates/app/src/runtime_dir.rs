//! A private `XDG_RUNTIME_DIR` for runs whose environment has none (a cron job, `ssh host
//! proxygi ...`, a container): without it the window-system client libraries that wgpu's
//! Vulkan loader probes print `XDG_RUNTIME_DIR is invalid or not set in the environment.`
//! on every command. `scripts/env.sh` does the same for the scripts.

use std::path::{Path, PathBuf};

/// A runtime directory this process created (mode 700), removed again on drop.
#[derive(Debug)]
pub struct RuntimeDir {
    path: PathBuf,
}

impl RuntimeDir {
    /// When `XDG_RUNTIME_DIR` is unset or empty, creates a private directory under the
    /// system's temporary folder and points the variable at it. Call it first in `main`,
    /// before any thread starts.
    ///
    /// `None` when the variable was set already, or when no directory could be created
    /// (then the loader's line is the only consequence, so nothing more is reported).
    #[must_use]
    pub fn ensure() -> Option<Self> {
        if std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|v| !v.is_empty()) {
            return None;
        }
        let dir = Self::create_in(&std::env::temp_dir()).ok()?;
        std::env::set_var("XDG_RUNTIME_DIR", &dir.path);
        Some(dir)
    }

    /// Creates `proxygi-runtime-<pid>[-n]` in `parent`, readable by this user only. Never
    /// reuses an existing directory (another user could own it).
    ///
    /// # Errors
    /// The file system's error when `parent` refuses new directories.
    pub fn create_in(parent: &Path) -> std::io::Result<Self> {
        let pid = std::process::id();
        let mut last = None;
        for attempt in 0..16 {
            let name = match attempt {
                0 => format!("proxygi-runtime-{pid}"),
                n => format!("proxygi-runtime-{pid}-{n}"),
            };
            let path = parent.join(name);
            match private_dir(&path) {
                Ok(()) => return Ok(Self { path }),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = Some(e),
                Err(e) => return Err(e),
            }
        }
        Err(last.unwrap_or_else(|| std::io::Error::other("no free runtime directory name")))
    }

    /// The directory.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for RuntimeDir {
    fn drop(&mut self) {
        // Best effort: a client library may have left a socket or lock file inside.
        let _ = std::fs::remove_dir_all(&self.path);
    }
}

#[cfg(unix)]
fn private_dir(path: &Path) -> std::io::Result<()> {
    use std::os::unix::fs::DirBuilderExt as _;
    std::fs::DirBuilder::new().mode(0o700).create(path)
}

#[cfg(not(unix))]
fn private_dir(path: &Path) -> std::io::Result<()> {
    std::fs::create_dir(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directories_are_private_unique_and_removed() {
        let parent = std::env::temp_dir().join(format!("proxygi-runtime-test-{}", std::process::id()));
        std::fs::create_dir_all(&parent).expect("scratch folder");
        let first = RuntimeDir::create_in(&parent).expect("first");
        let second = RuntimeDir::create_in(&parent).expect("second");
        assert_ne!(first.path(), second.path(), "an existing directory is never reused");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt as _;
            let mode = std::fs::metadata(first.path()).expect("metadata").permissions().mode();
            assert_eq!(mode & 0o777, 0o700);
        }
        let path = first.path().to_owned();
        std::fs::write(path.join("socket.lock"), b"").expect("a file inside");
        drop(first);
        assert!(!path.exists(), "removed with its contents");
        drop(second);
        std::fs::remove_dir(&parent).expect("the scratch folder is empty again");
    }
}
