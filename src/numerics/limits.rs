//! Sane ranges of user inputs, and the checks that keep an absurd value from turning into
//! an allocation failure, a hang or a `NaN` deep inside the numerics.
//!
//! Every bound here is far outside what the paper's cases use (aspect ratio 22.16, C_I a
//! few 1e-3, |b_i| < 0.05, shear rates up to some 1e4 1/s in injection moulding, 50 or
//! 75 cm^3/s) and far inside where `f64` arithmetic breaks down: a value outside is a
//! typo or a unit mistake, and the message says so with the range.

/// Largest geometric aspect ratio `l/d` accepted (long fibers are a few hundred; Zhang's
/// eq. 17 and the shape factor stay well-conditioned up to here).
pub const MAX_ASPECT_RATIO: f64 = 1e4;
/// Largest interaction coefficient C_I accepted (published values are 1e-4 .. 0.1).
pub const MAX_CI: f64 = 1.0;
/// Largest `|b_i|` of the ARD coefficients (Phelps & Tucker's are below 0.05).
pub const MAX_ABS_B: f64 = 10.0;
/// Largest `|L_ij|` (shear rate) in 1/s: injection moulding reaches about 1e5 1/s.
pub const MAX_RATE: f64 = 1e7;
/// Largest number of output times of one solve (7 numbers each: 56 MB of states).
pub const MAX_OUTPUT_TIMES: f64 = 1e6;
/// Range of the plate's inlet volume flow in cm^3/s (the paper's are 50 and 75).
pub const SPEED_RANGE_CM3_S: (f64, f64) = (1e-3, 1e5);
/// Largest number of sample points along the flow path of one `sets` line.
pub const MAX_FLOW_PATH_SAMPLES: f64 = 1e5;
/// Longest value quoted in an error message, in characters.
pub const MAX_QUOTED: usize = 80;

/// `x` formatted for a message, e.g. `1e300`.
fn show(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e6 || x.abs() < 1e-4) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Checks `lo <= x <= hi` (and finite); the error names `what`, the value and the range.
pub fn in_range(what: &str, x: f64, lo: f64, hi: f64, unit: &str) -> Result<(), String> {
    if x.is_finite() && x >= lo && x <= hi {
        return Ok(());
    }
    let unit = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    Err(format!(
        "{what} = {}{unit} is outside the sane range [{}, {}]{unit}",
        show(x),
        show(lo),
        show(hi)
    ))
}

/// The geometric aspect ratio.
pub fn aspect_ratio(what: &str, r: f64) -> Result<(), String> {
    in_range(what, r, 1.0, MAX_ASPECT_RATIO, "")
        .map_err(|m| format!("{m} (the geometric fiber aspect ratio l/d)"))
}

/// An interaction coefficient C_I.
pub fn ci(what: &str, c: f64) -> Result<(), String> {
    in_range(what, c, 0.0, MAX_CI, "").map_err(|m| format!("{m} (the interaction coefficient C_I)"))
}

/// The five ARD coefficients.
pub fn ard_b(what: &str, b: &[f64; 5]) -> Result<(), String> {
    for (i, &v) in b.iter().enumerate() {
        in_range(&format!("{what} b{}", i + 1), v, -MAX_ABS_B, MAX_ABS_B, "")?;
    }
    Ok(())
}

/// A shear rate or velocity-gradient component in 1/s.
pub fn rate(what: &str, g: f64) -> Result<(), String> {
    in_range(what, g, -MAX_RATE, MAX_RATE, "1/s")
}

/// The number of output times of `t_end` at `interval`, refused above
/// [`MAX_OUTPUT_TIMES`] before anything is allocated.
pub fn output_times(t_end: f64, interval: f64, what: &str) -> Result<usize, String> {
    let n = t_end / interval;
    if !(n.is_finite() && n <= MAX_OUTPUT_TIMES) {
        return Err(format!(
            "{what}: t_end {} s / output interval {} s = {} output times, more than the {} allowed \
             (choose an interval of at least {} s)",
            show(t_end),
            show(interval),
            show(n),
            show(MAX_OUTPUT_TIMES),
            show(t_end / MAX_OUTPUT_TIMES)
        ));
    }
    Ok(n.ceil() as usize + 1)
}

/// The plate's inlet volume flow.
pub fn speed_cm3_s(what: &str, q: f64) -> Result<(), String> {
    in_range(what, q, SPEED_RANGE_CM3_S.0, SPEED_RANGE_CM3_S.1, "cm^3/s")
}

