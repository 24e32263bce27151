//! Running an OpenFOAM case: `blockMesh`, `postProcess -func writeCellCentres`,
//! `decomposePar` (more than one rank), the solver (`mpirun -np N ... -parallel` in
//! parallel), `reconstructPar`; each tool's output in `DIR/log.<tool>`.
//!
//! The environment every tool needs is set here (Debian's v1912 only needs
//! `WM_PROJECT_DIR`, default `/usr/share/openfoam`; Open MPI needs
//! `OMPI_ALLOW_RUN_AS_ROOT*` as root). No bashrc is sourced.
//!
//! A function object whose library does not load, or whose type is unknown, only makes
//! OpenFOAM print a warning and carry on without it. [`run_case`] therefore fails on the
//! warnings `Could not load`, `Could not open library`, `Unknown function type` and `while loading
//! function object` in the
//! solver log, on a `fiberOrientation` function object (from `controlDict`) that did not
//! execute at every step, and on a time directory without its orientation field.

pub mod record;

use std::fs;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::openfoam::format::error::FoamError;
use crate::openfoam::format::field::{read_dict, times_after_zero};
use crate::openfoam::plugin::{read_fiber_objects, FiberObject};
use crate::openfoam::run::record::{RunRecord, RunStatus};

/// Set by [`request_interrupt`] (the CLI's Ctrl-C handler): the running tool is stopped
/// (SIGTERM, which mpirun passes on to its ranks) and [`run_case`] returns
/// [`RunError::Interrupted`].
static INTERRUPT: AtomicBool = AtomicBool::new(false);

/// Asks a running [`run_case`] to stop (safe to call from a signal handler thread).
pub fn request_interrupt() {
    INTERRUPT.store(true, Ordering::SeqCst);
}

/// Whether [`request_interrupt`] was called.
pub fn interrupt_requested() -> bool {
    INTERRUPT.load(Ordering::SeqCst)
}

/// Whether `name` is an executable file in a directory of `PATH` (or a path to one).
fn on_path(name: &str) -> bool {
    if name.contains('/') {
        return Path::new(name).is_file();
    }
    std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(name).is_file()))
}

/// Default `WM_PROJECT_DIR` (Debian's package).
pub const DEFAULT_WM_PROJECT_DIR: &str = "/usr/share/openfoam";

