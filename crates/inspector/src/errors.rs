//! The error banner: every failure the user caused (a bad scene file, an unreadable
//! environment, a failed export) is shown with the file and the problem, and can be
//! dismissed; none of them ends the program.

use std::path::PathBuf;

/// One reported problem.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// What was being done ("Opening scene", "Saving screenshot").
    pub action: String,
    /// The file involved, if any.
    pub path: Option<PathBuf>,
    /// The error, with its sources.
    pub message: String,
}

/// The list of problems not yet dismissed, newest last.
#[derive(Debug, Default)]
pub struct ErrorLog {
    problems: Vec<Problem>,
}

/// Formats an error and its chain of sources on one line.
#[must_use]
pub fn chain(error: &(dyn std::error::Error + 'static)) -> String {
    let mut message = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        let text = cause.to_string();
        // thiserror messages often already include their source's text.
        if !message.contains(&text) {
            message.push_str(": ");
            message.push_str(&text);
        }
        source = cause.source();
    }
    message
}

impl ErrorLog {
    /// Records a problem.
    pub fn report(
        &mut self,
        action: impl Into<String>,
        path: Option<PathBuf>,
        error: &(dyn std::error::Error + 'static),
    ) {
        self.problems.push(Problem { action: action.into(), path, message: chain(error) });
    }

    /// Records a problem given as text.
    pub fn report_message(
        &mut self,
        action: impl Into<String>,
        path: Option<PathBuf>,
        message: impl Into<String>,
    ) {
        self.problems.push(Problem { action: action.into(), path, message: message.into() });
    }

    /// The problems not yet dismissed.
    #[must_use]
    pub fn problems(&self) -> &[Problem] {
        &self.problems
    }

    /// Draws one banner line per problem with a "Dismiss" button; nothing when empty.
    pub fn banner_ui(&mut self, ui: &mut egui::Ui) {
        let mut dismissed = None;
        for (index, problem) in self.problems.iter().enumerate() {
            egui::Frame::new().fill(ui.visuals().error_fg_color.gamma_multiply(0.25)).inner_margin(4.0).show(
                ui,
                |ui| {
                    ui.horizontal_wrapped(|ui| {
                        if ui.button("Dismiss").clicked() {
                            dismissed = Some(index);
                        }
                        ui.colored_label(ui.visuals().error_fg_color, format!("{} failed", problem.action));
                        if let Some(path) = &problem.path {
                            ui.monospace(path.display().to_string());
                        }
                        ui.label(&problem.message);
                    });
                },
            );
        }
        if let Some(index) = dismissed {
            self.problems.remove(index);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    #[error("outer")]
    struct Outer(#[source] std::io::Error);

    #[test]
    fn chains_sources_once() {
        let e = Outer(std::io::Error::other("disk full"));
        assert_eq!(chain(&e), "outer: disk full");
        let mut log = ErrorLog::default();
        log.report("Saving", Some("x.png".into()), &e);
        assert_eq!(log.problems()[0].message, "outer: disk full");
    }
}
