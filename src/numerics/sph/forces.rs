//! One evaluation of the accelerations: the weakly compressible fluid (summation density,
//! linear equation of state, transport-velocity momentum equation with background
//! pressure and artificial stress; Adami, Hu & Adams 2013), the fibers as moving walls
//! in it (Adami et al. 2012: wall velocity and pressure extrapolated from the fluid), and
//! the bead chains' own forces (tension, bending, the viscous friction moment and the
//! Hertzian contact; Meyer et al. 2020 and the paper's Sect. 2.1).
//!
//! Every particle sums over its own neighbours (a gather), so the loops run in parallel
//! without write conflicts and give the same numbers on any number of threads.

use rayon::prelude::*;

use super::domain::{CubicSpline, LeesEdwardsBox, NeighbourList};
use super::setup::Derived;
use super::state::State;

/// The constants of an evaluation.
#[derive(Debug, Clone, Copy)]
pub struct Constants {
    pub kernel: CubicSpline,
    pub bx: LeesEdwardsBox,
    pub mass: f64,
    pub rho0: f64,
    pub p0: f64,
    pub background_pressure: f64,
    pub nu: f64,
    pub mu: f64,
    pub dx: f64,
    pub ea: f64,
    pub ei: f64,
    pub inertia: f64,
    pub diameter: f64,
    pub youngs_modulus: f64,
    pub contact_friction: f64,
    /// Largest overlap the contact force grows with, as a fraction of d (PySPH: 0.5).
    pub overlap_limit: f64,
    /// Poisson's ratio of the fibers in the contact's effective modulus.
    pub poisson: f64,
}

impl Constants {
    pub fn new(d: &Derived, dx: f64, mu: f64, shear_rate: f64, contact_friction: f64) -> Constants {
        Constants {
            kernel: CubicSpline::new(d.h),
            bx: LeesEdwardsBox {
                length: d.box_length,
                shear_rate,
            },
            mass: d.mass,
            rho0: d.rho0,
            p0: d.p0,
            background_pressure: d.background_pressure,
            nu: d.nu,
            mu,
            dx,
            ea: d.ea,
            ei: d.ei,
            inertia: d.inertia,
            diameter: d.fiber_diameter,
            youngs_modulus: d.youngs_modulus,
            contact_friction,
            overlap_limit: 0.5,
            poisson: 0.3,
        }
    }

    /// Regularisation of `1/r^2` in the viscous terms (PySPH's 0.01 h^2).
    fn eps(&self) -> f64 {
        0.01 * self.dx * self.dx
    }

    /// Pairs beyond this distance take part in no contact.
    pub fn contact_radius(&self) -> f64 {
        1.5 * self.diameter
    }
}

/// What an evaluation returns besides the accelerations.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EvalStats {
    /// Largest `|rho / rho0 - 1|` of the fluid.
    pub max_density_variation: f64,
    /// Largest `|l / dx - 1|` of a fiber link.
    pub max_link_strain: f64,
    /// Largest contact overlap as a fraction of the fiber diameter, and how many
    /// particle pairs overlap.
    pub max_overlap: f64,
    pub contacts: usize,
}

/// One neighbour-list entry's geometry at the evaluation's time: the minimum image
/// `x_i - x_j`, its squared length, the kernel and its gradient factor (both 0 beyond
/// the support) and j's image velocity jump along x2.
#[derive(Debug, Clone, Copy, Default)]
pub struct Geom {
    pub d: [f64; 3],
    pub r2: f64,
    pub w: f64,
    pub fw: f64,
    /// `fw r^2 / (r^2 + eps)`: the viscous terms' `(x . grad W) / (r^2 + eps)`.
    pub fv: f64,
    pub jump: f64,
}