/// Solver-log lines that mean a library or function object was silently dropped.
pub const LOAD_FAILURES: [&str; 4] = [
    "Could not load",
    "Could not open library",
    "Unknown function type",
    // A function object whose dictionary it refuses (e.g. runTimeControl's fields)
    "while loading function object",
];

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{}: not an OpenFOAM case (no system/controlDict)", .0.display())]
    NotACase(PathBuf),
    #[error(transparent)]
    CaseDir(#[from] crate::openfoam::scene::case_dir::CaseDirError),
    #[error("OpenFOAM not found: {0} (install it with scripts/install-openfoam.sh)")]
    OpenFoamMissing(String),
    #[error("{}: application '{app}' is not an executable on PATH (OpenFOAM itself is installed at {}); check the name of the solver", .control.display(), .wm.display())]
    ApplicationMissing {
        control: PathBuf,
        app: String,
        wm: PathBuf,
    },
    #[error("interrupted {}during {tool}; endTime is {end} s: the case holds a partial run (recorded in {})", .time.map(|t| format!("at t = {t} s ")).unwrap_or_default(), .record.display())]
    Interrupted {
        tool: String,
        time: Option<f64>,
        end: f64,
        record: PathBuf,
    },
    #[error("{tool} failed ({status}); see {}:\n{excerpt}", .log.display())]
    ToolFailed {
        tool: String,
        status: String,
        log: PathBuf,
        excerpt: String,
    },
    #[error("{}: the plugin or a function object did not load ({line}); OpenFOAM ran without it. Check the libs entries in system/controlDict and rebuild with scripts/build-plugin.sh", .log.display())]
    PluginNotLoaded { log: PathBuf, line: String },
    #[error("{}: function object '{name}' executed {found} times for {expected} time steps", .log.display())]
    FunctionObjectNotRun {
        log: PathBuf,
        name: String,
        expected: usize,
        found: usize,
    },
    #[error("{}: the orientation field '{field}' was not written at t = {time}", .case.display())]
    FieldNotWritten {
        case: PathBuf,
        field: String,
        time: String,
    },
    #[error("{}: {msg}", .path.display())]
    Invalid { path: PathBuf, msg: String },
    #[error("{}: {source}", .path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Foam(#[from] FoamError),
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Settings of [`run_case`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunOptions {
    /// MPI ranks; 1 runs serially (no decomposition).
    pub np: usize,
    /// Remove earlier results before running: time directories after 0, `processor*`,
    /// the function objects' `postProcessing/<name>`, the tools' `log.<tool>`, the run
    /// record and sanity report; a user's files stay ([`crate::openfoam::scene::case_dir`]).
    pub clean: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { np: 1, clean: true }
    }
}

/// What [`run_case`] reports while it runs.
#[derive(Debug, Clone, PartialEq)]
pub enum Progress {
    /// A tool starts.
    Tool(String),
    /// The solver starts a time step (the `Time = t` line); `end` is controlDict's endTime.
    Time { t: f64, end: f64 },
}

/// The result of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    pub solver: String,
    pub np: usize,
    /// Time steps the solver took.
    pub steps: usize,
    /// Wall time of the solver (including MPI start-up).
    pub solver_wall: Duration,
    /// Solver CPU time per step from its `ExecutionTime` lines, without the first step
    /// (start-up) and, with three steps or more, the last (the final write).
    pub cpu_per_step: Option<f64>,
    /// `ExecutionTime` at the end.
    pub execution_time: Option<f64>,
    /// The fiberOrientation function objects and how often each executed.
    pub function_objects: Vec<(FiberObject, usize)>,
    /// Time directories after 0 (as named).
    pub write_times: Vec<String>,
    /// Earlier results removed before the run.
    pub removed: usize,
    pub logs: Vec<PathBuf>,
}

/// The value of `WM_PROJECT_DIR` used for the tools.
pub fn wm_project_dir() -> PathBuf {
    std::env::var_os("WM_PROJECT_DIR")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(DEFAULT_WM_PROJECT_DIR))
}

/// A command for an OpenFOAM tool with the environment it needs.
pub fn openfoam_command(tool: &str) -> Command {
    let mut c = Command::new(tool);
    c.env("WM_PROJECT_DIR", wm_project_dir())
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
    c
}

/// Why a captured `postProcess` run ([`post_process`]) failed.
#[derive(Debug, thiserror::Error)]
pub enum PostProcessError {
    #[error("cannot run postProcess (OpenFOAM not installed?): {0}")]
    Spawn(std::io::Error),
    #[error("postProcess -func {func} failed: {tail}")]
    Failed { func: String, tail: String },
}

/// Runs `postProcess -case CASE -func FUNC -time TIME` with [`openfoam_command`]'s
/// environment, its output captured (not logged: the readers that need a post-processed
/// field, e.g. the cell centres of a case someone else ran, call this). A failure carries
/// the last three non-empty lines of stdout and stderr.
pub fn post_process(case: &Path, func: &str, time: &str) -> Result<(), PostProcessError> {
    let out = openfoam_command("postProcess")
        .arg("-case")
        .arg(case)
        .args(["-func", func, "-time", time])
        .output()
        .map_err(PostProcessError::Spawn)?;
    if !out.status.success() {
        let text = String::from_utf8_lossy(&out.stdout).to_string()
            + &String::from_utf8_lossy(&out.stderr);
        let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
        return Err(PostProcessError::Failed {
            func: func.to_string(),
            tail: lines[lines.len().saturating_sub(3)..].join(" | "),
        });
    }
    Ok(())
}

/// Stock solvers foamfit runs from its own build of their unmodified v1912 source:
/// Debian's `/usr/bin/interFoam` (g++ 12, -O3) is miscompiled by the auto-vectorizer and
/// diverges in the first step of the plate case (of-plugin/stock-solvers.mk).
const REBUILT_SOLVERS: &[&str] = &["interFoam"];

