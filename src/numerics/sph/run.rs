//! One realization from its start (or its checkpoint) to its `A.csv`, and a study of
//! several realizations in one output directory.
//!
//! ```text
//! DIR/micro.toml          the set-up, the derived quantities, the foamfit version
//! DIR/<k>/A.csv           t, A11, A12, A13, A21, ..., A33 (the bundled SPH data's layout)
//! DIR/<k>/A-pysph.csv     the same run through PySPH's example estimator
//! DIR/<k>/record.toml     status, steps, dt, wall time, the numerics' extremes
//! DIR/<k>/checkpoint.bin  the state at the last checkpoint (removed once finished)
//! ```
//!
//! Realization k is placed with the seed `seed + k - 1`, whichever process runs it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::orientation::{orientation_tensor, pysph_estimator};
use super::setup::{Derived, MicroFile, MicroSetup, FORMAT};
use super::simulation::{BlowUp, Cost, Extremes, Simulation};
use super::state::{PlacementError, State};
use crate::fsutil::write_atomic;

/// What can stop a run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{}: {source}", .path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {message}", .path.display())]
    Existing { path: PathBuf, message: String },
    #[error("{}: not a checkpoint of this set-up ({message}); remove it or pass --force to start the realization afresh", .path.display())]
    Checkpoint { path: PathBuf, message: String },
    #[error("realization {realization}: {source}")]
    Placement {
        realization: usize,
        source: PlacementError,
    },
    #[error("realization {realization}: {source} (A.csv holds the series up to the last output)")]
    BlowUp { realization: usize, source: BlowUp },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// How a realization ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Finished,
    Interrupted,
    Running,
}

/// `DIR/<k>/record.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RealizationRecord {
    pub realization: usize,
    pub seed: u64,
    pub status: Status,
    pub particles: usize,
    pub fluid_particles: usize,
    pub fibers: usize,
    pub steps: u64,
    pub dt: f64,
    pub time: f64,
    pub rows: usize,
    /// Wall time of all sessions of this realization (s) and the threads it had.
    pub wall_time_s: f64,
    pub threads: usize,
    pub max_density_variation: f64,
    pub max_link_strain: f64,
    pub max_contact_overlap: f64,
    pub max_contacts: usize,
    pub broken_links: usize,
    pub neighbour_list_builds: u64,
    /// Total momentum apart from the face crossings, per particle, over G C (0 for
    /// pairwise-antisymmetric forces).
    pub momentum_drift: f64,
    /// Largest `|tr A - 1|` and smallest eigenvalue of A over the rows.
    pub max_trace_drift: f64,
    pub min_eigenvalue: f64,
    /// Mean over the rows of the squared differences of the six components between the
    /// per-fiber estimator and PySPH's example estimator.
    pub estimator_mse6: f64,
    /// Where this session's wall time went.
    pub cost: Cost,
}

/// The time grid: `steps_per_output` steps of `dt` between rows, `outputs` rows after t = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    pub dt: f64,
    pub steps_per_output: u64,
    pub outputs: usize,
}

impl Schedule {
    /// The largest step no larger than `dt_factor` times the stability limit that lands
    /// on every output time; rows up to the last output time not after `end_time`.
    pub fn new(setup: &MicroSetup, derived: &Derived, dt_factor: f64) -> Schedule {
        let limit = derived.dt * dt_factor;
        let steps_per_output = (setup.output_interval / limit).ceil().max(1.0) as u64;
        Schedule {
            dt: setup.output_interval / steps_per_output as f64,
            steps_per_output,
            outputs: (setup.end_time / setup.output_interval + 1e-9).floor() as usize,
        }
    }
}

/// Writes `DIR/micro.toml`, or checks that the one there has the same set-up.
pub fn prepare_study(dir: &Path, setup: &MicroSetup, force: bool) -> Result<(), RunError> {
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let path = dir.join("micro.toml");
    if path.exists() && !force {
        let existing = MicroSetup::read(&path).map_err(|e| RunError::Existing {
            path: path.clone(),
            message: format!("{e}; pass --force to replace it"),
        })?;
        if &existing != setup {
            let a = toml::to_string(&existing).unwrap_or_default();
            let b = toml::to_string(setup).unwrap_or_default();
            let differs: Vec<&str> = a
                .lines()
                .zip(b.lines())
                .filter(|(x, y)| x != y)
                .map(|(x, _)| x.split('=').next().unwrap_or(x).trim())
                .collect();
            return Err(RunError::Existing {
                path,
                message: format!(
                    "holds a study with other parameters ({}); choose another --out, or --force to start it afresh",
                    differs.join(", ")
                ),
            });
        }
        return Ok(());
    }
    let file = MicroFile {
        format: FORMAT,
        setup: setup.clone(),
        derived: Some(setup.derived()),
    };
    let mut text = format!(
        "# foamfit micro {}: the SPH bead-chain shear box; realizations in the numbered folders\n",
        env!("CARGO_PKG_VERSION")
    );
    text.push_str(&toml::to_string(&file).expect("the set-up serialises"));
    write_atomic(&path, text.as_bytes()).map_err(io(&path))
}