/// Work arrays of an evaluation (kept between steps to avoid reallocation).
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    /// Geometry of every neighbour-list entry.
    geom: Vec<Geom>,
    pub a: Vec<[f64; 3]>,
    pub ahat: Vec<[f64; 3]>,
    rho: Vec<f64>,
    p: Vec<f64>,
    /// Number density (1 / particle volume).
    number_density: Vec<f64>,
    /// Fibers: dummy velocity `2 v - v_fluid` of the no-slip condition.
    wall_velocity: Vec<[f64; 3]>,
    /// Fibers: velocity gradient `L_ab = dv_a/dx_b` at the particle.
    grad_v: Vec<[[f64; 3]; 3]>,
    /// Fibers: vectors to the previous and next particle (0 where there is none).
    prev: Vec<[f64; 3]>,
    next: Vec<[f64; 3]>,
    /// Links the bending broke in this evaluation.
    pub newly_broken: Vec<usize>,
    /// Wall time spent (s), summed over evaluations: pair geometry, density and the
    /// fibers' wall values and velocity gradient, the momentum equation, the chains'
    /// forces and contacts.
    pub times: [f64; 4],
}

#[inline]
fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline]
fn norm(a: &[f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

#[inline]
fn axpy(y: &mut [f64; 3], s: f64, x: &[f64; 3]) {
    y[0] += s * x[0];
    y[1] += s * x[1];
    y[2] += s * x[2];
}

/// The accelerations `a` (and the transport-velocity correction `ahat` of the fluid) of
/// every particle at positions `x`, velocities `v`, time `t`.
pub fn evaluate(
    c: &Constants,
    st: &State,
    v: &[[f64; 3]],
    list: &NeighbourList,
    t: f64,
    s: &mut Scratch,
) -> EvalStats {
    let n = st.len();
    let nf = st.n_fluid;
    let nfib = n - nf;
    s.a.resize(n, [0.0; 3]);
    s.ahat.resize(n, [0.0; 3]);
    s.rho.resize(n, 0.0);
    s.p.resize(n, 0.0);
    s.number_density.resize(n, 0.0);
    s.wall_velocity.resize(nfib, [0.0; 3]);
    s.grad_v.resize(nfib, [[0.0; 3]; 3]);
    s.prev.resize(nfib, [0.0; 3]);
    s.next.resize(nfib, [0.0; 3]);
    s.newly_broken.clear();
    let pass = Pass {
        c,
        st,
        v,
        list,
        offset: c.bx.offset(t),
        support2: c.kernel.support().powi(2),
        nf,
        n,
    };
    let mut clock = std::time::Instant::now();
    let mut lap = |phase: usize, times: &mut [f64; 4]| {
        let now = std::time::Instant::now();
        times[phase] += (now - clock).as_secs_f64();
        clock = now;
    };
    let mut geom = std::mem::take(&mut s.geom);
    pair_geometry(&pass, &mut geom);
    lap(0, &mut s.times);
    let max_density_variation = fluid_state(&pass, &geom, s);
    fiber_walls(&pass, &geom, s);
    let max_link_strain = fiber_links_and_gradient(&pass, &geom, s);
    lap(1, &mut s.times);
    momentum(&pass, &geom, s);
    lap(2, &mut s.times);
    fiber_chains(&pass, s);
    let (max_overlap, n_contacts) = contacts(&pass, &geom, s);
    lap(3, &mut s.times);
    s.geom = geom;
    EvalStats {
        max_density_variation,
        max_link_strain,
        max_overlap,
        contacts: n_contacts / 2,
    }
}

/// What every pass of an evaluation reads.
#[derive(Clone, Copy)]
struct Pass<'a> {
    c: &'a Constants,
    st: &'a State,
    v: &'a [[f64; 3]],
    list: &'a NeighbourList,
    offset: f64,
    support2: f64,
    nf: usize,
    n: usize,
}

/// The geometry of every neighbour-list entry, once per evaluation.
fn pair_geometry(p: &Pass, geom: &mut Vec<Geom>) {
    let Pass {
        c,
        st,
        list,
        offset,
        support2,
        n,
        ..
    } = *p;
    let x = &st.x;
    let entries = |i: usize| list.start[i]..list.start[i + 1];
    let index = &list.index;
    let eps = c.eps();
    geom.resize(list.index.len(), Geom::default());
    // one slice of entries per particle, so that each task reads x_i once
    let mut rest: &mut [Geom] = &mut geom[..];
    let mut slices = Vec::with_capacity(n);
    for i in 0..n {
        let (mine, others) = rest.split_at_mut(list.start[i + 1] - list.start[i]);
        slices.push(mine);
        rest = others;
    }
    slices
        .into_par_iter()
        .with_min_len(64)
        .enumerate()
        .for_each(|(i, gs)| {
            let xi = x[i];
            for (g, &j) in gs.iter_mut().zip(&index[entries(i)]) {
                let im = c.bx.image(&xi, &x[j as usize], offset);
                let r2 = dot(&im.d, &im.d);
                let (w, fw) = if r2 < support2 {
                    let r = r2.sqrt();
                    (c.kernel.w(r), c.kernel.grad_factor(r))
                } else {
                    (0.0, 0.0)
                };
                *g = Geom {
                    d: im.d,
                    r2,
                    w,
                    fw,
                    fv: fw * r2 / (r2 + eps),
                    jump: im.jump,
                };
            }
        });
}

/// Summation density of the fluid over fluid and fiber neighbours, the equation of
/// state; returns the largest density deviation.
fn fluid_state(p: &Pass, geom: &[Geom], s: &mut Scratch) -> f64 {
    let Pass { c, list, nf, .. } = *p;
    let entries = |i: usize| list.start[i]..list.start[i + 1];
    // 1. fluid: summation density over fluid and fiber neighbours, equation of state
    let w0 = c.kernel.w(0.0);
    let fluid_volume: Vec<f64> = (0..nf)
        .into_par_iter()
        .map(|i| w0 + geom[entries(i)].iter().map(|g| g.w).sum::<f64>())
        .collect();
    for i in 0..nf {
        s.number_density[i] = fluid_volume[i];
        s.rho[i] = c.mass * fluid_volume[i];
        s.p[i] = c.p0 * (s.rho[i] / c.rho0 - 1.0);
    }
    let max_density_variation = s.rho[..nf]
        .iter()
        .map(|r| (r / c.rho0 - 1.0).abs())
        .fold(0.0, f64::max);
    max_density_variation
}

/// The fibers as moving walls: the fluid's velocity and pressure extrapolated to them.
fn fiber_walls(p: &Pass, geom: &[Geom], s: &mut Scratch) {
    let Pass {
        c,
        st,
        v,
        list,
        support2,
        nf,
        n,
        ..
    } = *p;
    let entries = |i: usize| list.start[i]..list.start[i + 1];
    let index = &list.index;
    let w0 = c.kernel.w(0.0);
    let dx3 = c.dx * c.dx * c.dx;
    // 2. fibers as moving walls: the fluid's velocity and pressure extrapolated to them
    let (rho_f, p_f) = (&s.rho[..nf], &s.p[..nf]);
    let walls: Vec<([f64; 3], f64)> = (nf..n)
        .into_par_iter()
        .map(|i| {
            let f = i - nf;
            let (mut sw, mut u, mut p) = (0.0, [0.0; 3], 0.0);
            let acc = st.fiber_accel[f];
            for e in entries(i) {
                let (j, im) = (index[e] as usize, &geom[e]);
                if j >= nf || im.r2 >= support2 {
                    continue;
                }
                let w = im.w;
                sw += w;
                let vj = [v[j][0], v[j][1] + im.jump, v[j][2]];
                axpy(&mut u, w, &vj);
                p += (p_f[j] - rho_f[j] * dot(&acc, &im.d)) * w;
            }
            let (u, p) = if sw > 1e-12 * w0 {
                (u.map(|c| c / sw), p / sw)
            } else {
                ([0.0; 3], 0.0)
            };
            let vi = v[i];
            (
                [2.0 * vi[0] - u[0], 2.0 * vi[1] - u[1], 2.0 * vi[2] - u[2]],
                p,
            )
        })
        .collect();
    for (f, (ug, p)) in walls.into_iter().enumerate() {
        let i = nf + f;
        s.wall_velocity[f] = ug;
        s.p[i] = p;
        s.rho[i] = c.rho0 * (p / c.p0 + 1.0);
        s.number_density[i] = 1.0 / dx3;
    }
}

/// The fibers' chain vectors and the velocity gradient at each fiber particle; returns
/// the largest link strain.
fn fiber_links_and_gradient(p: &Pass, geom: &[Geom], s: &mut Scratch) -> f64 {
    let Pass {
        c,
        st,
        v,
        list,
        offset,
        support2,
        nf,
        n,
        ..
    } = *p;
    let x = &st.x;
    let entries = |i: usize| list.start[i]..list.start[i + 1];
    let index = &list.index;
    let nfib = n - nf;
    // 3. fibers: chain vectors and the velocity gradient at each fiber particle
    let lf = st.fiber_particles;
    let mut max_link_strain: f64 = 0.0;
    for f in 0..nfib {
        let m = f % lf;
        let i = nf + f;
        s.next[f] = if m + 1 < lf && !st.broken[f] {
            let d = c.bx.image(&x[i + 1], &x[i], offset).d;
            max_link_strain = max_link_strain.max((norm(&d) / c.dx - 1.0).abs());
            d
        } else {
            [0.0; 3]
        };
        s.prev[f] = if m > 0 && !st.broken[f - 1] {
            c.bx.image(&x[i - 1], &x[i], offset).d
        } else {
            [0.0; 3]
        };
    }
    let rho = &s.rho;
    s.grad_v.par_iter_mut().enumerate().for_each(|(f, g)| {
        let i = nf + f;
        let mut l = [[0.0; 3]; 3];
        for e in entries(i) {
            let (j, im) = (index[e] as usize, &geom[e]);
            if im.r2 >= support2 {
                continue;
            }
            let fw = im.fw;
            let vol = c.mass / rho[j];
            let dv = [
                v[i][0] - v[j][0],
                v[i][1] - v[j][1] - im.jump,
                v[i][2] - v[j][2],
            ];
            for a in 0..3 {
                for b in 0..3 {
                    l[a][b] -= vol * dv[a] * fw * im.d[b];
                }
            }
        }
        *g = l;
    });
    max_link_strain
}

/// The momentum equation: pressure, viscosity, no-slip at the fibers, artificial stress.
fn momentum(p: &Pass, geom: &[Geom], s: &mut Scratch) {
    let Pass {
        c,
        st,
        v,
        list,
        support2,
        nf,
        n,
        ..
    } = *p;
    let entries = |i: usize| list.start[i]..list.start[i + 1];
    let index = &list.index;
    // 4. momentum: pressure, viscosity, no-slip at the fibers, artificial stress
    let (rho, p, ug) = (&s.rho, &s.p, &s.wall_velocity);
    let vhat = &st.vhat;
    let pb = c.background_pressure;
    let inv_mass = 1.0 / c.mass;
    // per particle: squared volume and rho (vhat - v), the artificial stress's factor
    let vol2: Vec<f64> = s.number_density.iter().map(|n| 1.0 / (n * n)).collect();
    let slip: Vec<[f64; 3]> = (0..n)
        .map(|i| [0, 1, 2].map(|k| rho[i] * (vhat[i][k] - v[i][k])))
        .collect();
    let two_nu = 2.0 * c.nu;
    s.a.par_iter_mut()
        .zip(s.ahat.par_iter_mut())
        .enumerate()
        .for_each(|(i, (ai, ahi))| {
            let fluid_i = i < nf;
            let (mut acc, mut acch) = ([0.0; 3], [0.0; 3]);
            let (rho_i, p_i, vi) = (rho[i], p[i], v[i]);
            for e in entries(i) {
                let (j, im) = (index[e] as usize, &geom[e]);
                if im.r2 >= support2 {
                    continue;
                }
                let fluid_j = j < nf;
                let grad = im.d.map(|d| im.fw * d);
                let k = (vol2[i] + vol2[j]) * inv_mass;
                let rho_j = rho[j];
                let inv = 1.0 / (rho_i + rho_j);
                // density-weighted pressure and the harmonic mean of the viscosities
                let pbar = (rho_j * p_i + rho_i * p[j]) * inv;
                let eta = two_nu * rho_i * rho_j * inv;
                let visc = k * eta * im.fv;
                axpy(&mut acc, -k * pbar, &grad);
                if fluid_i {
                    axpy(&mut acch, -k * pb, &grad);
                    if fluid_j {
                        let vj = [v[j][0], v[j][1] + im.jump, v[j][2]];
                        let vij = [vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]];
                        axpy(&mut acc, visc, &vij);
                        // (A . grad W) with A_ab = rho v_a (vhat_b - v_b), mean of i and j
                        let ki = dot(&slip[i], &grad);
                        let kj = dot(&slip[j], &grad);
                        for a in 0..3 {
                            acc[a] += 0.5 * k * (ki * vi[a] + kj * vj[a]);
                        }
                    } else {
                        let g = ug[j - nf];
                        let vij = [vi[0] - g[0], vi[1] - g[1] - im.jump, vi[2] - g[2]];
                        axpy(&mut acc, visc, &vij);
                    }
                } else if fluid_j {
                    // the fluid's traction on the fiber: the no-slip term's reaction
                    let g = ug[i - nf];
                    let vij = [g[0] - v[j][0], g[1] - v[j][1] - im.jump, g[2] - v[j][2]];
                    axpy(&mut acc, visc, &vij);
                }
            }
            *ai = acc;
            *ahi = if fluid_i { acch } else { [0.0; 3] };
        });
}

