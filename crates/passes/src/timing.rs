//! Per-pass GPU timings from timestamp queries.
//!
//! Only the WebGPU-compatible form is used: a timestamp at the beginning and at the end of
//! each render or compute pass, through the `timestamp_writes` of the pass descriptor
//! (timestamps *inside* passes are a native-only extension). Passes that share a label are
//! summed, so a technique made of several passes (one per proxy batch, say) reads as one
//! line.
//!
//! Per frame: ask [`PassTimer::render_writes`] / [`PassTimer::compute_writes`] for each
//! pass, call [`PassTimer::resolve`] on the frame's last encoder, submit, then read the
//! times back with [`PassTimer::read_ms`] (blocking, for headless runs and benchmarks) or
//! [`PassTimer::try_read_ms`] (non-blocking, for an interactive inspector: it returns the
//! times of an earlier frame once they have arrived, and skips frames while a read-back is
//! in flight).

use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::Arc;

/// Median of `values` (mean of the middle two for an even count); NaN when empty.
#[must_use]
pub fn median(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// How many passes one frame may time; further passes run untimed.
pub const MAX_TIMED_PASSES: u32 = 64;

const QUERY_BYTES: u64 = std::mem::size_of::<u64>() as u64;

/// Read-back state of the timestamps of one resolved frame.
enum Readback {
    /// The read-back buffer is free.
    Idle,
    /// A frame's timestamps were copied into the read-back buffer (not yet mapped).
    Copied { labels: Vec<&'static str> },
    /// `map_async` was issued; `status` becomes [`MAP_OK`] or [`MAP_FAILED`].
    Mapping { labels: Vec<&'static str>, status: Arc<AtomicU8> },
}

const MAP_PENDING: u8 = 0;
const MAP_OK: u8 = 1;
const MAP_FAILED: u8 = 2;

/// The GPU objects, present only when the device has `TIMESTAMP_QUERY`.
struct Queries {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
}

/// Records begin/end timestamps of labelled passes and turns them into milliseconds.
pub struct PassTimer {
    queries: Option<Queries>,
    /// Nanoseconds per timestamp tick (`Queue::get_timestamp_period`).
    period_ns: f64,
    /// Labels of this frame's timed passes, in the order their queries were handed out.
    labels: Vec<&'static str>,
    /// Passes encoded since the last [`Self::resolve`], timed or not.
    encoded: usize,
    /// Passes the last resolved frame encoded.
    frame_passes: usize,
    readback: Readback,
    latest: Vec<(String, f64)>,
}

impl PassTimer {
    /// A timer for `device`; it times nothing (every `*_writes` returns `None`) when the
    /// device lacks `TIMESTAMP_QUERY`.
    #[must_use]
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Self {
        let queries = device.features().contains(wgpu::Features::TIMESTAMP_QUERY).then(|| {
            let count = 2 * MAX_TIMED_PASSES;
            let bytes = u64::from(count) * QUERY_BYTES;
            Queries {
                set: device.create_query_set(&wgpu::QuerySetDescriptor {
                    label: Some("timing::queries"),
                    ty: wgpu::QueryType::Timestamp,
                    count,
                }),
                resolve: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("timing::resolve"),
                    size: bytes,
                    usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                }),
                readback: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("timing::readback"),
                    size: bytes,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
            }
        });
        Self {
            queries,
            period_ns: f64::from(queue.get_timestamp_period()),
            labels: Vec::new(),
            encoded: 0,
            frame_passes: 0,
            readback: Readback::Idle,
            latest: Vec::new(),
        }
    }

    /// Whether this timer records anything (the device has `TIMESTAMP_QUERY`).
    #[must_use]
    pub fn is_enabled(&self) -> bool {
        self.queries.is_some()
    }

    /// GPU bytes held by the timer's query set and buffers.
    #[must_use]
    pub fn gpu_bytes(&self) -> u64 {
        // The query set holds one u64 per query, as many bytes as the resolve buffer.
        self.queries
            .as_ref()
            .map_or(0, |q| u64::from(q.set.count()) * QUERY_BYTES + q.resolve.size() + q.readback.size())
    }

    /// How many passes the frame last resolved encoded (timed or not, with or without
    /// `TIMESTAMP_QUERY`): a count no device makes noisy.
    #[must_use]
    pub fn frame_passes(&self) -> usize {
        self.frame_passes
    }

    /// Hands out the next begin/end query pair, or `None` when timing is off or full.
    fn next_pair(&mut self, label: &'static str) -> Option<(&wgpu::QuerySet, u32)> {
        self.encoded += 1;
        let queries = self.queries.as_ref()?;
        let index = u32::try_from(self.labels.len()).ok()?;
        if index >= MAX_TIMED_PASSES {
            return None;
        }
        self.labels.push(label);
        Some((&queries.set, 2 * index))
    }

    /// Timestamp writes for a render pass named `label`.
    pub fn render_writes(&mut self, label: &'static str) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        self.next_pair(label).map(|(query_set, first)| wgpu::RenderPassTimestampWrites {
            query_set,
            beginning_of_pass_write_index: Some(first),
            end_of_pass_write_index: Some(first + 1),
        })
    }

    /// Timestamp writes for a compute pass named `label`.
    pub fn compute_writes(&mut self, label: &'static str) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        self.next_pair(label).map(|(query_set, first)| wgpu::ComputePassTimestampWrites {
            query_set,
            beginning_of_pass_write_index: Some(first),
            end_of_pass_write_index: Some(first + 1),
        })
    }

    /// Resolves this frame's timestamps into the read-back buffer and starts a new frame.
    ///
    /// Call once per frame, after the last timed pass was encoded (into the same or a later
    /// submission). When the previous frame's read-back is still in flight, this frame's
    /// times are dropped.
    pub fn resolve(&mut self, encoder: &mut wgpu::CommandEncoder) {
        self.frame_passes = std::mem::take(&mut self.encoded);
        let labels = std::mem::take(&mut self.labels);
        let Some(queries) = self.queries.as_ref() else {
            return;
        };
        if labels.is_empty() || !matches!(self.readback, Readback::Idle) {
            return;
        }
        let count = u32::try_from(labels.len()).unwrap_or(MAX_TIMED_PASSES) * 2;
        encoder.resolve_query_set(&queries.set, 0..count, &queries.resolve, 0);
        encoder.copy_buffer_to_buffer(
            &queries.resolve,
            0,
            &queries.readback,
            0,
            u64::from(count) * QUERY_BYTES,
        );
        self.readback = Readback::Copied { labels };
    }

    /// Blocks until the most recently resolved frame's times are available and returns
    /// them: `(pass label, milliseconds)`, passes with the same label summed, in the order
    /// the labels first appeared. Without a pending frame it returns the latest times read.
    pub fn read_ms(&mut self, device: &wgpu::Device) -> Vec<(String, f64)> {
        self.start_map();
        if let Readback::Mapping { status, .. } = &self.readback {
            while status.load(Ordering::Acquire) == MAP_PENDING {
                if let Err(err) = device.poll(wgpu::PollType::wait_indefinitely()) {
                    log::warn!("timing: poll failed: {err}");
                    break;
                }
            }
        }
        self.finish_map();
        self.latest.clone()
    }

    /// Non-blocking read: returns `Some(times)` when a resolved frame's times have arrived
    /// since the last call, `None` otherwise. Call once per displayed frame.
    pub fn try_read_ms(&mut self, device: &wgpu::Device) -> Option<Vec<(String, f64)>> {
        self.start_map();
        if let Err(err) = device.poll(wgpu::PollType::Poll) {
            log::warn!("timing: poll failed: {err}");
        }
        self.finish_map().then(|| self.latest.clone())
    }

    /// The latest times read (empty before the first read completes).
    #[must_use]
    pub fn latest(&self) -> &[(String, f64)] {
        &self.latest
    }

    fn start_map(&mut self) {
        let Some(queries) = self.queries.as_ref() else {
            return;
        };
        if !matches!(self.readback, Readback::Copied { .. }) {
            return;
        }
        let Readback::Copied { labels } = std::mem::replace(&mut self.readback, Readback::Idle) else {
            return;
        };
        let status = Arc::new(AtomicU8::new(MAP_PENDING));
        let flag = Arc::clone(&status);
        let bytes = labels.len() as u64 * 2 * QUERY_BYTES;
        queries.readback.slice(0..bytes).map_async(wgpu::MapMode::Read, move |result| {
            let value = if result.is_ok() { MAP_OK } else { MAP_FAILED };
            flag.store(value, Ordering::Release);
        });
        self.readback = Readback::Mapping { labels, status };
    }

    /// Reads and unmaps a finished mapping; returns whether new times were stored.
    fn finish_map(&mut self) -> bool {
        let Some(queries) = self.queries.as_ref() else {
            return false;
        };
        let done = match &self.readback {
            Readback::Mapping { status, .. } => status.load(Ordering::Acquire),
            _ => return false,
        };
        if done == MAP_PENDING {
            return false;
        }
        let Readback::Mapping { labels, .. } = std::mem::replace(&mut self.readback, Readback::Idle) else {
            return false;
        };
        if done == MAP_FAILED {
            log::warn!("timing: mapping the timestamp read-back buffer failed");
            return false;
        }
        let bytes = labels.len() as u64 * 2 * QUERY_BYTES;
        let ticks: Vec<u64> = match queries.readback.slice(0..bytes).get_mapped_range() {
            Ok(view) => bytemuck::pod_collect_to_vec(&view),
            Err(err) => {
                log::warn!("timing: reading timestamps failed: {err}");
                queries.readback.unmap();
                return false;
            }
        };
        queries.readback.unmap();
        self.latest = sum_by_label(&labels, &ticks, self.period_ns);
        true
    }
}