/// Ten columns, as the bundled data: `t, A11, A12, A13, A21, ..., A33`, numbers as
/// numpy's `savetxt` writes them (`1.461111111111114691e-01`).
fn csv_row(out: &mut String, t: f64, a: &[[f64; 3]; 3]) {
    fn number(out: &mut String, v: f64) {
        let s = format!("{v:.18e}");
        match s.split_once('e') {
            Some((mantissa, exp)) => {
                let e: i32 = exp.parse().unwrap_or(0);
                let sign = if e < 0 { '-' } else { '+' };
                let _ = write!(out, "{mantissa}e{sign}{:02}", e.abs());
            }
            None => out.push_str(&s),
        }
    }
    number(out, t);
    for row in a {
        for v in row {
            out.push(',');
            number(out, *v);
        }
    }
    out.push('\n');
}

/// The rows of a realization so far: time and both estimators.
#[derive(Debug, Clone, Default, PartialEq)]
struct Rows {
    t: Vec<f64>,
    a: Vec<[[f64; 3]; 3]>,
    pysph: Vec<[[f64; 3]; 3]>,
}

impl Rows {
    fn push(&mut self, sim: &Simulation) {
        let bx = sim.bx();
        self.t.push(sim.state.time);
        self.a.push(orientation_tensor(&sim.state, &bx));
        self.pysph.push(pysph_estimator(&sim.state, &bx));
    }

    fn write(&self, dir: &Path) -> Result<(), RunError> {
        for (name, series) in [("A.csv", &self.a), ("A-pysph.csv", &self.pysph)] {
            let mut text = String::with_capacity(200 * self.t.len());
            for (t, a) in self.t.iter().zip(series) {
                csv_row(&mut text, *t, a);
            }
            let path = dir.join(name);
            write_atomic(&path, text.as_bytes()).map_err(io(&path))?;
        }
        Ok(())
    }
}