/// The chains' own forces, fiber by fiber (each writes only its own particles).
fn fiber_chains(p: &Pass, s: &mut Scratch) {
    let Pass { c, st, nf, .. } = *p;
    let lf = st.fiber_particles;
    // 5. the chains' own forces, fiber by fiber (each writes only its own particles)
    let (prev, next, grad_v) = (&s.prev, &s.next, &s.grad_v);
    let broken: Vec<Vec<usize>> = s.a[nf..]
        .par_chunks_mut(lf.max(1))
        .enumerate()
        .map(|(k, a)| {
            let r = k * lf..(k + 1) * lf;
            let broken = chain_forces(c, &prev[r.clone()], &next[r.clone()], &grad_v[r], a);
            broken.into_iter().map(|m| k * lf + m).collect()
        })
        .collect();
    s.newly_broken = broken.concat();
}

/// Contacts between fiber particles; returns the largest overlap and the number of
/// overlapping (ordered) pairs.
fn contacts(p: &Pass, geom: &[Geom], s: &mut Scratch) -> (f64, usize) {
    let Pass {
        c, v, list, nf, n, ..
    } = *p;
    let entries = |i: usize| list.start[i]..list.start[i + 1];
    let index = &list.index;
    // 6. contacts between fiber particles
    let (prev, next) = (&s.prev, &s.next);
    let contacts: Vec<([f64; 3], f64, usize)> = (nf..n)
        .into_par_iter()
        .map(|i| {
            let f = i - nf;
            let (mut force, mut max_overlap, mut count) = ([0.0; 3], 0.0f64, 0usize);
            for e in entries(i) {
                let (j, im) = (index[e] as usize, &geom[e]);
                if j < nf {
                    continue;
                }
                let g = j - nf;
                let chained =
                    (g == f + 1 && next[f] != [0.0; 3]) || (f == g + 1 && prev[f] != [0.0; 3]);
                if chained {
                    continue;
                }
                let r = im.r2.sqrt();
                if r >= c.contact_radius() || r <= 1e-12 * c.dx {
                    continue;
                }
                let vij = [
                    v[i][0] - v[j][0],
                    v[i][1] - v[j][1] - im.jump,
                    v[i][2] - v[j][2],
                ];
                // each pair's force is computed once, from the particle with the lower
                // index, so that the two particles get exactly opposite forces (momentum
                // is conserved; PySPH computes it from either side with that side's
                // weights, which drifts the box)
                let (ci, cj) = (
                    Chain {
                        prev: prev[f],
                        next: next[f],
                    },
                    Chain {
                        prev: prev[g],
                        next: next[g],
                    },
                );
                let (first, second, d, v, sign) = if f < g {
                    (&ci, &cj, im.d, vij, 1.0)
                } else {
                    (&cj, &ci, im.d.map(|x| -x), vij.map(|x| -x), -1.0)
                };
                if let Some((fv, overlap)) = contact_force(c, first, second, &d, &v) {
                    axpy(&mut force, sign, &fv);
                    max_overlap = max_overlap.max(overlap);
                    count += 1;
                }
            }
            (force, max_overlap, count)
        })
        .collect();
    let mut max_overlap: f64 = 0.0;
    let mut n_contacts = 0;
    for (f, (force, ov, count)) in contacts.into_iter().enumerate() {
        axpy(&mut s.a[nf + f], 1.0 / c.mass, &force);
        max_overlap = max_overlap.max(ov);
        n_contacts += count;
    }
    (max_overlap, n_contacts)
}