/// A program of the plugin's build: `bin/NAME` of the plugin folder (`$FOAMFIT_PLUGIN_DIR`,
/// which may also name its `lib/`, as [`crate::openfoam::scene::common::find_plugin_library`]
/// accepts; else this source tree's build/of-plugin). The first that exists, else the
/// first candidate.
pub fn plugin_executable(name: &str) -> PathBuf {
    let dir = match std::env::var_os(crate::openfoam::scene::common::PLUGIN_DIR_ENV) {
        Some(d) if !d.is_empty() => PathBuf::from(d),
        _ => Path::new(env!("CARGO_MANIFEST_DIR")).join("build/of-plugin"),
    };
    [dir.join("bin").join(name), dir.join("../bin").join(name)]
        .into_iter()
        .find(|p| p.is_file())
        .unwrap_or_else(|| dir.join("bin").join(name))
}

/// The executable to start for an `application`: the rebuilt stock solver for those in
/// `REBUILT_SOLVERS` ([`plugin_executable`]), the name itself (found on PATH) for all
/// others.
pub fn solver_executable(name: &str) -> Result<String, RunError> {
    if !REBUILT_SOLVERS.contains(&name) {
        return Ok(name.to_string());
    }
    let exe = plugin_executable(name);
    if exe.is_file() {
        Ok(exe.display().to_string())
    } else {
        Err(RunError::OpenFoamMissing(format!(
            "{} does not exist: foamfit runs {name} from its own build of the stock v1912 \
             source because Debian's binary diverges (miscompiled, see \
             of-plugin/stock-solvers.mk); build it with scripts/build-plugin.sh",
            exe.display()
        )))
    }
}

/// Checks that OpenFOAM is usable: `$WM_PROJECT_DIR/etc/controlDict` exists.
pub fn check_openfoam() -> Result<(), RunError> {
    let etc = wm_project_dir().join("etc").join("controlDict");
    if !etc.is_file() {
        return Err(RunError::OpenFoamMissing(format!(
            "{} does not exist (set WM_PROJECT_DIR)",
            etc.display()
        )));
    }
    Ok(())
}

/// The last lines of a log, or from its first `FOAM FATAL` line on (at most 25 lines).
pub fn log_excerpt(log: &Path) -> String {
    let text = fs::read_to_string(log).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    let start = lines
        .iter()
        .position(|l| l.contains("FOAM FATAL"))
        .unwrap_or(lines.len().saturating_sub(15));
    lines[start..]
        .iter()
        .take(25)
        .filter(|l| !l.trim().is_empty())
        .map(|l| format!("    {l}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Runs `cmd` in `case` with stdout and stderr into `log`; each stdout line also goes to
/// `on_line`.
fn run_logged(
    mut cmd: Command,
    tool: &str,
    case: &Path,
    log: &Path,
    mut on_line: impl FnMut(&str),
) -> Result<(), RunError> {
    let file = fs::File::create(log).map_err(io_err(log))?;
    let err_file = file.try_clone().map_err(io_err(log))?;
    // OpenFOAM warns "PWD is not the cwd()" unless PWD names the working directory.
    let abs = fs::canonicalize(case).map_err(io_err(case))?;
    cmd.current_dir(&abs)
        .env("PWD", &abs)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::from(err_file));
    let mut child = cmd.spawn().map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            RunError::OpenFoamMissing(format!("'{tool}' is not on PATH"))
        } else {
            RunError::Io {
                path: PathBuf::from(tool),
                source: e,
            }
        }
    })?;
    // Stops the child when an interrupt is requested (the read loop below blocks).
    let done = Arc::new(AtomicBool::new(false));
    let watcher = {
        let done = done.clone();
        let pid = child.id().to_string();
        std::thread::spawn(move || {
            while !done.load(Ordering::SeqCst) {
                if interrupt_requested() {
                    let _ = Command::new("kill")
                        .args(["-TERM", &pid])
                        .stderr(Stdio::null())
                        .status();
                    return;
                }
                std::thread::sleep(Duration::from_millis(50));
            }
        })
    };
    let result = read_and_wait(&mut child, tool, log, file, &mut on_line);
    done.store(true, Ordering::SeqCst);
    let _ = watcher.join();
    result
}

