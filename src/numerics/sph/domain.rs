//! The periodic cube with Lees-Edwards boundaries, the SPH kernel and the neighbour list.
//!
//! Flow along x2, gradient along x1 (`u2 = G (x1 - C/2)`, foamfit's `L21 = G`): the images
//! across the faces normal to x1 are shifted along x2 by `G C t` (mod C) and move with the
//! velocity jump `G C` along x2. Displacements between particles are minimum images under
//! this rule, so no ghost particles are stored.

use rayon::prelude::*;

/// The cubic B-spline kernel in 3D (support 2h), as PySPH's `CubicSpline`.
#[derive(Debug, Clone, Copy)]
pub struct CubicSpline {
    h: f64,
    sigma: f64,
}

impl CubicSpline {
    pub fn new(h: f64) -> CubicSpline {
        CubicSpline {
            h,
            sigma: 1.0 / (std::f64::consts::PI * h * h * h),
        }
    }

    pub fn support(&self) -> f64 {
        2.0 * self.h
    }

    /// `W(r)`.
    pub fn w(&self, r: f64) -> f64 {
        let q = r / self.h;
        if q <= 1.0 {
            self.sigma * (1.0 - 1.5 * q * q * (1.0 - 0.5 * q))
        } else if q <= 2.0 {
            let t = 2.0 - q;
            0.25 * self.sigma * t * t * t
        } else {
            0.0
        }
    }

    /// `(dW/dr) / r`, so that `grad_i W_ij = f x_ij`; 0 at r = 0.
    pub fn grad_factor(&self, r: f64) -> f64 {
        if r <= 1e-12 * self.h {
            return 0.0;
        }
        let q = r / self.h;
        let dwdq = if q <= 1.0 {
            -3.0 * q * (1.0 - 0.75 * q)
        } else if q <= 2.0 {
            let t = 2.0 - q;
            -0.75 * t * t
        } else {
            0.0
        };
        self.sigma * dwdq / (self.h * r)
    }
}

/// The Lees-Edwards box: edge `length`, shear rate `shear_rate`.
#[derive(Debug, Clone, Copy)]
pub struct LeesEdwardsBox {
    pub length: f64,
    pub shear_rate: f64,
}

/// A minimum-image displacement `x_i - x_j` and the velocity to add to `v_j` (along x2)
/// for the image it refers to.
#[derive(Debug, Clone, Copy)]
pub struct Image {
    pub d: [f64; 3],
    pub jump: f64,
}

impl LeesEdwardsBox {
    /// Shift of the upper image row along x2 at time `t`, in [0, C).
    pub fn offset(&self, t: f64) -> f64 {
        (self.shear_rate * self.length * t).rem_euclid(self.length)
    }

    /// The velocity jump across the x1 faces.
    pub fn jump(&self) -> f64 {
        self.shear_rate * self.length
    }

    /// `x_i - x_j` to the nearest image of j, and j's image velocity correction.
    #[inline]
    pub fn image(&self, xi: &[f64; 3], xj: &[f64; 3], offset: f64) -> Image {
        let l = self.length;
        let half = 0.5 * l;
        let mut d = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
        let mut jump = 0.0;
        if d[0] > half {
            // j's image at x1 + C: shifted by +offset along x2, moving faster by G C
            d[0] -= l;
            d[1] -= offset;
            jump = self.jump();
        } else if d[0] < -half {
            d[0] += l;
            d[1] += offset;
            jump = -self.jump();
        }
        for k in 1..3 {
            while d[k] > half {
                d[k] -= l;
            }
            while d[k] < -half {
                d[k] += l;
            }
        }
        Image { d, jump }
    }

    /// Puts a particle back into the box; across x1 its x2 position and velocity (and
    /// transport velocity) change as its image's. Returns the momentum change per unit
    /// mass along x2 (the shear's work on the box enters here).
    pub fn wrap(
        &self,
        x: &mut [f64; 3],
        v: &mut [f64; 3],
        vhat: &mut [f64; 3],
        offset: f64,
    ) -> f64 {
        let l = self.length;
        let mut dv = 0.0;
        if x[0] >= l {
            x[0] -= l;
            x[1] -= offset;
            dv = -self.jump();
        } else if x[0] < 0.0 {
            x[0] += l;
            x[1] += offset;
            dv = self.jump();
        }
        v[1] += dv;
        vhat[1] += dv;
        for k in 1..3 {
            x[k] = x[k].rem_euclid(l);
            if x[k] >= l {
                x[k] = 0.0; // rem_euclid of a tiny negative number can round to l
            }
        }
        dv
    }
}

