//! The orientation tensor of the box: `A = <p p>` over the fibers, with `p` the normalised
//! sum of a fiber's segment vectors (the mean segment direction).
//!
//! PySPH's example post-processing averages the segment vectors over particle windows
//! `[(n-1) i, (n-1)(i+1) - 1)` of the concatenated fiber particles instead of
//! `[n i, n (i+1) - 1)` (n particles per fiber): most windows are one fiber's, some
//! straddle two fibers, and the last fibers are never counted. [`pysph_estimator`]
//! computes that estimator from the same run, so that the difference it makes in a
//! comparison with the bundled data can be measured.

use super::domain::LeesEdwardsBox;
use super::state::State;

/// The segment vectors `x_{m+1} - x_m` of every fiber particle (0 for a fiber's last
/// particle and at broken links), minimum images across the box.
pub fn segment_vectors(st: &State, bx: &LeesEdwardsBox) -> Vec<[f64; 3]> {
    let offset = bx.offset(st.time);
    let lf = st.fiber_particles;
    (0..st.n_fibers * lf)
        .map(|f| {
            if f % lf + 1 < lf && !st.broken[f] {
                let i = st.n_fluid + f;
                bx.image(&st.x[i + 1], &st.x[i], offset).d
            } else {
                [0.0; 3]
            }
        })
        .collect()
}

fn outer_mean(dirs: impl Iterator<Item = [f64; 3]>) -> [[f64; 3]; 3] {
    let mut a = [[0.0; 3]; 3];
    let mut n = 0usize;
    for p in dirs {
        let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        // a window without segments counts as along x1, as PySPH's estimator does
        let p = if l > 0.0 {
            p.map(|c| c / l)
        } else {
            [1.0, 0.0, 0.0]
        };
        for i in 0..3 {
            for j in 0..3 {
                a[i][j] += p[i] * p[j];
            }
        }
        n += 1;
    }
    if n > 0 {
        for row in &mut a {
            for v in row.iter_mut() {
                *v /= n as f64;
            }
        }
    }
    a
}

/// `A = <p p>` with p the normalised sum of each fiber's segments.
pub fn orientation_tensor(st: &State, bx: &LeesEdwardsBox) -> [[f64; 3]; 3] {
    let seg = segment_vectors(st, bx);
    let lf = st.fiber_particles;
    outer_mean((0..st.n_fibers).map(|k| {
        let mut p = [0.0; 3];
        for s in &seg[k * lf..(k + 1) * lf] {
            for c in 0..3 {
                p[c] += s[c];
            }
        }
        p
    }))
}

/// PySPH's example estimator (see the module docs).
pub fn pysph_estimator(st: &State, bx: &LeesEdwardsBox) -> [[f64; 3]; 3] {
    let seg = segment_vectors(st, bx);
    let w = st.fiber_particles - 1;
    outer_mean((0..st.n_fibers).map(|i| {
        let mut p = [0.0; 3];
        let end = ((i + 1) * w).saturating_sub(1).min(seg.len());
        for s in &seg[(i * w).min(end)..end] {
            for c in 0..3 {
                p[c] += s[c];
            }
        }
        p
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::sph::setup::Preset;

    #[test]
    fn aligned_start_is_a11_one_and_pysph_windows_miss_the_last_segment() {
        let mut s = Preset::Meyer2020.setup();
        let st = State::initial(&s, 1).unwrap();
        let bx = LeesEdwardsBox {
            length: s.derived().box_length,
            shear_rate: 1.0,
        };
        let a = orientation_tensor(&st, &bx);
        assert!((a[0][0] - 1.0).abs() < 1e-14 && a[1][1].abs() < 1e-14);
        s.volume_fraction = 0.0015; // one fiber
        let mut one = State::initial(&s, 2).unwrap();
        assert_eq!(one.n_fibers, 1);
        // bend its last segment: the per-fiber estimator sees it, PySPH's window (the
        // first three of the four segments) does not
        let i = one.n_fluid + 4;
        one.x[i][1] += 0.3e-4;
        let a = orientation_tensor(&one, &bx);
        let b = pysph_estimator(&one, &bx);
        let tr: f64 = (0..3).map(|k| a[k][k]).sum();
        assert!((tr - 1.0).abs() < 1e-14);
        assert!(
            a[0][1] > 0.0 && (a[0][1] - b[0][1]).abs() > 1e-6,
            "{a:?} {b:?}"
        );
        assert_eq!(b[1][1], 0.0); // the last segment is outside PySPH's window
    }
}