/// The rest of [`run_logged`]: the child's stdout into the log and `on_line`, its exit.
fn read_and_wait(
    child: &mut std::process::Child,
    tool: &str,
    log: &Path,
    file: fs::File,
    on_line: &mut impl FnMut(&str),
) -> Result<(), RunError> {
    let mut out = std::io::BufWriter::new(file);
    if let Some(stdout) = child.stdout.take() {
        let mut reader = BufReader::new(stdout);
        let mut buf = Vec::new();
        loop {
            buf.clear();
            match reader.read_until(b'\n', &mut buf) {
                Ok(0) => break,
                Ok(_) => {
                    out.write_all(&buf).map_err(io_err(log))?;
                    let line = String::from_utf8_lossy(&buf);
                    on_line(line.trim_end());
                }
                Err(e) => return Err(io_err(log)(e)),
            }
        }
    }
    out.flush().map_err(io_err(log))?;
    drop(out);
    let status = child.wait().map_err(io_err(log))?;
    if !status.success() {
        return Err(RunError::ToolFailed {
            tool: tool.to_string(),
            status: status.to_string(),
            log: log.to_path_buf(),
            excerpt: log_excerpt(log),
        });
    }
    Ok(())
}

/// Removes results of an earlier run (only what OpenFOAM and foamfit produce:
/// [`crate::openfoam::scene::case_dir::clean_run_products`]); returns how many entries were removed.
fn clean(case: &Path) -> Result<usize, RunError> {
    Ok(crate::openfoam::scene::case_dir::clean_run_products(case)?.len())
}

/// A number entry of `controlDict`.
fn control_number(case: &Path, key: &str) -> Result<f64, RunError> {
    let path = case.join("system").join("controlDict");
    read_dict(&path)?
        .body
        .get_f64(key)
        .ok_or_else(|| RunError::Invalid {
            path,
            msg: format!("no numeric '{key}' entry"),
        })
}

/// `numberOfSubdomains` of `system/decomposeParDict`, if readable.
fn subdomains(case: &Path) -> Option<usize> {
    let p = read_dict(&case.join("system").join("decomposeParDict")).ok()?;
    let n = p.body.get_f64("numberOfSubdomains")?;
    (n >= 1.0 && n.fract() == 0.0).then_some(n as usize)
}

/// The solver a case names in its controlDict, the executable that runs it, and the
/// case's end time.
struct Solver {
    name: String,
    executable: String,
    end_time: f64,
}

/// Checks that `case` is a case and OpenFOAM is usable, and finds its solver.
fn find_solver(case: &Path, opts: &RunOptions) -> Result<Solver, RunError> {
    let control = case.join("system").join("controlDict");
    if !control.is_file() {
        return Err(RunError::NotACase(case.to_path_buf()));
    }
    if opts.np == 0 {
        return Err(RunError::Invalid {
            path: case.to_path_buf(),
            msg: "--np must be at least 1".into(),
        });
    }
    check_openfoam()?;
    let parsed = read_dict(&control)?;
    let name = parsed
        .body
        .get_word("application")
        .ok_or_else(|| RunError::Invalid {
            path: control.clone(),
            msg: "no 'application' entry (the solver)".into(),
        })?
        .to_string();
    let executable = solver_executable(&name)?;
    if executable == name && !on_path(&name) {
        return Err(RunError::ApplicationMissing {
            control,
            app: name,
            wm: wm_project_dir(),
        });
    }
    let end_time = control_number(case, "endTime")?;
    Ok(Solver {
        name,
        executable,
        end_time,
    })
}

/// The run record of one run of `case` ([`crate::openfoam::run::record`]), kept up to date as the
/// run goes.
struct Recorder<'a> {
    case: &'a Path,
    path: PathBuf,
    record: RunRecord,
}

