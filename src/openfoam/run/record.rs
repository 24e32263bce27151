//! The run record `foamfit-run.toml` that `foamfit run` keeps in a case: whether the
//! solver finished, failed or was interrupted (and at which time), so that `crosscheck`,
//! `compare` and the sanity report can say when they look at a partial run.
//!
//! [`partial`] also recognises a partial run without a record (a case run by hand, or a
//! `foamfit run` killed with SIGKILL): its latest time directory is before `endTime` by
//! more than one write interval.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::openfoam::format::field::{processor_dirs, read_dict, time_dirs};

/// The record's file name, in the case directory.
pub const RUN_RECORD: &str = "foamfit-run.toml";

/// How a run ended (or that it has not).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// The solver is running (or foamfit was killed without a chance to say).
    Running,
    Finished,
    Failed,
    Interrupted,
}

/// What `foamfit run` records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub status: RunStatus,
    pub solver: String,
    pub np: usize,
    /// `endTime` of controlDict.
    pub end_time: f64,
    /// The last `Time = ` the solver reached, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub last_time: Option<f64>,
    /// One line on how it ended ("interrupted at t = 6 s", the error).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
}

impl RunRecord {
    /// Writes the record (atomically) into `case`.
    pub fn write(&self, case: &Path) -> std::io::Result<()> {
        let text = toml::to_string(self).map_err(std::io::Error::other)?;
        crate::fsutil::write_atomic(
            &case.join(RUN_RECORD),
            format!("# How the last `foamfit run` of this case ended.\n{text}").as_bytes(),
        )
    }

    /// The record of `case`, if it has a readable one.
    pub fn read(case: &Path) -> Option<RunRecord> {
        let text = std::fs::read_to_string(case.join(RUN_RECORD)).ok()?;
        toml::from_str(&text).ok()
    }
}

/// `endTime` and the write interval in s (0 when it cannot be told) of `case`.
fn end_and_interval(case: &Path) -> Option<(f64, f64)> {
    let cd = read_dict(&case.join("system").join("controlDict")).ok()?;
    let b = &cd.body;
    let end = b.get_f64("endTime")?;
    let wi = b.get_f64("writeInterval").unwrap_or(0.0);
    let interval = match b.get_word("writeControl") {
        Some("timeStep") => wi * b.get_f64("deltaT").unwrap_or(0.0),
        Some("runTime") | Some("adjustableRunTime") => wi,
        _ => 0.0,
    };
    Some((end, interval.max(0.0)))
}

/// The latest time directory of `case` (serial, else processor0's).
pub fn latest_time(case: &Path) -> Option<f64> {
    let serial = time_dirs(case).ok()?.last().map(|(t, _)| *t);
    let proc = processor_dirs(case)
        .ok()
        .and_then(|p| p.first().cloned())
        .and_then(|p0| time_dirs(&p0).ok())
        .and_then(|d| d.last().map(|(t, _)| *t));
    match (serial, proc) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    }
}

/// Why the results in `case` are a partial run, or `None` when they look complete: the
/// run record says the run did not finish, or the latest time directory is before
/// `endTime` by more than one write interval.
pub fn partial(case: &Path) -> Option<String> {
    if let Some(r) = RunRecord::read(case) {
        match r.status {
            RunStatus::Finished => {}
            RunStatus::Running => {
                return Some(format!(
                    "{} says the run of {} never finished (foamfit was killed?){}",
                    RUN_RECORD,
                    r.solver,
                    r.last_time
                        .map(|t| format!(
                            "; last time reached t = {t} s of endTime {} s",
                            r.end_time
                        ))
                        .unwrap_or_default()
                ))
            }
            RunStatus::Failed | RunStatus::Interrupted => {
                return Some(format!(
                    "{RUN_RECORD}: {}",
                    r.message.unwrap_or_else(|| "the run did not finish".into())
                ))
            }
        }
    }
    let (end, interval) = end_and_interval(case)?;
    let last = latest_time(case)?;
    // Directory names carry 6 significant digits: a relative slack of 1e-5.
    let slack = interval + 1e-5 * end.abs();
    (last < end - slack).then(|| {
        format!(
            "the latest time directory is t = {last} s, endTime is {end} s (an interrupted run?)"
        )
    })
}