/// Tension (a spring per link, `T = EA (l/l0 - 1)`), bending (a moment
/// `M = 2 EI (phi - pi) / (|a| + |b|)` about the axis normal to the two links, as forces
/// on the particle and its two neighbours) and the viscous friction moment on the chain
/// (`M = 3/4 pi mu dx d^2 [(omega . s) s + (L^T s) x s]`, as forces on the neighbours) of
/// one fiber. `a` are its particles' accelerations; returns the particles whose next link
/// the bending broke (beyond 2 rad).
fn chain_forces(
    c: &Constants,
    prev: &[[f64; 3]],
    next: &[[f64; 3]],
    grad_v: &[[[f64; 3]; 3]],
    a: &mut [[f64; 3]],
) -> Vec<usize> {
    let m = c.mass;
    let lf = a.len();
    let mut broken = Vec::new();
    let friction = 0.75 * std::f64::consts::PI * c.mu * c.dx * c.diameter * c.diameter;
    for i in 0..lf {
        for link in [&prev[i], &next[i]] {
            let l = norm(link);
            if l > 0.0 {
                let t = c.ea * (l / c.dx - 1.0);
                axpy(&mut a[i], t / (l * m), link);
            }
        }
        let (pa, nb) = (&prev[i], &next[i]);
        let (la, lb) = (norm(pa), norm(nb));
        if la == 0.0 || lb == 0.0 {
            continue;
        }
        // bending
        let cosphi = (dot(pa, nb) / (la * lb)).clamp(-1.0, 1.0);
        let phi = cosphi.acos();
        let axb = cross(pa, nb);
        let sin_part = norm(&axb);
        if sin_part > 1e-14 * la * lb {
            let moment = 2.0 * c.ei * (phi - std::f64::consts::PI) / (la + lb);
            let mvec = axb.map(|v| moment * v / sin_part);
            let fa = cross(&mvec, pa).map(|v| v / (la * la));
            let fb = cross(&mvec, nb).map(|v| v / (lb * lb));
            for k in 0..3 {
                a[i][k] -= (fa[k] - fb[k]) / m;
                a[i + 1][k] -= fb[k] / m;
                a[i - 1][k] += fa[k] / m;
            }
            if (phi - std::f64::consts::PI).abs() > 2.0 {
                broken.push(i);
            }
        }
        // viscous friction moment of the segment around i
        let chord = [pa[0] - nb[0], pa[1] - nb[1], pa[2] - nb[2]];
        let lc = norm(&chord);
        if lc == 0.0 {
            continue;
        }
        let sv = chord.map(|v| v / lc);
        let l = &grad_v[i];
        let omega = [l[2][1] - l[1][2], l[0][2] - l[2][0], l[1][0] - l[0][1]];
        let lts = [0, 1, 2].map(|k| sv[0] * l[0][k] + sv[1] * l[1][k] + sv[2] * l[2][k]);
        let os = dot(&omega, &sv);
        let ls_x_s = cross(&lts, &sv);
        let mvec = [0, 1, 2].map(|k| friction * (os * sv[k] + ls_x_s[k]));
        let to_next = cross(&mvec, nb);
        let to_prev = cross(&mvec, pa);
        axpy(&mut a[i + 1], 0.5 / c.inertia, &to_next);
        axpy(&mut a[i - 1], 0.5 / c.inertia, &to_prev);
    }
    broken
}