/// `s` cut to [`MAX_QUOTED`] characters (`...` and the full length appended), so that a
/// 50 MB value does not end up in an error message.
pub fn quote(s: &str) -> String {
    let n = s.chars().count();
    if n <= MAX_QUOTED {
        return s.to_string();
    }
    let head: String = s.chars().take(MAX_QUOTED).collect();
    format!("{head}... ({n} characters)")
}

/// `msg` with every run of more than [`MAX_QUOTED`] non-blank characters (a value echoed
/// from a file) cut by [`quote`]; a safety net for messages built from user input.
pub fn cut_long_words(msg: &str) -> String {
    if msg.len() <= 4 * MAX_QUOTED {
        return msg.to_string();
    }
    let mut out = String::with_capacity(msg.len().min(4096));
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String| {
        if word.chars().count() > 2 * MAX_QUOTED {
            out.push_str(&quote(word));
        } else {
            out.push_str(word);
        }
        word.clear();
    };
    for c in msg.chars() {
        if c.is_whitespace() {
            flush(&mut word, &mut out);
            out.push(c);
        } else {
            word.push(c);
        }
    }
    flush(&mut word, &mut out);
    out
}

/// Checks that `a = [A11, A12, A13, A22, A23, A33]` is an orientation tensor: finite,
/// trace 1 within `trace_tol`, smallest eigenvalue at least `-psd_tol` (the checks the
/// micro data and the CT files get).
pub fn orientation(a: &[f64; 6], trace_tol: f64, psd_tol: f64) -> Result<(), String> {
    if let Some(k) = a.iter().position(|x| !x.is_finite()) {
        return Err(format!(
            "{} = {} is not finite",
            crate::numerics::tensor::COMPONENT_NAMES[k],
            a[k]
        ));
    }
    let t = crate::numerics::tensor::SymTensor(*a);
    let tr = t.trace();
    if (tr - 1.0).abs() > trace_tol {
        return Err(format!(
            "trace A11 + A22 + A33 = {tr} is not 1 (within {trace_tol:e})"
        ));
    }
    let lmin = t.min_eigenvalue();
    if lmin < -psd_tol {
        return Err(format!(
            "smallest eigenvalue {lmin:.4e} < -{psd_tol:e} (not positive semi-definite)"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_name_value_and_range() {
        let e = aspect_ratio("--aspect-ratio", 1e308).unwrap_err();
        assert!(e.contains("1e308") && e.contains("[1, 10000]"), "{e}");
        assert!(ci("--ci", f64::NAN).is_err());
        assert!(ci("--ci", 0.0038).is_ok());
        assert!(ard_b("--b", &[1e-3, 0.0, 0.01, 0.0, 1e300])
            .unwrap_err()
            .contains("b5"));
        assert!(rate("--shear-rate", -1e300).unwrap_err().contains("1/s"));
        assert_eq!(output_times(300.0, 0.3, "x").unwrap(), 1001);
        assert!(output_times(1e6, 1e-9, "x").unwrap_err().contains("1e15"));
        assert!(speed_cm3_s("--speed", 0.0).is_err());
        assert!(speed_cm3_s("--speed", 50.0).is_ok());
    }

    #[test]
    fn quote_cuts() {
        let long = "x".repeat(10_000);
        let q = quote(&long);
        assert!(q.len() < 120 && q.contains("10000 characters"), "{q}");
        assert_eq!(quote("short"), "short");
        let msg = format!(
            "x.csv:2: column 1: '{}' is not a number",
            "9".repeat(50_000_000)
        );
        let cut = cut_long_words(&msg);
        assert!(cut.len() < 300 && cut.ends_with("is not a number"), "{cut}");
    }

    #[test]
    fn orientation_checks() {
        assert!(orientation(&[1.0, 0.0, 0.0, 0.0, 0.0, 0.0], 1e-3, 1e-3).is_ok());
        assert!(
            orientation(&[f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0], 1e-3, 1e-3)
                .unwrap_err()
                .contains("A11")
        );
        assert!(orientation(&[5.0, 0.0, 0.0, 0.0, 0.0, 0.0], 1e-3, 1e-3)
            .unwrap_err()
            .contains("trace"));
        assert!(orientation(&[-0.5, 0.0, 0.0, 1.0, 0.0, 0.5], 1e-3, 1e-3)
            .unwrap_err()
            .contains("eigenvalue"));
    }
}
