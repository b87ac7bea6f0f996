//! What can stop a report from being rendered or printed.

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The model holds a number that is not finite where a value is required.
    #[error("report model: {field} is {value} (expected a finite number; use None with a reason for a missing value)")]
    NonFinite { field: String, value: f64 },

    /// The model refers to a variant or site it does not define.
    #[error("report model: {context} names unknown {what} `{id}`")]
    UnknownReference { context: String, what: &'static str, id: String },

    #[error("report template `{template}`: {message}")]
    Template { template: String, message: String },

    #[error("report figure `{figure}`: {message}")]
    Figure { figure: String, message: String },

    #[error("PDF: no Chromium found on PATH (looked for {looked_for}); install chromium or drop \"pdf\" from [report] formats")]
    NoChromium { looked_for: String },

    #[error("PDF: {context}: {source}")]
    Io { context: String, source: std::io::Error },

    #[error("PDF: {browser} failed to print {html} ({status}): {stderr}")]
    PrintFailed { browser: String, html: String, status: String, stderr: String },

    /// The paper's numbers do not fit together.
    #[error("report model: the paper's numbers: {0}")]
    Published(String),
}

impl ReportError {
    /// Never bad input (exit 1): the report is made from checked inputs, so what stops it
    /// is the report code or the machine (a template, a figure, Chromium).
    pub fn is_input_error(&self) -> bool {
        false
    }
}