/// Neighbours of every particle within `radius` (a Verlet list with a skin), built with a
/// cell list that takes the Lees-Edwards shift into account.
#[derive(Debug, Clone, Default)]
pub struct NeighbourList {
    /// CSR: the neighbours of i are `index[start[i]..start[i + 1]]` (i itself excluded).
    pub start: Vec<usize>,
    pub index: Vec<u32>,
    /// The particle each entry of `index` belongs to.
    pub owner: Vec<u32>,
    /// The list radius (support + skin) and the time it was built at.
    pub radius: f64,
    built_time: f64,
}

impl NeighbourList {
    /// Builds the list for positions `x` at time `t`.
    pub fn build(bx: &LeesEdwardsBox, x: &[[f64; 3]], t: f64, radius: f64) -> NeighbourList {
        let l = bx.length;
        let nc = ((l / radius).floor() as usize).max(1);
        let cell = l / nc as f64;
        let cell_of = |p: &[f64; 3]| -> [usize; 3] {
            let mut c = [0; 3];
            for k in 0..3 {
                c[k] = ((p[k] / cell) as usize).min(nc - 1);
            }
            c
        };
        let flat = |c: [usize; 3]| (c[0] * nc + c[1]) * nc + c[2];
        // counting sort of the particles into cells
        let mut count = vec![0usize; nc * nc * nc + 1];
        let cells: Vec<usize> = x.iter().map(|p| flat(cell_of(p))).collect();
        for &c in &cells {
            count[c + 1] += 1;
        }
        for c in 0..nc * nc * nc {
            count[c + 1] += count[c];
        }
        let mut fill = count.clone();
        let mut sorted = vec![0u32; x.len()];
        for (i, &c) in cells.iter().enumerate() {
            sorted[fill[c]] = i as u32;
            fill[c] += 1;
        }
        let offset = bx.offset(t);
        let r2 = radius * radius;
        let n = nc as i64;
        // cells to visit: the 27 around the particle; across the x1 faces the image row's
        // cells around the particle's position shifted back by the offset (a cell is at
        // least the list radius, so three cells along x2 cover it)
        let per_particle: Vec<Vec<u32>> = (0..x.len())
            .into_par_iter()
            .map(|i| {
                let p = &x[i];
                let c = cell_of(p);
                let mut out = Vec::with_capacity(48);
                let mut visited: Vec<usize> = Vec::with_capacity(36);
                for dxc in -1i64..=1 {
                    let cx = c[0] as i64 + dxc;
                    let across = cx < 0 || cx >= n;
                    // for an image row, look up the cells of p shifted back by the offset
                    let cy = if across {
                        let s = if cx >= n { offset } else { -offset };
                        let y = (p[1] - s).rem_euclid(l);
                        ((y / cell) as i64).min(n - 1)
                    } else {
                        c[1] as i64
                    };
                    let (ylo, yhi) = (cy - 1, cy + 1);
                    for cy in ylo..=yhi {
                        for cz in c[2] as i64 - 1..=c[2] as i64 + 1 {
                            let w = |v: i64| v.rem_euclid(n) as usize;
                            let f = flat([w(cx), w(cy), w(cz)]);
                            if visited.contains(&f) {
                                continue;
                            }
                            visited.push(f);
                            for &j in &sorted[count[f]..count[f + 1]] {
                                if j as usize == i {
                                    continue;
                                }
                                let d = bx.image(p, &x[j as usize], offset).d;
                                if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < r2 {
                                    out.push(j);
                                }
                            }
                        }
                    }
                }
                out.sort_unstable();
                out
            })
            .collect();
        let mut start = Vec::with_capacity(x.len() + 1);
        start.push(0);
        let total = per_particle.iter().map(Vec::len).sum();
        let mut index = Vec::with_capacity(total);
        let mut owner = Vec::with_capacity(total);
        for (i, list) in per_particle.into_iter().enumerate() {
            index.extend_from_slice(&list);
            owner.resize(index.len(), i as u32);
            start.push(index.len());
        }
        NeighbourList {
            start,
            index,
            owner,
            radius,
            built_time: t,
        }
    }