/// Runs realization `k` (1-based) of the study in `dir` to its end: from its checkpoint
/// when there is one (unless `force`), skipped when its record says finished. Checks
/// `interrupt` after every output row; calls `progress(time)` after each row.
pub fn run_realization(
    dir: &Path,
    setup: &MicroSetup,
    schedule: &Schedule,
    k: usize,
    force: bool,
    interrupt: &AtomicBool,
    progress: &(dyn Fn(f64) + Sync),
) -> Result<RealizationRecord, RunError> {
    let rdir = dir.join(k.to_string());
    std::fs::create_dir_all(&rdir).map_err(io(&rdir))?;
    let record_path = rdir.join("record.toml");
    let checkpoint_path = rdir.join("checkpoint.bin");
    if force {
        for name in ["A.csv", "A-pysph.csv", "record.toml", "checkpoint.bin"] {
            let p = rdir.join(name);
            if p.exists() {
                std::fs::remove_file(&p).map_err(io(&p))?;
            }
        }
    } else if let Ok(text) = std::fs::read_to_string(&record_path) {
        if let Ok(rec) = toml::from_str::<RealizationRecord>(&text) {
            if rec.status == Status::Finished && rdir.join("A.csv").exists() {
                return Ok(rec);
            }
        }
    }
    let derived = setup.derived();
    let seed = setup.seed + k as u64 - 1;
    let (mut sim, mut rows, mut wall_before, extremes) = if checkpoint_path.exists() && !force {
        let ck = Checkpoint::read(&checkpoint_path, setup)?;
        let sim = Simulation::from_state(setup, &derived, ck.state, schedule.dt);
        (sim, ck.rows, ck.wall_time_s, ck.extremes)
    } else {
        let sim = Simulation::new(setup, &derived, seed, schedule.dt).map_err(|source| {
            RunError::Placement {
                realization: k,
                source,
            }
        })?;
        let mut rows = Rows::default();
        rows.push(&sim);
        (sim, rows, 0.0, Extremes::default())
    };
    let p0 = if rows.t.len() == 1 {
        sim.momentum_balance()
    } else {
        initial_momentum(setup, &derived, seed, schedule.dt)
    };
    sim.extremes = Extremes {
        list_builds: extremes.list_builds + sim.extremes.list_builds,
        ..extremes
    };
    let started = Instant::now();
    let mut status = Status::Running;
    let mut failure = None;
    let mut since_checkpoint = 0;
    while rows.t.len() <= schedule.outputs {
        if interrupt.load(Ordering::Relaxed) {
            status = Status::Interrupted;
            break;
        }
        for _ in 0..schedule.steps_per_output {
            if let Err(e) = sim.step() {
                failure = Some(e);
                break;
            }
        }
        if failure.is_some() {
            break;
        }
        rows.push(&sim);
        progress(sim.state.time);
        since_checkpoint += 1;
        if since_checkpoint >= setup.checkpoint_every && rows.t.len() <= schedule.outputs {
            since_checkpoint = 0;
            rows.write(&rdir)?;
            let wall = wall_before + started.elapsed().as_secs_f64();
            Checkpoint::write(&checkpoint_path, setup, &sim, &rows, wall)?;
        }
    }
    if status == Status::Running && failure.is_none() {
        status = Status::Finished;
    }
    rows.write(&rdir)?;
    wall_before += started.elapsed().as_secs_f64();
    if status == Status::Finished {
        if checkpoint_path.exists() {
            std::fs::remove_file(&checkpoint_path).map_err(io(&checkpoint_path))?;
        }
    } else {
        Checkpoint::write(&checkpoint_path, setup, &sim, &rows, wall_before)?;
    }
    let record = make_record(
        k,
        seed,
        status,
        &sim,
        &rows,
        wall_before,
        p0,
        &derived,
        setup.shear_rate,
    );
    let mut text = String::from("# foamfit micro: one realization of the shear box\n");
    text.push_str(&toml::to_string(&record).expect("the record serialises"));
    write_atomic(&record_path, text.as_bytes()).map_err(io(&record_path))?;
    match failure {
        Some(source) => Err(RunError::BlowUp {
            realization: k,
            source,
        }),
        None => Ok(record),
    }
}

/// The total momentum per particle mass at the start (the affine field's, ~0): a resumed
/// realization places its fibers again to know it.
fn initial_momentum(setup: &MicroSetup, derived: &Derived, seed: u64, dt: f64) -> [f64; 3] {
    Simulation::new(setup, derived, seed, dt).map_or([0.0; 3], |s| s.momentum_balance())
}

#[allow(clippy::too_many_arguments)]
fn make_record(
    k: usize,
    seed: u64,
    status: Status,
    sim: &Simulation,
    rows: &Rows,
    wall: f64,
    p0: [f64; 3],
    derived: &Derived,
    shear_rate: f64,
) -> RealizationRecord {
    let st = &sim.state;
    let p = sim.momentum_balance();
    let dp = ((p[0] - p0[0]).powi(2) + (p[1] - p0[1]).powi(2) + (p[2] - p0[2]).powi(2)).sqrt();
    let (mut max_trace, mut min_eig, mut mse) = (0.0f64, f64::INFINITY, 0.0);
    for (a, b) in rows.a.iter().zip(&rows.pysph) {
        max_trace = max_trace.max((a[0][0] + a[1][1] + a[2][2] - 1.0).abs());
        let sym = crate::numerics::tensor::SymTensor([
            a[0][0], a[0][1], a[0][2], a[1][1], a[1][2], a[2][2],
        ]);
        min_eig = min_eig.min(sym.min_eigenvalue());
        let idx = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
        mse += idx
            .iter()
            .map(|&(i, j)| (a[i][j] - b[i][j]).powi(2))
            .sum::<f64>()
            / 6.0;
    }
    RealizationRecord {
        realization: k,
        seed,
        status,
        particles: st.len(),
        fluid_particles: st.n_fluid,
        fibers: st.n_fibers,
        steps: st.step,
        dt: sim.dt,
        time: st.time,
        rows: rows.t.len(),
        wall_time_s: wall,
        threads: rayon::current_num_threads(),
        max_density_variation: sim.extremes.max_density_variation,
        max_link_strain: sim.extremes.max_link_strain,
        max_contact_overlap: sim.extremes.max_overlap,
        max_contacts: sim.extremes.max_contacts,
        broken_links: sim.extremes.broken_links,
        neighbour_list_builds: sim.extremes.list_builds,
        momentum_drift: dp / st.len() as f64 / (shear_rate * derived.box_length),
        max_trace_drift: max_trace,
        min_eigenvalue: if min_eig.is_finite() { min_eig } else { 0.0 },
        estimator_mse6: mse / rows.t.len().max(1) as f64,
        cost: sim.cost(),
    }
}