impl<'a> Recorder<'a> {
    fn new(case: &'a Path, solver: &Solver, np: usize) -> Self {
        Recorder {
            case,
            path: case.join(crate::openfoam::run::record::RUN_RECORD),
            record: RunRecord {
                status: RunStatus::Running,
                solver: solver.name.clone(),
                np,
                end_time: solver.end_time,
                last_time: None,
                message: None,
            },
        }
    }

    fn write(&self) -> Result<(), RunError> {
        self.record.write(self.case).map_err(io_err(&self.path))
    }

    /// Records that the run was interrupted during `tool` (at solver time `time`) and
    /// returns the error that says so.
    fn interrupted(&mut self, tool: &str, time: Option<f64>) -> RunError {
        let end = self.record.end_time;
        self.record.status = RunStatus::Interrupted;
        self.record.last_time = time;
        self.record.message = Some(format!(
            "interrupted {}during {tool} (endTime {end} s)",
            time.map(|t| format!("at t = {t} s ")).unwrap_or_default()
        ));
        if let Err(e) = self.write() {
            return e;
        }
        RunError::Interrupted {
            tool: tool.to_string(),
            time,
            end,
            record: self.path.clone(),
        }
    }

    /// Records that the solver failed with `error` (at solver time `time`).
    fn failed(&mut self, time: Option<f64>, error: &RunError) -> Result<(), RunError> {
        self.record.status = RunStatus::Failed;
        self.record.last_time = time;
        self.record.message = Some(crate::numerics::limits::quote(&format!(
            "{} failed{}: {}",
            self.record.solver,
            time.map(|t| format!(" at t = {t} s")).unwrap_or_default(),
            error.to_string().lines().next().unwrap_or("")
        )));
        self.write()
    }
}

/// Runs a tool other than the solver in `case` (`progress` is told) with its output in
/// `log.<log_name>`, appended to `logs`.
fn run_tool(
    case: &Path,
    recorder: &mut Recorder<'_>,
    logs: &mut Vec<PathBuf>,
    progress: &mut impl FnMut(Progress),
    tool: &str,
    args: &[&str],
    log_name: &str,
) -> Result<(), RunError> {
    progress(Progress::Tool(tool.to_string()));
    let log = case.join(format!("log.{log_name}"));
    let mut cmd = openfoam_command(tool);
    cmd.args(args);
    let r = run_logged(cmd, tool, case, &log, |_| {});
    if interrupt_requested() {
        return Err(recorder.interrupted(tool, recorder.record.last_time));
    }
    r?;
    logs.push(log);
    Ok(())
}

/// What the solver's log said as it ran: its time steps, `ExecutionTime` lines, and how
/// often each `fiberOrientation` object executed.
struct SolverLog {
    steps: usize,
    last_time: Option<f64>,
    exec_times: Vec<f64>,
    executions: Vec<usize>,
    /// The line each fiberOrientation object prints when it executes.
    prefixes: Vec<String>,
}

impl SolverLog {
    fn new(fiber_objects: &[FiberObject]) -> Self {
        SolverLog {
            steps: 0,
            last_time: None,
            exec_times: Vec::new(),
            executions: vec![0; fiber_objects.len()],
            prefixes: fiber_objects
                .iter()
                .map(|fo| format!("fiberOrientation {} execute:", fo.name))
                .collect(),
        }
    }

    /// Takes in one line of the log; the new time when the line starts a time step.
    fn observe(&mut self, line: &str) -> Option<f64> {
        if let Some(t) = line
            .strip_prefix("Time = ")
            .and_then(|s| s.trim().parse::<f64>().ok())
        {
            self.steps += 1;
            self.last_time = Some(t);
            return Some(t);
        }
        if let Some(rest) = line.strip_prefix("ExecutionTime = ") {
            if let Some(x) = rest
                .split_whitespace()
                .next()
                .and_then(|s| s.parse::<f64>().ok())
            {
                self.exec_times.push(x);
            }
        } else if let Some(k) = self
            .prefixes
            .iter()
            .position(|p| line.starts_with(p.as_str()))
        {
            self.executions[k] += 1;
        }
        None
    }

