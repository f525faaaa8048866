//! The timings panel: per-pass GPU times (timestamp queries at pass boundaries, from the
//! renderer), the frame time, and a plot of the last seconds.

use std::collections::VecDeque;

use egui_plot::{Legend, Line, Plot, PlotPoints};

/// Seconds of history the plot shows.
pub const HISTORY_SECONDS: f64 = 10.0;

/// One frame's sample.
#[derive(Clone, Debug, PartialEq)]
pub struct TimingSample {
    /// App time of the frame, seconds.
    pub time: f64,
    /// Wall-clock time since the previous frame, milliseconds.
    pub frame_ms: f64,
    /// Sum of the GPU pass times, milliseconds (`None` without timestamp queries).
    pub gpu_ms: Option<f64>,
}

/// The last [`HISTORY_SECONDS`] of samples and the latest per-pass breakdown.
#[derive(Debug, Default)]
pub struct TimingHistory {
    samples: VecDeque<TimingSample>,
    passes: Vec<(String, f64)>,
}

impl TimingHistory {
    /// Records a frame at `time` that took `frame_ms`; `passes` are the renderer's latest
    /// per-pass GPU times (empty when none have arrived yet), and replace the breakdown.
    pub fn push(&mut self, time: f64, frame_ms: f64, passes: &[(String, f64)]) {
        let gpu_ms = (!passes.is_empty()).then(|| passes.iter().map(|(_, ms)| ms).sum());
        if !passes.is_empty() {
            self.passes = passes.to_vec();
        }
        self.samples.push_back(TimingSample { time, frame_ms, gpu_ms });
        while self.samples.front().is_some_and(|s| s.time < time - HISTORY_SECONDS) {
            self.samples.pop_front();
        }
    }

    /// The samples, oldest first.
    pub fn samples(&self) -> impl Iterator<Item = &TimingSample> {
        self.samples.iter()
    }

    /// The latest per-pass GPU times.
    #[must_use]
    pub fn passes(&self) -> &[(String, f64)] {
        &self.passes
    }

    /// Mean frame time over the history, milliseconds.
    #[must_use]
    pub fn mean_frame_ms(&self) -> Option<f64> {
        (!self.samples.is_empty())
            .then(|| self.samples.iter().map(|s| s.frame_ms).sum::<f64>() / self.samples.len() as f64)
    }

    /// The mean frame time less the latest GPU total: what the pass table does not hold.
    #[must_use]
    pub fn untimed_ms(&self) -> Option<f64> {
        let frame = self.mean_frame_ms()?;
        (!self.passes.is_empty())
            .then(|| (frame - self.passes.iter().map(|(_, ms)| ms).sum::<f64>()).max(0.0))
    }

    /// The panel: adapter, frame time, pass table, plot.
    pub fn ui(&self, ui: &mut egui::Ui, adapter: &str) {
        ui.label(format!("Adapter: {adapter}"));
        match self.mean_frame_ms() {
            Some(ms) => ui.label(format!("Frame: {ms:.2} ms ({:.1} fps)", 1000.0 / ms.max(1e-6))),
            None => ui.label("Frame: -"),
        };
        if self.passes.is_empty() {
            ui.weak("No GPU pass times yet (needs TIMESTAMP_QUERY).");
        } else {
            egui::Grid::new("timings_passes").striped(true).show(ui, |ui| {
                for (name, ms) in &self.passes {
                    ui.label(name);
                    ui.label(format!("{ms:.3} ms"));
                    ui.end_row();
                }
                let gpu_total: f64 = self.passes.iter().map(|(_, ms)| ms).sum();
                ui.strong("GPU total");
                ui.strong(format!("{gpu_total:.3} ms"));
                ui.end_row();
                // What the timestamps do not hold: the UI, the present, the CPU, and work a
                // device runs outside the pass it was encoded in (lavapipe runs compute
                // passes late).
                if let Some(other) = self.untimed_ms() {
                    ui.label("other (UI, present, untimed)").on_hover_text(
                        "The frame time less the GPU total: the UI pass, the present, CPU work, and \
                         GPU work a device runs outside its pass's timestamps.",
                    );
                    ui.label(format!("{other:.3} ms"));
                    ui.end_row();
                }
            });
        }
        let now = self.samples.back().map_or(0.0, |s| s.time);
        let frame: PlotPoints<'_> = self.samples.iter().map(|s| [s.time - now, s.frame_ms]).collect();
        let gpu: PlotPoints<'_> =
            self.samples.iter().filter_map(|s| s.gpu_ms.map(|g| [s.time - now, g])).collect();
        Plot::new("timings_plot")
            .height(120.0)
            .legend(Legend::default())
            .include_y(0.0)
            .allow_drag(false)
            .allow_zoom(false)
            .allow_scroll(false)
            .show(ui, |plot| {
                plot.line(Line::new("frame ms", frame));
                plot.line(Line::new("GPU ms", gpu));
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_only_the_last_seconds_and_sums_passes() {
        let mut history = TimingHistory::default();
        let passes = vec![("a".to_owned(), 1.5), ("b".to_owned(), 2.0)];
        for k in 0..300 {
            history.push(f64::from(k) * 0.125, 16.0, if k % 2 == 0 { &passes } else { &[] });
        }
        // Steps of 1/8 s are exact in binary, so the window's ends are exact too.
        let first = history.samples().next().expect("samples").time;
        assert_eq!(first, 299.0 * 0.125 - HISTORY_SECONDS, "oldest kept sample");
        assert_eq!(history.samples().count(), 81, "10 s at 8 Hz, both ends included");
        assert_eq!(history.samples().last().and_then(|s| s.gpu_ms), None, "odd frames have no GPU times");
        assert_eq!(history.samples().nth(1).and_then(|s| s.gpu_ms), Some(3.5));
        assert_eq!(history.passes(), passes.as_slice());
        assert_eq!(history.mean_frame_ms(), Some(16.0));
        assert_eq!(history.untimed_ms(), Some(12.5));
    }
}