/// The state and rows of an unfinished realization, in a little-endian binary file.
struct Checkpoint {
    state: State,
    rows: Rows,
    wall_time_s: f64,
    extremes: Extremes,
}

const MAGIC: &[u8; 8] = b"FFSPHCK1";

fn setup_hash(setup: &MicroSetup) -> u64 {
    use sha2::{Digest, Sha256};
    let text = toml::to_string(setup).unwrap_or_default();
    let h = Sha256::digest(text.as_bytes());
    u64::from_le_bytes(h[..8].try_into().expect("8 bytes"))
}

impl Checkpoint {
    fn write(
        path: &Path,
        setup: &MicroSetup,
        sim: &Simulation,
        rows: &Rows,
        wall: f64,
    ) -> Result<(), RunError> {
        let st = &sim.state;
        let mut b: Vec<u8> = Vec::with_capacity(80 * st.len() + 160 * rows.t.len());
        b.extend_from_slice(MAGIC);
        let u = |b: &mut Vec<u8>, v: u64| b.extend_from_slice(&v.to_le_bytes());
        let f = |b: &mut Vec<u8>, v: f64| b.extend_from_slice(&v.to_le_bytes());
        u(&mut b, setup_hash(setup));
        for v in [
            st.len(),
            st.n_fluid,
            st.n_fibers,
            st.fiber_particles,
            rows.t.len(),
        ] {
            u(&mut b, v as u64);
        }
        u(&mut b, st.step);
        for v in [st.time, st.wrap_momentum, wall] {
            f(&mut b, v);
        }
        let e = &sim.extremes;
        for v in [e.max_density_variation, e.max_link_strain, e.max_overlap] {
            f(&mut b, v);
        }
        for v in [e.max_contacts as u64, e.list_builds, e.broken_links as u64] {
            u(&mut b, v);
        }
        for arr in [&st.x, &st.v, &st.vhat, &st.fiber_accel] {
            for p in arr.iter() {
                p.iter().for_each(|&c| f(&mut b, c));
            }
        }
        b.extend(st.broken.iter().map(|&x| x as u8));
        for (i, t) in rows.t.iter().enumerate() {
            f(&mut b, *t);
            rows.a[i].iter().flatten().for_each(|&c| f(&mut b, c));
            rows.pysph[i].iter().flatten().for_each(|&c| f(&mut b, c));
        }
        write_atomic(path, &b).map_err(io(path))
    }