    /// CPU time per step ([`RunSummary::cpu_per_step`]). Step k's ExecutionTime line
    /// follows its runTime.write(); the function objects of step k run in the time loop's
    /// runTime.run() before step k + 1, so the difference of consecutive lines is one step
    /// with one execution of each function object.
    fn cpu_per_step(&self) -> Option<f64> {
        let e = &self.exec_times;
        match e.len() {
            0 | 1 => None,
            2 => Some(e[1] - e[0]),
            n => Some((e[n - 2] - e[0]) / (n - 2) as f64),
        }
    }

    /// Fails unless every fiberOrientation object executed at every step.
    fn check_function_objects(
        &self,
        fiber_objects: &[FiberObject],
        log: &Path,
    ) -> Result<(), RunError> {
        for (fo, &n) in fiber_objects.iter().zip(&self.executions) {
            if n != self.steps || self.steps == 0 {
                return Err(RunError::FunctionObjectNotRun {
                    log: log.to_path_buf(),
                    name: fo.name.clone(),
                    expected: self.steps,
                    found: n,
                });
            }
        }
        Ok(())
    }
}

/// The solver's command: serial, or `mpirun -np N ... -parallel` (oversubscribed when N
/// exceeds the cores).
fn solver_command(solver: &Solver, np: usize) -> (Command, String) {
    if np == 1 {
        return (openfoam_command(&solver.executable), solver.name.clone());
    }
    let mut c = openfoam_command("mpirun");
    c.arg("-np").arg(np.to_string());
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    if np > cores {
        c.arg("--oversubscribe");
    }
    c.arg(&solver.executable).arg("-parallel");
    (c, format!("mpirun -np {np} {} -parallel", solver.name))
}

/// Runs the solver with progress from its "Time = " lines; its log is `log.<solver>`.
fn run_solver(
    case: &Path,
    solver: &Solver,
    np: usize,
    fiber_objects: &[FiberObject],
    recorder: &mut Recorder<'_>,
    progress: &mut impl FnMut(Progress),
) -> Result<(SolverLog, PathBuf, Duration), RunError> {
    progress(Progress::Tool(solver.name.clone()));
    let log = case.join(format!("log.{}", solver.name));
    let (cmd, tool_name) = solver_command(solver, np);
    let mut seen = SolverLog::new(fiber_objects);
    let start = Instant::now();
    recorder.write()?;
    let end = solver.end_time;
    let solved = run_logged(cmd, &tool_name, case, &log, |line| {
        if let Some(t) = seen.observe(line) {
            progress(Progress::Time { t, end });
        }
    });
    let solver_wall = start.elapsed();
    if interrupt_requested() {
        return Err(recorder.interrupted(&solver.name, seen.last_time));
    }
    recorder.record.last_time = seen.last_time;
    // A library that did not load explains a failure too (e.g. an unknown fvOption type).
    if let Err(e) = check_log(&log).and(solved) {
        recorder.failed(seen.last_time, &e)?;
        return Err(e);
    }
    Ok((seen, log, solver_wall))
}

/// The time directories after 0, each checked to hold every fiberOrientation object's
/// field.
fn written_times(case: &Path, fiber_objects: &[FiberObject]) -> Result<Vec<String>, RunError> {
    let mut write_times = Vec::new();
    for (_, name) in times_after_zero(case)? {
        let dir = case.join(&name);
        for fo in fiber_objects {
            let f = dir.join(&fo.field);
            let gz = dir.join(format!("{}.gz", fo.field));
            if !(f.is_file() || gz.is_file()) {
                return Err(RunError::FieldNotWritten {
                    case: case.to_path_buf(),
                    field: fo.field.clone(),
                    time: name.clone(),
                });
            }
        }
        write_times.push(name);
    }
    if write_times.is_empty() && !fiber_objects.is_empty() {
        return Err(RunError::FieldNotWritten {
            case: case.to_path_buf(),
            field: fiber_objects[0].field.clone(),
            time: "any time (no time directory after 0)".into(),
        });
    }
    Ok(write_times)
}

