//! The machine a measurement ran on. Timings on a CPU rasterizer (lavapipe) depend on the
//! host's CPU as much as on the work: `bench` and the inspector's `--frame-report` record it
//! beside their numbers, so that numbers from two hosts are not compared as if from one.

use serde::Serialize;

/// The host's CPU model and the threads it offers.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Host {
    /// The CPU's model name (`/proc/cpuinfo` on Linux, else `unknown`).
    pub cpu: String,
    /// The threads this process may run (`std::thread::available_parallelism`).
    pub threads: usize,
}

impl Host {
    /// This machine.
    #[must_use]
    pub fn current() -> Self {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|info| cpu_model(&info))
            .unwrap_or_else(|| "unknown".to_owned());
        let threads = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
        Self { cpu, threads }
    }
}

impl std::fmt::Display for Host {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}, {} threads", self.cpu, self.threads)
    }
}

/// The first `model name` of a `/proc/cpuinfo` text.
fn cpu_model(info: &str) -> Option<String> {
    info.lines().find_map(|line| {
        let (key, value) = line.split_once(':')?;
        (key.trim() == "model name").then(|| value.trim().to_owned()).filter(|v| !v.is_empty())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_model_name() {
        let info = "processor\t: 0\nvendor_id\t: AuthenticAMD\nmodel name\t: AMD EPYC 7B12\nflags\t\t: fpu\n\nprocessor\t: 1\nmodel name\t: AMD EPYC 7B12\n";
        assert_eq!(cpu_model(info).as_deref(), Some("AMD EPYC 7B12"));
        assert_eq!(cpu_model("processor\t: 0\n"), None);
        assert_eq!(cpu_model("model name\t:   \n"), None);
        let host = Host::current();
        assert!(host.threads >= 1 && !host.cpu.is_empty(), "{host}");
    }
}