    fn read(path: &Path, setup: &MicroSetup) -> Result<Checkpoint, RunError> {
        let bytes = std::fs::read(path).map_err(io(path))?;
        let bad = |message: &str| RunError::Checkpoint {
            path: path.to_path_buf(),
            message: message.to_string(),
        };
        let mut r = Reader { b: &bytes, at: 0 };
        if r.take(8).ok_or_else(|| bad("truncated"))? != MAGIC {
            return Err(bad("no checkpoint header"));
        }
        let get = |r: &mut Reader| r.u64().ok_or_else(|| bad("truncated"));
        if get(&mut r)? != setup_hash(setup) {
            return Err(bad("it was written with other parameters"));
        }
        let (n, n_fluid, n_fibers, lf, n_rows) = (
            get(&mut r)? as usize,
            get(&mut r)? as usize,
            get(&mut r)? as usize,
            get(&mut r)? as usize,
            get(&mut r)? as usize,
        );
        if n > 100_000_000
            || n_rows > 100_000_000
            || n_fluid + n_fibers * lf != n
            || lf != setup.fiber_particles
        {
            return Err(bad("inconsistent particle counts"));
        }
        let step = get(&mut r)?;
        let getf = |r: &mut Reader| r.f64().ok_or_else(|| bad("truncated"));
        let (time, wrap_momentum, wall) = (getf(&mut r)?, getf(&mut r)?, getf(&mut r)?);
        let (dv, ls, ov) = (getf(&mut r)?, getf(&mut r)?, getf(&mut r)?);
        let (mc, lb, bl) = (get(&mut r)?, get(&mut r)?, get(&mut r)?);
        let mut vecs = |count: usize| -> Result<Vec<[f64; 3]>, RunError> {
            (0..count)
                .map(|_| Ok([getf(&mut r)?, getf(&mut r)?, getf(&mut r)?]))
                .collect()
        };
        let x = vecs(n)?;
        let v = vecs(n)?;
        let vhat = vecs(n)?;
        let fiber_accel = vecs(n_fibers * lf)?;
        let broken = r
            .take(n_fibers * lf)
            .ok_or_else(|| bad("truncated"))?
            .iter()
            .map(|&b| b != 0)
            .collect();
        let mut rows = Rows::default();
        for _ in 0..n_rows {
            rows.t.push(getf(&mut r)?);
            let mut tensor = || -> Result<[[f64; 3]; 3], RunError> {
                let mut a = [[0.0; 3]; 3];
                for row in &mut a {
                    for c in row.iter_mut() {
                        *c = getf(&mut r)?;
                    }
                }
                Ok(a)
            };
            let a = tensor()?;
            let p = tensor()?;
            rows.a.push(a);
            rows.pysph.push(p);
        }
        if r.at != bytes.len() {
            return Err(bad("trailing bytes"));
        }
        Ok(Checkpoint {
            state: State {
                time,
                step,
                x,
                v,
                vhat,
                fiber_accel,
                broken,
                n_fluid,
                n_fibers,
                fiber_particles: lf,
                wrap_momentum,
            },
            rows,
            wall_time_s: wall,
            extremes: Extremes {
                max_density_variation: dv,
                max_link_strain: ls,
                max_overlap: ov,
                max_contacts: mc as usize,
                list_builds: lb,
                broken_links: bl as usize,
            },
        })
    }
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Option<&[u8]> {
        let s = self.b.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(s)
    }
    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    fn f64(&mut self) -> Option<f64> {
        Some(f64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::sph::setup::Preset;

    fn tiny() -> MicroSetup {
        let mut s = Preset::Meyer2020.setup();
        s.box_edge = 8;
        s.volume_fraction = 0.05;
        s.end_time = 0.06;
        s.output_interval = 0.02;
        s.checkpoint_every = 1;
        s
    }

    #[test]
    fn an_interrupted_realization_resumes_to_the_same_series() {
        let s = tiny();
        let d = s.derived();
        let sched = Schedule::new(&s, &d, 1.0);
        assert_eq!(sched.outputs, 3);
        let whole = tempfile::tempdir().unwrap();
        let never = AtomicBool::new(false);
        let rec = run_realization(whole.path(), &s, &sched, 1, false, &never, &|_| {}).unwrap();
        assert_eq!((rec.status, rec.rows), (Status::Finished, 4));
        assert!(!whole.path().join("1/checkpoint.bin").exists());
        // interrupted after the first row, then continued
        let parts = tempfile::tempdir().unwrap();
        let stop = AtomicBool::new(false);
        let stop_after_first = |_t: f64| stop.store(true, Ordering::Relaxed);
        let first =
            run_realization(parts.path(), &s, &sched, 1, false, &stop, &stop_after_first).unwrap();
        assert_eq!((first.status, first.rows), (Status::Interrupted, 2));
        let partial = std::fs::read_to_string(parts.path().join("1/A.csv")).unwrap();
        assert_eq!(partial.lines().count(), 2);
        let rest = run_realization(parts.path(), &s, &sched, 1, false, &never, &|_| {}).unwrap();
        assert_eq!(rest.status, Status::Finished);
        let a = std::fs::read_to_string(whole.path().join("1/A.csv")).unwrap();
        let b = std::fs::read_to_string(parts.path().join("1/A.csv")).unwrap();
        assert_eq!(a, b, "a resumed run must give the same series");
        // a checkpoint of other parameters is refused
        let mut other = s.clone();
        other.viscosity = 2.0;
        Checkpoint::write(
            &parts.path().join("ck.bin"),
            &s,
            &Simulation::new(&s, &d, 1, sched.dt).unwrap(),
            &Rows::default(),
            0.0,
        )
        .unwrap();
        assert!(matches!(
            Checkpoint::read(&parts.path().join("ck.bin"), &other),
            Err(RunError::Checkpoint { .. })
        ));
    }
}