    /// Whether the list still holds every pair within `support`, given the largest
    /// displacement of any particle apart from the mean shear flow since the build
    /// (`max_drift`): the relative motion of a pair within the list radius is at most the
    /// two drifts plus the shear across that radius.
    pub fn valid(&self, shear_rate: f64, max_drift: f64, t: f64, support: f64) -> bool {
        let skin = self.radius - support;
        2.0 * max_drift + shear_rate * self.radius * (t - self.built_time).abs() < skin
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_is_normalised_and_its_gradient_matches_w() {
        let k = CubicSpline::new(1.0);
        // int W dV = 1 (radial quadrature)
        let n = 20_000;
        let dr = 2.0 / n as f64;
        let integral: f64 = (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * dr;
                4.0 * std::f64::consts::PI * r * r * k.w(r) * dr
            })
            .sum();
        assert!((integral - 1.0).abs() < 1e-6, "{integral}");
        for &r in &[0.3, 0.9, 1.2, 1.8] {
            let fd = (k.w(r + 1e-6) - k.w(r - 1e-6)) / 2e-6;
            assert!((fd - k.grad_factor(r) * r).abs() < 1e-6);
        }
    }

    #[test]
    fn images_across_the_x1_faces_are_shifted_and_move_with_the_jump() {
        let bx = LeesEdwardsBox {
            length: 1.0,
            shear_rate: 2.0,
        };
        let t = 0.1; // offset 0.2
        let off = bx.offset(t);
        // i near x1 = 1, j near x1 = 0: j's image is at x1 + 1, x2 + 0.2
        let im = bx.image(&[0.95, 0.5, 0.5], &[0.05, 0.3, 0.5], off);
        assert!(
            (im.d[0] + 0.1).abs() < 1e-12 && im.d[1].abs() < 1e-12,
            "{:?}",
            im.d
        );
        assert_eq!(im.jump, 2.0);
        // and from j's side the opposite
        let back = bx.image(&[0.05, 0.3, 0.5], &[0.95, 0.5, 0.5], off);
        assert!((back.d[0] - 0.1).abs() < 1e-12 && back.d[1].abs() < 1e-12);
        assert_eq!(back.jump, -2.0);
        // a particle wrapped across x1 = 1 lands where its image was
        let (mut x, mut v, mut vh) = ([1.01, 0.5, 0.5], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]);
        let dv = bx.wrap(&mut x, &mut v, &mut vh, off);
        assert!((x[0] - 0.01).abs() < 1e-12 && (x[1] - 0.3).abs() < 1e-12);
        assert_eq!((dv, v[1], vh[1]), (-2.0, -1.0, -1.0));
    }

    #[test]
    fn neighbour_list_equals_brute_force_under_shear() {
        use rand::{Rng, SeedableRng};
        let bx = LeesEdwardsBox {
            length: 1.0,
            shear_rate: 1.0,
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let x: Vec<[f64; 3]> = (0..600)
            .map(|_| [rng.gen(), rng.gen(), rng.gen()])
            .collect();
        for &t in &[0.0, 0.37, 0.81] {
            let list = NeighbourList::build(&bx, &x, t, 0.23);
            let off = bx.offset(t);
            for i in 0..x.len() {
                let mut brute: Vec<u32> = (0..x.len())
                    .filter(|&j| {
                        let d = bx.image(&x[i], &x[j], off).d;
                        j != i && d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < 0.23 * 0.23
                    })
                    .map(|j| j as u32)
                    .collect();
                brute.sort_unstable();
                assert_eq!(
                    &list.index[list.start[i]..list.start[i + 1]],
                    &brute[..],
                    "t {t} i {i}"
                );
            }
        }
    }
}
