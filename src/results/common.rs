//! What the readers of simulated results share ([`crate::results::compare`] reads
//! OpenFOAM cases, [`crate::results::vtk`] VTK files, both for `compare` and `profile`):
//! which time to read ([`TimeSel`]) and how far a cell read may be from an orientation
//! tensor ([`SIM_TRACE_TOL`], [`SIM_PSD_TOL`]).

/// Which time directory to read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeSel {
    /// The latest time that holds the field.
    Latest,
    /// The time directory whose value is this (relative tolerance 1e-9).
    At(f64),
}

impl std::str::FromStr for TimeSel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let t = s.trim();
        if t.eq_ignore_ascii_case("latest") {
            return Ok(TimeSel::Latest);
        }
        let x = t
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("time '{s}': expected 'latest' or a number"))?;
        if x < 0.0 {
            return Err(format!(
                "time {x}: times of a run are >= 0 (a time directory name or 'latest')"
            ));
        }
        Ok(TimeSel::At(x))
    }
}

/// Allowed `|tr A - 1|` of a simulated cell (OpenFOAM writes 6 significant digits).
pub const SIM_TRACE_TOL: f64 = 1e-3;
/// Allowed negative eigenvalue of a simulated cell.
pub const SIM_PSD_TOL: f64 = 1e-3;