/// Runs the case in `case` (see the module documentation); `progress` is told about
/// each tool and each solver time step.
pub fn run_case(
    case: &Path,
    opts: &RunOptions,
    mut progress: impl FnMut(Progress),
) -> Result<RunSummary, RunError> {
    let solver = find_solver(case, opts)?;
    let fiber_objects = read_fiber_objects(case)?;
    let removed = if opts.clean { clean(case)? } else { 0 };
    let mut recorder = Recorder::new(case, &solver, opts.np);
    let mut logs = Vec::new();
    let (r, l, p) = (&mut recorder, &mut logs, &mut progress);
    run_tool(case, r, l, p, "blockMesh", &[], "blockMesh")?;
    let centres = ["-func", "writeCellCentres", "-time", "0"];
    run_tool(case, r, l, p, "postProcess", &centres, "writeCellCentres")?;
    if opts.np > 1 {
        if subdomains(case) != Some(opts.np) {
            let d = case.join("system").join("decomposeParDict");
            crate::openfoam::scene::case_files::decompose_par_dict(opts.np).write(&d)?;
        }
        run_tool(case, r, l, p, "decomposePar", &["-force"], "decomposePar")?;
    }
    let (seen, log, solver_wall) = run_solver(
        case,
        &solver,
        opts.np,
        &fiber_objects,
        &mut recorder,
        &mut progress,
    )?;
    logs.push(log.clone());
    if opts.np > 1 {
        let (r, l, p) = (&mut recorder, &mut logs, &mut progress);
        run_tool(case, r, l, p, "reconstructPar", &[], "reconstructPar")?;
    }
    seen.check_function_objects(&fiber_objects, &log)?;
    let write_times = written_times(case, &fiber_objects)?;
    recorder.record.status = RunStatus::Finished;
    recorder.write()?;
    Ok(RunSummary {
        solver: solver.name,
        np: opts.np,
        steps: seen.steps,
        solver_wall,
        cpu_per_step: seen.cpu_per_step(),
        execution_time: seen.exec_times.last().copied(),
        function_objects: fiber_objects.into_iter().zip(seen.executions).collect(),
        write_times,
        removed,
        logs,
    })
}

/// Fails on the warnings of a library or function object that did not load.
pub fn check_log(log: &Path) -> Result<(), RunError> {
    let text = fs::read_to_string(log).map_err(io_err(log))?;
    let lines: Vec<&str> = text.lines().collect();
    for (i, l) in lines.iter().enumerate() {
        if LOAD_FAILURES.iter().any(|p| l.contains(p)) {
            // The warning and the line after it (the reason, e.g. dlopen's message).
            let mut line = l.trim().to_string();
            if let Some(next) = lines.get(i + 1).map(|s| s.trim()).filter(|s| !s.is_empty()) {
                line.push_str(": ");
                line.push_str(next);
            }
            return Err(RunError::PluginNotLoaded {
                log: log.to_path_buf(),
                line,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn load_failures_are_found() {
        let dir = tempfile::tempdir().unwrap();
        let log = dir.path().join("log.pimpleFoam");
        fs::write(&log, "Create time\n\n--> FOAM Warning : \n    From function x\n    Could not load \"/x/lib.so\"\n/x/lib.so: cannot open shared object file\n").unwrap();
        let e = check_log(&log).unwrap_err().to_string();
        assert!(e.contains("cannot open shared object"), "{e}");
        fs::write(&log, "Time = 0.1\nExecutionTime = 0.1 s\n").unwrap();
        assert!(check_log(&log).is_ok());
    }

    #[test]
    fn excerpt_starts_at_fatal() {
        let dir = tempfile::tempdir().unwrap();
        let log = dir.path().join("log");
        fs::write(&log, "a\nb\n--> FOAM FATAL ERROR:\nbad thing\n").unwrap();
        let e = log_excerpt(&log);
        assert!(e.starts_with("    --> FOAM FATAL ERROR:") && e.contains("bad thing"));
    }
}