/// A fiber particle's links: vectors to its neighbours in the chain (0 where none).
struct Chain {
    prev: [f64; 3],
    next: [f64; 3],
}

impl Chain {
    /// The chain's direction at the particle, towards `prev` (a tip: its one link).
    fn axis(&self) -> Option<[f64; 3]> {
        let d = [
            self.prev[0] - self.next[0],
            self.prev[1] - self.next[1],
            self.prev[2] - self.next[2],
        ];
        let l = norm(&d);
        (l > 0.0).then(|| d.map(|v| v / l))
    }
    fn has_prev(&self) -> bool {
        self.prev != [0.0; 3]
    }
    fn has_next(&self) -> bool {
        self.next != [0.0; 3]
    }
    /// Share of a contact at `proj` along the axis that this particle carries: a hat over
    /// its two links, mirrored beyond a tip.
    fn weight(&self, proj: f64) -> f64 {
        let (lp, ln) = (norm(&self.prev), norm(&self.next));
        if ln == 0.0 && -lp < proj && proj <= 0.0 {
            (lp + proj) / lp
        } else if lp == 0.0 && 0.0 <= proj && proj < ln {
            (ln - proj) / ln
        } else if 0.0 <= proj && proj < lp {
            (lp - proj) / lp
        } else if -ln < proj && proj <= 0.0 {
            (ln + proj) / ln
        } else {
            0.0
        }
    }
}

