//! The bad records a replay reports, and their kinds.

use crate::summary::fmt_time;

/// What kind of bad record a diagnostic is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
pub enum DiagnosticKind {
    /// Not valid JSON of the expected message.
    BadMessage,
    /// The channel's schema or encoding is not the format's.
    WrongSchema,
    /// A value out of range (NaN/inf, non-positive length, wrong count).
    BadValue,
    /// Earlier than a record read before it.
    OutOfOrder,
    /// A second sample at the same log time.
    Duplicate,
    /// Samples the sequence numbers say are missing.
    Missing,
    /// A topic the replay does not use.
    UnknownTopic,
    /// The estimator gave no estimate.
    Estimator,
    /// An undecodable chunk or record.
    Damaged,
    /// The model given in place of the log's describes another skin.
    ModelMismatch,
    /// A record the log reader left out, or damage it met (a chain's
    /// replay reads its log whole, [`crate::read_log`]; the line says
    /// which record and why).
    Unread,
}

impl DiagnosticKind {
    /// The reason's key in the summary.
    pub fn key(self) -> &'static str {
        match self {
            DiagnosticKind::BadMessage => "bad message",
            DiagnosticKind::WrongSchema => "wrong schema",
            DiagnosticKind::BadValue => "bad value",
            DiagnosticKind::OutOfOrder => "out of order",
            DiagnosticKind::Duplicate => "duplicate",
            DiagnosticKind::Missing => "missing",
            DiagnosticKind::UnknownTopic => "unknown topic",
            DiagnosticKind::Estimator => "not converged",
            DiagnosticKind::Damaged => "damaged",
            DiagnosticKind::ModelMismatch => "model mismatch",
            DiagnosticKind::Unread => "left out by the reader",
        }
    }
}

/// A bad record, reported with its topic and log time.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Diagnostic {
    /// Topic ("" when unknown, e.g. a damaged chunk).
    pub topic: String,
    /// Log time (ns), when known.
    pub log_time: Option<u64>,
    /// The kind.
    pub kind: DiagnosticKind,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let t = self
            .log_time
            .map(|t| format!(" at {} s", fmt_time(t)))
            .unwrap_or_default();
        let topic = if self.topic.is_empty() {
            "(file)"
        } else {
            &self.topic
        };
        write!(f, "{topic}{t}: {}: {}", self.kind.key(), self.message)
    }
}