/// Milliseconds per label from begin/end tick pairs (`ticks[2i]`, `ticks[2i + 1]` belong to
/// `labels[i]`), summing repeated labels in order of first appearance. A pair whose end
/// precedes its begin (unordered clocks on some hardware) counts as zero.
fn sum_by_label(labels: &[&'static str], ticks: &[u64], period_ns: f64) -> Vec<(String, f64)> {
    let mut out: Vec<(String, f64)> = Vec::new();
    for (label, pair) in labels.iter().zip(ticks.chunks_exact(2)) {
        let ms = pair[1].saturating_sub(pair[0]) as f64 * period_ns * 1e-6;
        match out.iter_mut().find(|(name, _)| name == label) {
            Some((_, total)) => *total += ms,
            None => out.push(((*label).to_owned(), ms)),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::sum_by_label;

    #[test]
    fn repeated_labels_are_summed_in_first_seen_order() {
        let labels = ["a", "b", "a"];
        // 1 ns ticks: a = 1 ms + 3 ms, b = 2 ms; the reversed pair would be negative.
        let ticks = [0, 1_000_000, 5, 2_000_005, 10, 3_000_010];
        let times = sum_by_label(&labels, &ticks, 1.0);
        assert_eq!(times, vec![("a".to_owned(), 4.0), ("b".to_owned(), 2.0)]);
        let reversed = sum_by_label(&["c"], &[10, 5], 1.0);
        assert_eq!(reversed, vec![("c".to_owned(), 0.0)]);
    }
}