/// The Hertzian contact force on particle i from particle j of another chain (or a
/// distant part of its own): the normal between the two chains' axes (line-line), from a
/// tip to an axis, or tip to tip; `F = 4/3 E* sqrt(d/2) delta^(3/2)` with
/// `E* = E / (2 (1 - nu^2))`, the overlap capped at `overlap_limit d`, and Coulomb
/// friction against the tangential relative velocity. Returns the force and the overlap
/// as a fraction of d, or None without overlap.
fn contact_force(
    c: &Constants,
    i: &Chain,
    j: &Chain,
    d: &[f64; 3],
    vij: &[f64; 3],
) -> Option<([f64; 3], f64)> {
    let r = norm(d);
    let di = i.axis();
    let sj = j.axis();
    let tip_i = match di {
        None => true,
        Some(a) => (!i.has_prev() && dot(&a, d) < 0.0) || (!i.has_next() && dot(&a, d) > 0.0),
    };
    let tip_j = match sj {
        None => true,
        Some(s) => (!j.has_prev() && dot(&s, d) > 0.0) || (!j.has_next() && dot(&s, d) < 0.0),
    };
    let to_axis = |axis: [f64; 3], chain: &Chain| -> Option<([f64; 3], f64, f64)> {
        let proj = -dot(&axis, d);
        let t = [
            d[0] + proj * axis[0],
            d[1] + proj * axis[1],
            d[2] + proj * axis[2],
        ];
        let dist = norm(&t);
        (dist > 0.0).then(|| (t.map(|v| v / dist), dist, chain.weight(proj)))
    };
    let (n, dist, w) = match (tip_i, tip_j, di, sj) {
        (true, true, _, _) | (true, false, _, None) | (false, true, None, _) => {
            (d.map(|v| v / r), r, 1.0)
        }
        (true, false, _, Some(s)) => to_axis(s, j)?,
        (false, true, Some(a), _) => to_axis(a, i)?,
        (false, false, Some(a), Some(s)) => {
            let cr = cross(&a, &s);
            let lc = norm(&cr);
            if lc > 0.01 {
                let mut n = cr.map(|v| v / lc);
                let proj = dot(d, &cross(&s, &n)) / lc;
                let mut dist = dot(d, &n);
                if dist < 0.0 {
                    n = n.map(|v| -v);
                    dist = -dist;
                }
                (n, dist, i.weight(proj))
            } else {
                to_axis(a, i)?
            }
        }
        (false, false, _, _) => (d.map(|v| v / r), r, 1.0),
    };
    let overlap = c.diameter - dist;
    if overlap <= 0.0 || w <= 0.0 {
        return None;
    }
    let delta = overlap.min(c.overlap_limit * c.diameter);
    let e_star = c.youngs_modulus / (2.0 * (1.0 - c.poisson * c.poisson));
    let f = 4.0 / 3.0 * e_star * (0.5 * c.diameter).sqrt() * delta.powf(1.5);
    let vn = dot(vij, &n);
    let vt = [vij[0] - vn * n[0], vij[1] - vn * n[1], vij[2] - vn * n[2]];
    let lt = norm(&vt);
    let mut force = n.map(|v| w * f * v);
    if c.contact_friction > 0.0 && lt > 1e-14 {
        axpy(&mut force, -w * c.contact_friction * f / lt, &vt);
    }
    Some((force, overlap / c.diameter))
}
