//! The non-isothermal, curing parts of the plugin through OpenFOAM for real, against
//! foamfit's Rust models (`foamfit::numerics::thermoset`):
//!
//! * (a) `thermosetEnergy` in a closed adiabatic box at rest (pimpleFoam, U = 0, uniform T
//!   and cure): the cure and temperature histories against an independent fine RK4 of the
//!   coupled ODE `dc/dt = R(T, c)`, `dT/dt = heatOfReaction R / cp`, at dt and dt/2
//!   (first-order convergence), and against explicit Euler at the same dt (roundoff);
//! * (a') the same with interFoam and a melt / air / mixed phase fraction: the source acts
//!   only in the melt, the mixture rho cp weights the exotherm;
//! * (b) the `castroMacosko` viscosityModel in a pimpleFoam Couette flow with prescribed,
//!   non-uniform T and cure: the written `nuMatrix` against `CastroMacosko::eta` cell by
//!   cell (rel. 1e-10) and the written `nu` equal to `implicitFactor nuMatrix`;
//! * (c) the `anisotropicViscosity` fvOption with `nuField` set to a uniform field equal to
//!   the constant `nu`: the same U as the constant mode (to 1e-12).
//!
//! The cases are tiny (8 or 32 cells) and are written by the tests into temporary
//! folders. The plugin's dictionaries are the contract types of `foamfit::openfoam::plugin`
//! (`ThermosetEnergy`, `CastroMacoskoDict`, `AnisotropicViscosity`), as the case writers
//! use them; where a test exercises a mode of the plugin that those writers do not write
//! (the constant `nu` of thermosetEnergy, castroMacosko's `rho` from the phase), the
//! deviation is made on the typed dictionary, in one visible step. Finding OpenFOAM and the plugin as `tests/plugin_rates.rs`: with `CI=true` (or
//! `1`/`yes`) the plugin must be built (`scripts/build-plugin.sh` before `cargo test`) and
//! a missing OpenFOAM fails the tests; locally `scripts/build-plugin.sh` is run first (an
//! incremental no-op when nothing changed) and without OpenFOAM the tests are skipped with
//! a message. `FOAMFIT_PLUGIN_DIR` overrides the plugin folder (default
//! `<repo>/build/of-plugin`).

mod common;

use common::{openfoam_ready, plugin_library};
use foamfit::numerics::material::ViscosityForm;
use foamfit::numerics::thermoset::{CastroMacosko, KamalSourour};
use foamfit::openfoam::format::dict::{Dict, FoamFileWriter, Value};
use foamfit::openfoam::plugin::{
    AnisotropicViscosity, CastroMacoskoDict, MatrixViscosity, PhaseThermal, ThermosetEnergy,
};
use foamfit::openfoam::run::{openfoam_command, solver_executable};
use foamfit::openfoam::{read_scalar_field, read_tensor_field, read_vector_field};
use std::fs;
use std::path::Path;

// ---------------------------------------------------------------------------------------
// Case writing and running

/// Writes `body` (dictionary text) as the OpenFOAM file `rel` of `dir` ([`write_dict`]).
fn write(dir: &Path, rel: &str, class: &str, body: &str) {
    write_dict(dir, rel, class, Dict::new().raw(body.trim_end()));
}

/// Writes `body` as the OpenFOAM file `rel` of `dir`, with the header and layout of
/// foamfit's own writer (`FoamFileWriter`, as the case writers use it).
fn write_dict(dir: &Path, rel: &str, class: &str, body: Dict) {
    let rel = Path::new(rel);
    let object = rel.file_name().unwrap().to_str().unwrap();
    let mut file = FoamFileWriter::new(class, object).body(body);
    if let Some(location) = rel
        .parent()
        .and_then(Path::to_str)
        .filter(|l| !l.is_empty())
    {
        file = file.location(location);
    }
    let path = dir.join(rel);
    fs::create_dir_all(path.parent().unwrap()).unwrap();
    file.write(&path).unwrap();
}

/// A field file's body: `dimensions`, `internalField` and the boundary block `boundary`
/// (text).
fn field(dims: &str, internal: Value, boundary: &str) -> Dict {
    Dict::new()
        .entry("dimensions", Value::Raw(dims.into()))
        .entry("internalField", internal)
        .sub("boundaryField", Dict::new().raw(boundary))
}

/// A volScalarField's body with the given cell values (or one uniform value).
fn scalar_field(dims: &str, values: &[f64], boundary: &str) -> Dict {
    let internal = if values.len() == 1 {
        Value::uniform(values)
    } else {
        Value::nonuniform_scalar(values)
    };
    field(dims, internal, boundary)
}

/// Runs an OpenFOAM application in `dir`; panics with the log's tail when it fails or
/// warns (a plugin that does not load only warns). Returns the log.
fn run(dir: &Path, app: &str, args: &[&str]) -> String {
    let (ok, log) = launch(dir, app, args, &[]);
    let tail: String = {
        let lines: Vec<&str> = log.lines().collect();
        lines[lines.len().saturating_sub(40)..].join("\n")
    };
    assert!(ok, "{app} failed in {}:\n{tail}", dir.display());
    let warnings: Vec<String> = log
        .lines()
        .enumerate()
        .filter(|(_, l)| {
            let l = l.to_ascii_lowercase();
            l.contains("warning") || l.contains("could not load")
        })
        .map(|(i, _)| log.lines().skip(i).take(4).collect::<Vec<_>>().join("\n"))
        .collect();
    assert!(
        warnings.is_empty(),
        "{app} warned in {}:\n{}\n...\n{tail}",
        dir.display(),
        warnings.join("\n")
    );
    log
}

/// Runs an OpenFOAM application in `dir`: whether it succeeded, and its log (also
/// written to `log.<app>`).
fn launch(dir: &Path, app: &str, args: &[&str], envs: &[(&str, &str)]) -> (bool, String) {
    // The solver foamfit itself would start (the rebuilt interFoam, see
    // `solver_executable`), in `foamfit run`'s environment.
    let exe = solver_executable(app).unwrap_or_else(|e| panic!("{e}"));
    let out = openfoam_command(&exe)
        .args(args)
        .current_dir(dir)
        .env("PWD", dir)
        .envs(envs.iter().copied())
        .output()
        .unwrap_or_else(|e| panic!("cannot run {exe}: {e}"));
    let log = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    fs::write(dir.join(format!("log.{app}")), &log).unwrap();
    (out.status.success(), log)
}

/// The plugin library as foamfit finds it, as `libs` names it (absolute).
fn lib() -> String {
    plugin_library().display().to_string()
}

/// The controlDict of `app`: the plugin loaded, the run from 0 to `end` in steps of
/// `dt`, written as `write` says (e.g. `writeControl runTime; writeInterval 2;`), with
/// the function objects `functions`.
fn control_dict(app: &str, end: f64, dt: f64, write: &str, functions: Dict) -> Dict {
    Dict::new()
        .raw(format!(
            "application {app};\nlibs (\"{}\");\nstartFrom startTime;\nstartTime 0;\n\
             stopAt endTime;\nwriteFormat ascii;\nwritePrecision 17;\nwriteCompression off;\n\
             timeFormat general;\ntimePrecision 8;\nrunTimeModifiable false;\n\
             endTime {end:?};\ndeltaT {dt:?};\n{write}",
            lib()
        ))
        .sub("functions", functions)
}

/// The `thermosetEnergy` function object `energy` under the name `thermoset`.
fn thermoset(energy: Dict) -> Dict {
    Dict::new().sub("thermoset", energy)
}

/// `energy` with the plugin's constant matrix viscosity `nu` instead of the field
/// `nuMatrix` (a mode of the plugin foamfit's writers do not use).
fn constant_nu(energy: &ThermosetEnergy, nu: f64) -> Dict {
    energy
        .to_dict()
        .before("nuMatrix", Dict::new().entry("nu", nu))
        .without("nuMatrix")
}

/// `constant/fvOptions` with the anisotropicViscosity option `option`.
fn fv_options(dir: &Path, option: &AnisotropicViscosity) {
    write_dict(
        dir,
        "constant/fvOptions",
        "dictionary",
        Dict::new().sub("fiberViscosity", option.to_dict()),
    );
}

/// The fiber suspension of the anisotropicViscosity tests (phi 0.1, r = 22.16) with the
/// matrix viscosity `matrix`.
fn suspension(
    matrix: MatrixViscosity,
    form: ViscosityForm,
    phase: Option<&str>,
) -> AnisotropicViscosity {
    AnisotropicViscosity {
        fields: vec!["U".into()],
        a: "A".into(),
        volume_fraction: 0.1,
        aspect_ratio: 22.16,
        phase: phase.map(str::to_string),
        matrix,
        viscosity_form: form,
    }
}

fn turbulence_laminar(dir: &Path) {
    write(
        dir,
        "constant/turbulenceProperties",
        "dictionary",
        "simulationType laminar;\n",
    );
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

// ---------------------------------------------------------------------------------------
// (a) adiabatic box

/// The cure kinetics of the box tests (the activation energies of the material file are
/// replaced by lower ones, so that the cure runs from 0 to 0.8 within 20 s at 450 K).
fn box_kinetics() -> KamalSourour {
    KamalSourour {
        a1: 1.0e5,
        e1: 6.0e4,
        a2: 1.0e6,
        e2: 6.0e4,
        m: 1.0,
        n: 1.5,
        heat_of_reaction: 1.0e5,
    }
}

const RHO_MELT: f64 = 1270.0;
const CP_MELT: f64 = 1500.0;
const RHO_AIR: f64 = 1.2;
const CP_AIR: f64 = 1006.0;
const T0: f64 = 450.0;
const T_END: f64 = 20.0;
const WRITE_EVERY: f64 = 2.0;

/// No cure (the kinetics switched off).
const NO_CURE: KamalSourour = KamalSourour {
    a1: 0.0,
    e1: 0.0,
    a2: 0.0,
    e2: 0.0,
    m: 1.0,
    n: 1.0,
    heat_of_reaction: 0.0,
};

/// The thermosetEnergy of the tests in a single-phase case: the melt (`lambda`), the
/// kinetics `cure`, viscous heating, no implicit factor of its own.
fn melt_energy(lambda: f64, cure: KamalSourour) -> ThermosetEnergy {
    ThermosetEnergy {
        libs: vec![lib()],
        phase: None,
        implicit_factor: None,
        viscous_heating: true,
        melt: PhaseThermal {
            rho: RHO_MELT,
            cp: CP_MELT,
            lambda,
        },
        air: None,
        cure,
    }
}

/// The adiabatic ODE right-hand side `(dc/dt, dT/dt)` for the melt fraction `alpha`:
/// `dc/dt = alpha R`, `rhoCp dT/dt = alpha rho_melt dH R` with the mixture rhoCp.
fn box_rhs(k: &KamalSourour, alpha: f64, c: f64, t: f64) -> (f64, f64) {
    let r = alpha * k.rate(t, c);
    let rho_cp = alpha * RHO_MELT * CP_MELT + (1.0 - alpha) * RHO_AIR * CP_AIR;
    (
        r,
        alpha * RHO_MELT * k.heat_of_reaction * k.rate(t, c) / rho_cp,
    )
}

/// Classical RK4 of the box ODE with step `dt`; `(c, T)` at the multiples of
/// `WRITE_EVERY` up to `T_END` (not at 0).
fn rk4(k: &KamalSourour, alpha: f64, dt: f64) -> Vec<(f64, f64)> {
    let n_per_write = (WRITE_EVERY / dt).round() as usize;
    let n_writes = (T_END / WRITE_EVERY).round() as usize;
    let (mut c, mut t) = (0.0, T0);
    let mut out = Vec::new();
    for _ in 0..n_writes {
        for _ in 0..n_per_write {
            let (a1, b1) = box_rhs(k, alpha, c, t);
            let (a2, b2) = box_rhs(k, alpha, c + 0.5 * dt * a1, t + 0.5 * dt * b1);
            let (a3, b3) = box_rhs(k, alpha, c + 0.5 * dt * a2, t + 0.5 * dt * b2);
            let (a4, b4) = box_rhs(k, alpha, c + dt * a3, t + dt * b3);
            c += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            t += dt / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
        }
        out.push((c, t));
    }
    out
}

/// Explicit Euler of the box ODE at `dt` (what the function object does at U = 0).
fn euler(k: &KamalSourour, alpha: f64, dt: f64) -> Vec<(f64, f64)> {
    let n_per_write = (WRITE_EVERY / dt).round() as usize;
    let n_writes = (T_END / WRITE_EVERY).round() as usize;
    let (mut c, mut t) = (0.0, T0);
    let mut out = Vec::new();
    for _ in 0..n_writes {
        for _ in 0..n_per_write {
            let (dc, dtemp) = box_rhs(k, alpha, c, t);
            c += dt * dc;
            t += dt * dtemp;
        }
        out.push((c, t));
    }
    out
}

/// The write times `2, 4, ..., 20` as OpenFOAM names them.
fn write_times() -> Vec<String> {
    let n = (T_END / WRITE_EVERY).round() as usize;
    (1..=n)
        .map(|i| format!("{}", i as f64 * WRITE_EVERY))
        .collect()
}

fn box_mesh(dir: &Path, n: usize) {
    write(
        dir,
        "system/blockMeshDict",
        "dictionary",
        &format!(
            "scale 0.01;\nvertices ((0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) \
             (0 1 1));\nblocks (hex (0 1 2 3 4 5 6 7) ({n} {n} {n}) simpleGrading (1 1 1));\n\
             boundary (walls {{ type wall; faces ((0 4 7 3) (2 6 5 1) (1 5 4 0) (3 7 6 2) \
             (0 3 2 1) (4 5 6 7)); }});\n"
        ),
    );
}

/// The box's controlDict (run to `end`, written every `every` s, with `energy`), schemes
/// (`extra_div` added), laminar, and 0/T, 0/cure, 0/U at rest.
fn box_common(
    dir: &Path,
    app: &str,
    (dt, end, every): (f64, f64, f64),
    energy: Dict,
    extra_div: &str,
) {
    write_dict(
        dir,
        "system/controlDict",
        "dictionary",
        control_dict(
            app,
            end,
            dt,
            &format!(
                "adjustTimeStep no;\nmaxCo 1;\nmaxAlphaCo 1;\nmaxDeltaT 1;\n\
                 writeControl runTime;\nwriteInterval {every:?};\npurgeWrite 0;\n"
            ),
            thermoset(energy),
        ),
    );
    write(
        dir,
        "system/fvSchemes",
        "dictionary",
        &format!(
            "ddtSchemes {{ default Euler; }}\ngradSchemes {{ default Gauss linear; }}\n\
             divSchemes {{ default none; div(phi,T) Gauss upwind; div(phi,cure) Gauss upwind; \
             {extra_div} }}\nlaplacianSchemes {{ default Gauss linear corrected; }}\n\
             interpolationSchemes {{ default linear; }}\nsnGradSchemes {{ default corrected; }}\n"
        ),
    );
    turbulence_laminar(dir);
    let zg = "    walls { type zeroGradient; }";
    write_dict(
        dir,
        "0/T",
        "volScalarField",
        scalar_field("[0 0 0 1 0 0 0]", &[T0], zg),
    );
    write_dict(
        dir,
        "0/cure",
        "volScalarField",
        scalar_field("[0 0 0 0 0 0 0]", &[0.0], zg),
    );
    write(
        dir,
        "0/U",
        "volVectorField",
        "dimensions [0 1 -1 0 0 0 0];\ninternalField uniform (0 0 0);\n\
         boundaryField { walls { type noSlip; } }\n",
    );
}

/// The run of the box tests with step `dt`: to `T_END`, written every `WRITE_EVERY`.
fn box_times(dt: f64) -> (f64, f64, f64) {
    (dt, T_END, WRITE_EVERY)
}

/// The thermosetEnergy of the pimpleFoam box: the melt conducts, `box_kinetics`.
fn pimple_box_energy() -> ThermosetEnergy {
    melt_energy(0.5, box_kinetics())
}

/// pimpleFoam box at rest; returns the log.
fn run_pimple_box(dir: &Path, dt: f64) -> String {
    setup_pimple_box(dir, dt, &pimple_box_energy());
    run(dir, "blockMesh", &[]);
    run(dir, "pimpleFoam", &[])
}

/// Writes the pimpleFoam box at rest with `energy` (and the constant matrix viscosity
/// 1e-3 m2/s).
fn setup_pimple_box(dir: &Path, dt: f64, energy: &ThermosetEnergy) {
    box_mesh(dir, 2);
    box_common(
        dir,
        "pimpleFoam",
        box_times(dt),
        constant_nu(energy, 1e-3),
        "div(phi,U) Gauss linear; div((nuEff*dev2(T(grad(U))))) Gauss linear;",
    );
    write(
        dir,
        "system/fvSolution",
        "dictionary",
        "solvers\n{\n    p { solver PCG; preconditioner DIC; tolerance 1e-12; relTol 0; }\n\
         pFinal { $p; }\n    \"U.*\" { solver PBiCGStab; preconditioner DILU; tolerance 1e-12; \
         relTol 0; }\n    \"(T|cure)\" { solver PBiCGStab; preconditioner DILU; tolerance 1e-14; \
         relTol 0; }\n}\nPIMPLE { momentumPredictor no; nOuterCorrectors 1; nCorrectors 1; \
         nNonOrthogonalCorrectors 0; pRefCell 0; pRefValue 0; }\n",
    );
    write(
        dir,
        "constant/transportProperties",
        "dictionary",
        "transportModel Newtonian;\nnu 1e-3;\n",
    );
    write_dict(
        dir,
        "0/p",
        "volScalarField",
        scalar_field(
            "[0 2 -2 0 0 0 0]",
            &[0.0],
            "    walls { type zeroGradient; }",
        ),
    );
}

/// `(c, T)` of every cell at each write time.
fn box_history(dir: &Path) -> Vec<Vec<(f64, f64)>> {
    write_times()
        .iter()
        .map(|t| {
            let c = read_scalar_field(&dir.join(t).join("cure"))
                .unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
            let temp = read_scalar_field(&dir.join(t).join("T")).unwrap();
            c.into_iter().zip(temp).collect()
        })
        .collect()
}

/// Max over the write times of |c - c_ref| and |T - T_ref| for the cells `cells`.
fn max_errors(of: &[Vec<(f64, f64)>], reference: &[(f64, f64)], cells: &[usize]) -> (f64, f64) {
    let (mut ec, mut et) = (0.0f64, 0.0f64);
    for (row, &(c, t)) in of.iter().zip(reference) {
        for &i in cells {
            ec = ec.max((row[i].0 - c).abs());
            et = et.max((row[i].1 - t).abs());
        }
    }
    (ec, et)
}

#[test]
fn adiabatic_box_follows_the_cure_ode() {
    if !openfoam_ready("thermal plugin", "adiabatic_box_follows_the_cure_ode") {
        return;
    }
    let k = box_kinetics();
    // Reference: RK4 at dt 1e-3 (its own error, measured against dt 5e-4 below, is 1e-12
    // and below, far under the Euler errors compared with it).
    let reference = rk4(&k, 1.0, 1e-3);
    let finer = rk4(&k, 1.0, 5e-4);
    let finer: Vec<Vec<(f64, f64)>> = finer.into_iter().map(|x| vec![x]).collect();
    let (rc, rt) = max_errors(&finer, &reference, &[0]);
    assert!(
        rc < 1e-11 && rt < 1e-9,
        "RK4 reference not converged: {rc:e} {rt:e}"
    );
    let (c_end, t_end) = *reference.last().unwrap();
    println!("RK4 reference at t = {T_END}: cure {c_end:.9}, T {t_end:.6} K");
    assert!(
        c_end > 0.7 && t_end > T0 + 45.0,
        "the case must cure: {c_end} {t_end}"
    );

    let cells: Vec<usize> = (0..8).collect();
    let mut runs = Vec::new();
    for dt in [0.1, 0.05] {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let log = run_pimple_box(dir, dt);
        let steps = (T_END / dt).round() as usize;
        let n_log = log
            .lines()
            .filter(|l| l.starts_with("thermosetEnergy thermoset execute: T: min = "))
            .count();
        assert_eq!(n_log, steps, "one log line per time step");
        let hist = box_history(dir);

        // Uniform state stays uniform (to the linear solver's tolerance)
        for row in &hist {
            for &(c, t) in row {
                assert!((c - row[0].0).abs() < 1e-12 && (t - row[0].1).abs() < 1e-9);
            }
        }
        // Adiabatic: T - T0 = dH/cp cure (the exotherm is dH/cp times the cure increment
        // in every step)
        for row in &hist {
            for &(c, t) in row {
                let balance = t - T0 - k.heat_of_reaction / CP_MELT * c;
                assert!(balance.abs() < 1e-9, "energy balance off by {balance:e} K");
            }
        }
        // At U = 0 the update is explicit Euler of the same ODE: roundoff
        let (ec, et) = max_errors(&hist, &euler(&k, 1.0, dt), &cells);
        println!("dt {dt}: OpenFOAM vs Rust explicit Euler: |dc| {ec:.2e}, |dT| {et:.2e} K");
        assert!(ec < 1e-10 && et < 1e-8, "dt {dt}: {ec:e} {et:e}");

        let (ec, et) = max_errors(&hist, &reference, &cells);
        println!("dt {dt}: OpenFOAM vs RK4 reference: max |dc| {ec:.4e}, max |dT| {et:.4e} K");
        runs.push((dt, ec, et, hist));
    }
    // The tolerance follows from the time step: explicit Euler's global error is C dt.
    // Halving dt must halve it (ratio within [1.8, 2.2]); C is bounded by 0.1 for the cure
    // and 0.1 dH/cp for T (measured: 0.067 and 4.5 K/s = 0.067 dH/cp); and the
    // Richardson extrapolation 2 y(dt/2) - y(dt) removes the first-order term, leaving
    // under 10 % of the error at dt/2.
    let (dt1, ec1, et1, ref h1) = runs[0];
    let (_, ec2, et2, ref h2) = runs[1];
    let (qc, qt) = (ec1 / ec2, et1 / et2);
    println!("error ratio dt/(dt/2): cure {qc:.4}, T {qt:.4}");
    assert!((1.8..2.2).contains(&qc), "cure error ratio {qc}");
    assert!((1.8..2.2).contains(&qt), "T error ratio {qt}");
    assert!(ec1 < 0.1 * dt1, "cure error {ec1} at dt {dt1}");
    assert!(
        et1 < 0.1 * dt1 * k.heat_of_reaction / CP_MELT,
        "T error {et1}"
    );
    let richardson: Vec<Vec<(f64, f64)>> = h1
        .iter()
        .zip(h2)
        .map(|(r1, r2)| {
            r1.iter()
                .zip(r2)
                .map(|(a, b)| (2.0 * b.0 - a.0, 2.0 * b.1 - a.1))
                .collect()
        })
        .collect();
    let (rc, rt) = max_errors(&richardson, &reference, &cells);
    println!("Richardson 2 y(dt/2) - y(dt) vs RK4: |dc| {rc:.3e}, |dT| {rt:.3e} K");
    assert!(rc < 0.1 * ec2 && rt < 0.1 * et2, "{rc:e} {rt:e}");
}

/// Melt fractions of the 8 cells of the interFoam box.
const BOX_ALPHA: [f64; 8] = [1.0, 1.0, 1.0, 0.5, 0.0, 0.0, 0.25, 0.0];

/// The thermosetEnergy of the interFoam box: melt and air, no conduction (the cells are
/// independent ODEs with their own phase fraction), `box_kinetics`.
fn vof_box_energy() -> ThermosetEnergy {
    ThermosetEnergy {
        phase: Some("alpha.melt".into()),
        air: Some(PhaseThermal {
            rho: RHO_AIR,
            cp: CP_AIR,
            lambda: 0.0,
        }),
        ..melt_energy(0.0, box_kinetics())
    }
}

/// The melt's Newtonian transport model entries (nu 1e-3 m2/s).
fn newtonian_melt() -> Dict {
    Dict::new()
        .entry("transportModel", Value::word("Newtonian"))
        .entry("nu", 1e-3)
}

/// Writes the interFoam box at rest with the melt fractions `BOX_ALPHA`, run as `times`
/// says (`box_times`): `melt` is the melt's transport model entries, `energy` the
/// thermosetEnergy function object.
fn setup_vof_box(dir: &Path, times: (f64, f64, f64), melt: Dict, energy: Dict) {
    box_mesh(dir, 2);
    box_common(
        dir,
        "interFoam",
        times,
        energy,
        "div(rhoPhi,U) Gauss linear; div(phi,alpha) Gauss vanLeer; div(phirb,alpha) Gauss linear; \
         div(((rho*nuEff)*dev2(T(grad(U))))) Gauss linear; div(tauFiber) Gauss linear;",
    );
    write(
        dir,
        "system/fvSolution",
        "dictionary",
        "solvers\n{\n    \"alpha.melt.*\" { nAlphaCorr 1; nAlphaSubCycles 1; cAlpha 1; \
         MULESCorr no; nLimiterIter 3; solver smoothSolver; smoother symGaussSeidel; \
         tolerance 1e-12; relTol 0; }\n    \"pcorr.*\" { solver PCG; preconditioner DIC; \
         tolerance 1e-12; relTol 0; }\n    p_rgh { solver PCG; preconditioner DIC; \
         tolerance 1e-12; relTol 0; }\n    p_rghFinal { $p_rgh; }\n    \"(U|UFinal)\" { \
         solver smoothSolver; smoother symGaussSeidel; tolerance 1e-12; relTol 0; }\n    \
         \"(T|cure)\" { solver PBiCGStab; preconditioner DILU; tolerance 1e-14; relTol 0; }\n}\n\
         PIMPLE { momentumPredictor no; nOuterCorrectors 1; nCorrectors 1; \
         nNonOrthogonalCorrectors 0; pRefCell 0; pRefValue 0; }\n",
    );
    write_dict(
        dir,
        "constant/transportProperties",
        "dictionary",
        Dict::new()
            .raw("phases (melt air);")
            .sub("melt", melt.entry("rho", RHO_MELT))
            .raw(format!(
                "air {{ transportModel Newtonian; nu 1.48e-5; rho {RHO_AIR:?}; }}\nsigma 0;"
            )),
    );
    write(
        dir,
        "constant/g",
        "uniformDimensionedVectorField",
        "dimensions [0 1 -2 0 0 0 0];\nvalue (0 0 0);\n",
    );
    let zg = "    walls { type zeroGradient; }";
    write_dict(
        dir,
        "0/alpha.melt",
        "volScalarField",
        scalar_field("[0 0 0 0 0 0 0]", &BOX_ALPHA, zg),
    );
    write_dict(
        dir,
        "0/p_rgh",
        "volScalarField",
        scalar_field("[1 -1 -2 0 0 0 0]", &[0.0], zg),
    );
}

#[test]
fn vof_box_cures_only_the_melt() {
    if !openfoam_ready("thermal plugin", "vof_box_cures_only_the_melt") {
        return;
    }
    let k = box_kinetics();
    let dt = 0.1;
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    setup_vof_box(
        dir,
        box_times(dt),
        newtonian_melt(),
        constant_nu(&vof_box_energy(), 1e-3),
    );
    run(dir, "blockMesh", &[]);
    let log = run(dir, "interFoam", &[]);
    assert!(log.contains("thermosetEnergy thermoset execute: T: min = "));
    let hist = box_history(dir);

    for (i, &alpha) in BOX_ALPHA.iter().enumerate() {
        let (ec, et) = max_errors(&hist, &euler(&k, alpha, dt), &[i]);
        let (c, t) = hist.last().unwrap()[i];
        println!(
            "cell {i}, alpha {alpha}: cure {c:.6}, T {t:.4} K at {T_END} s; vs Rust Euler \
             |dc| {ec:.2e}, |dT| {et:.2e} K"
        );
        assert!(ec < 1e-10 && et < 1e-8, "cell {i}: {ec:e} {et:e}");
        if alpha == 0.0 {
            assert!(
                c.abs() < 1e-15 && (t - T0).abs() < 1e-9,
                "air cell {i}: {c} {t}"
            );
        } else {
            assert!(c > 0.1, "melt cell {i} must cure: {c}");
        }
    }
    // The mixture matters: half melt cures at half the rate, but heats the mixture
    // nearly as fast as pure melt (rho cp of air is 1e-3 of the melt's)
    let last = hist.last().unwrap();
    assert!(last[3].0 < 0.8 * last[0].0, "{:?} {:?}", last[3], last[0]);
}

// ---------------------------------------------------------------------------------------
// (b), (c): plane Couette flow, 4 x 8 cells, cyclic in x, walls at y = 0 (at rest) and
// y = 1 cm (moving at 1 m/s along x), 2-D

const NX: usize = 4;
const NY: usize = 8;

/// The function object reading (and registering) the given fields from the time
/// directory, nothing solving them.
fn read_fields(fields: &str) -> Dict {
    Dict::new().raw(format!(
        "prescribed {{ type readFields; libs (\"libfieldFunctionObjects.so\"); fields ({fields}); }}"
    ))
}

fn couette_case(dir: &Path, end_time: f64, dt: f64, functions: Dict, fv_schemes_extra: &str) {
    write(
        dir,
        "system/blockMeshDict",
        "dictionary",
        &format!(
            "scale 0.01;\nvertices ((0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 0.1) (1 0 0.1) \
             (1 1 0.1) (0 1 0.1));\nblocks (hex (0 1 2 3 4 5 6 7) ({NX} {NY} 1) \
             simpleGrading (1 1 1));\nboundary\n(\n    bottom {{ type wall; faces ((1 5 4 0)); }}\n\
             top {{ type wall; faces ((3 7 6 2)); }}\n\
             left {{ type cyclic; neighbourPatch right; faces ((0 4 7 3)); }}\n\
             right {{ type cyclic; neighbourPatch left; faces ((2 6 5 1)); }}\n\
             frontAndBack {{ type empty; faces ((0 3 2 1) (4 5 6 7)); }}\n);\n"
        ),
    );
    write_dict(
        dir,
        "system/controlDict",
        "dictionary",
        control_dict(
            "pimpleFoam",
            end_time,
            dt,
            &format!(
                "writeControl timeStep;\nwriteInterval {};\npurgeWrite 0;\n",
                (end_time / dt).round() as usize
            ),
            functions,
        ),
    );
    write(
        dir,
        "system/fvSchemes",
        "dictionary",
        &format!(
            "ddtSchemes {{ default Euler; }}\ngradSchemes {{ default Gauss linear; }}\n\
             divSchemes {{ default none; div(phi,U) Gauss linear; \
             div((nuEff*dev2(T(grad(U))))) Gauss linear; {fv_schemes_extra} }}\n\
             laplacianSchemes {{ default Gauss linear corrected; }}\n\
             interpolationSchemes {{ default linear; }}\nsnGradSchemes {{ default corrected; }}\n"
        ),
    );
    write(
        dir,
        "system/fvSolution",
        "dictionary",
        "solvers\n{\n    p { solver PCG; preconditioner DIC; tolerance 1e-14; relTol 0; }\n\
         pFinal { $p; }\n    \"U.*\" { solver PBiCGStab; preconditioner DILU; tolerance 1e-14; \
         relTol 0; }\n}\nPIMPLE { momentumPredictor yes; nOuterCorrectors 1; nCorrectors 2; \
         nNonOrthogonalCorrectors 0; pRefCell 0; pRefValue 0; }\n",
    );
    turbulence_laminar(dir);
    let bc = |wall: &str| {
        format!(
            "    bottom {{ {wall} }}\n    top {{ {wall} }}\n    left {{ type cyclic; }}\n\
             right {{ type cyclic; }}\n    frontAndBack {{ type empty; }}"
        )
    };
    write(
        dir,
        "0/U",
        "volVectorField",
        "dimensions [0 1 -1 0 0 0 0];\ninternalField uniform (0 0 0);\nboundaryField\n{\n\
         bottom { type noSlip; }\n    top { type fixedValue; value uniform (1 0 0); }\n\
         left { type cyclic; }\n    right { type cyclic; }\n    frontAndBack { type empty; }\n}\n",
    );
    write_dict(
        dir,
        "0/p",
        "volScalarField",
        scalar_field("[0 2 -2 0 0 0 0]", &[0.0], &bc("type zeroGradient;")),
    );
}

fn couette_boundary() -> String {
    "    bottom { type zeroGradient; }\n    top { type zeroGradient; }\n\
     left { type cyclic; }\n    right { type cyclic; }\n    frontAndBack { type empty; }"
        .to_string()
}

fn castro_macosko() -> CastroMacosko {
    // The material file's placeholders with a low cap, so that some cells are capped
    CastroMacosko {
        b: 1.0e-6,
        tb: 8000.0,
        n: 0.3,
        tau_star: 5.0e4,
        alpha_gel: 0.3,
        c1: 1.5,
        c2: 1.0,
        eta_max: 5.0e3,
    }
}

#[test]
fn castro_macosko_matches_the_rust_model_cellwise() {
    if !openfoam_ready(
        "thermal plugin",
        "castro_macosko_matches_the_rust_model_cellwise",
    ) {
        return;
    }
    let m = castro_macosko();
    let (rho, k, t_default) = (1000.0, 3.0, 420.0);
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // T and cure prescribed (read and registered by readFields, nothing solves them): a
    // gradient across the gap and a smaller one along the flow; the cure crosses the gel
    // point in the upper rows
    let (mut temps, mut cures) = (Vec::new(), Vec::new());
    for j in 0..NY {
        for i in 0..NX {
            let y = (j as f64 + 0.5) / NY as f64;
            temps.push(400.0 + 50.0 * y + 2.0 * i as f64);
            cures.push(0.36 * y + 0.01 * i as f64);
        }
    }
    couette_case(dir, 0.003, 0.001, read_fields("T cure"), "");
    let coeffs = CastroMacoskoDict {
        model: m,
        rho,
        implicit_factor: k,
        t_default,
    };
    write_dict(
        dir,
        "constant/transportProperties",
        "dictionary",
        Dict::new()
            .entry("transportModel", Value::word("castroMacosko"))
            .sub("castroMacoskoCoeffs", coeffs.to_dict()),
    );
    let bc = couette_boundary();
    write_dict(
        dir,
        "0/T",
        "volScalarField",
        scalar_field("[0 0 0 1 0 0 0]", &temps, &bc),
    );
    write_dict(
        dir,
        "0/cure",
        "volScalarField",
        scalar_field("[0 0 0 0 0 0 0]", &cures, &bc),
    );
    run(dir, "blockMesh", &[]);
    let log = run(dir, "pimpleFoam", &[]);
    assert!(log.contains("Selecting incompressible transport model castroMacosko"));
    // The velocity gradient the model saw (after the last PIMPLE iteration, with the
    // written U): fvc::grad(U) recomputed from the written U
    run(dir, "postProcess", &["-func", "grad(U)", "-latestTime"]);

    let t = dir.join("0.003");
    let nu_m = read_scalar_field(&t.join("nuMatrix")).unwrap();
    let nu = read_scalar_field(&t.join("nu")).unwrap();
    let grad = read_tensor_field(&t.join("grad(U)")).unwrap();
    assert_eq!(nu_m.len(), NX * NY);
    let (mut worst, mut n_capped, mut n_thinned, mut n_t_matters) = (0.0f64, 0, 0, 0);
    for i in 0..NX * NY {
        let g = grad[i];
        // sqrt(2) mag(symm(grad U)), mag of a symmTensor over all nine components
        let s = [
            g[0],
            0.5 * (g[1] + g[3]),
            0.5 * (g[2] + g[6]),
            g[4],
            0.5 * (g[5] + g[7]),
            g[8],
        ];
        let mag2 = s[0] * s[0]
            + 2.0 * s[1] * s[1]
            + 2.0 * s[2] * s[2]
            + s[3] * s[3]
            + 2.0 * s[4] * s[4]
            + s[5] * s[5];
        let gd = 2f64.sqrt() * mag2.sqrt();
        let eta = m.eta(temps[i], gd, cures[i]);
        let r = rel(nu_m[i], eta / rho);
        worst = worst.max(r);
        assert!(
            r < 1e-10,
            "cell {i}: nuMatrix {} vs eta/rho {} (T {}, gd {gd}, cure {})",
            nu_m[i],
            eta / rho,
            temps[i],
            cures[i]
        );
        assert!(
            rel(nu[i], k * nu_m[i]) < 1e-15,
            "cell {i}: nu {} vs {k} nuMatrix {}",
            nu[i],
            nu_m[i]
        );
        if eta == m.eta_max {
            n_capped += 1;
        } else if eta < 0.9 * m.eta(temps[i], 0.0, cures[i]) {
            n_thinned += 1;
        }
        if rel(eta, m.eta(t_default, gd, cures[i])) > 0.1 {
            n_t_matters += 1;
        }
    }
    println!(
        "castroMacosko: {} cells, max rel |nuMatrix - eta/rho| = {worst:.2e}; capped {n_capped}, \
         shear-thinned by > 10 % {n_thinned}, T field changes eta by > 10 % in {n_t_matters}",
        NX * NY
    );
    // The comparison covers all branches: capped, shear thinning, the T field used
    assert!(n_capped >= 4 && n_thinned >= 8 && n_t_matters >= 16);
}

/// A non-uniform, physical A (trace 1, positive) as `0/A` of the Couette case, so that
/// the fiber stress has a divergence and changes U.
fn write_couette_a(dir: &Path) {
    let mut a = Vec::new();
    for c in 0..NX * NY {
        let x = ((c * 7919) % 97) as f64 / 97.0;
        let y = ((c * 104_729) % 89) as f64 / 89.0;
        let (a11, a22) = (0.2 + 0.6 * x, 0.8 * (1.0 - (0.2 + 0.6 * x)) * y);
        let a33 = 1.0 - a11 - a22;
        let a12 = 0.3 * (a11 * a22).sqrt() * (2.0 * y - 1.0);
        a.push([a11, a12, 0.0, a22, 0.0, a33]);
    }
    write_dict(
        dir,
        "0/A",
        "volSymmTensorField",
        field(
            "[0 0 0 0 0 0 0]",
            Value::nonuniform_symm_tensor(&a),
            &couette_boundary(),
        ),
    );
}

/// Runs the Couette case with non-uniform A, the solver's implicit viscosity
/// `nu_implicit` and the fvOption coefficients `matrix` (the matrix viscosity entries);
/// `nu_field` is written to 0/nuMatrix and registered by readFields when given. Returns
/// the written U.
fn couette_with_fibers(
    matrix: MatrixViscosity,
    nu_implicit: f64,
    nu_field: Option<f64>,
) -> Vec<[f64; 3]> {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let functions = if nu_field.is_some() {
        read_fields("nuMatrix")
    } else {
        Dict::new()
    };
    couette_case(dir, 0.005, 0.0001, functions, "div(tauFiber) Gauss linear;");
    write(
        dir,
        "constant/transportProperties",
        "dictionary",
        &format!("transportModel Newtonian;\nnu {nu_implicit:?};\n"),
    );
    fv_options(dir, &suspension(matrix, ViscosityForm::Printed, None));
    write_couette_a(dir);
    if let Some(v) = nu_field {
        write_dict(
            dir,
            "0/nuMatrix",
            "volScalarField",
            scalar_field(
                "[0 2 -1 0 0 0 0]",
                &[v],
                &format!(
                    "    bottom {{ type calculated; value uniform {v:?}; }}\n\
                     top {{ type calculated; value uniform {v:?}; }}\n    left {{ type cyclic; }}\n\
                     right {{ type cyclic; }}\n    frontAndBack {{ type empty; }}"
                ),
            ),
        );
    }
    run(dir, "blockMesh", &[]);
    let log = run(dir, "pimpleFoam", &[]);
    assert!(log.contains("anisotropicViscosity fiberViscosity: adding div(tauFiber)"));
    read_vector_field(&dir.join("0.005/U")).unwrap()
}

fn max_diff(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| (0..3).map(move |d| (x[d] - y[d]).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn anisotropic_viscosity_nu_field_equals_the_constant() {
    if !openfoam_ready(
        "thermal plugin",
        "anisotropic_viscosity_nu_field_equals_the_constant",
    ) {
        return;
    }
    // Matrix nu 0.5 m2/s; the implicit viscosity 8 = 16 x 0.5 (above eta11 = 6.1, the
    // largest directional viscosity) in both modes, exactly representable
    let constant_nu = MatrixViscosity::Constant {
        nu: 0.5,
        nu_implicit: None,
    };
    let nu_field = MatrixViscosity::Field {
        nu_field: "nuMatrix",
        implicit_factor: Some(16.0),
    };
    let constant = couette_with_fibers(constant_nu, 8.0, None);
    let field = couette_with_fibers(nu_field, 8.0, Some(0.5));
    let d = max_diff(&constant, &field);
    // The fiber stress acts: U has a component across the gap, which plane Couette flow
    // of a Newtonian fluid does not have
    let uy = constant.iter().map(|u| u[1].abs()).fold(0.0, f64::max);
    // And the field is used: another field value gives another U
    let other = couette_with_fibers(nu_field, 8.0, Some(0.25));
    let d_other = max_diff(&constant, &other);
    println!(
        "anisotropicViscosity: max |U(nuField) - U(nu)| = {d:.2e} m/s; max |U_y| = {uy:.3e} m/s; \
         nuField 0.25 instead of 0.5 changes U by {d_other:.3e} m/s"
    );
    assert!(
        d <= 1e-12,
        "nuField mode differs from the constant by {d:e}"
    );
    assert!(
        uy > 1e-6,
        "the fiber stress does not act: max |U_y| = {uy:e}"
    );
    assert!(d_other > 1e-6, "the nuField value is not used: {d_other:e}");
}

// ---------------------------------------------------------------------------------------
// (c') the implicit factor in one place

/// The curing Couette case with all three parts, its dictionaries written by foamfit's
/// contract types: castroMacosko with `implicitFactor k`, the fiber option with `nuField
/// nuMatrix` and `option_k`, thermosetEnergy with `nuMatrix`, `tauFiber` and `energy_k`
/// (None: no entry). Returns whether pimpleFoam succeeded, its log and the final U, T,
/// cure and nuMatrix.
fn curing_couette(
    k: f64,
    option_k: Option<f64>,
    energy_k: Option<f64>,
) -> (bool, String, Vec<Vec<f64>>) {
    let (dt, steps) = (1e-3, 3);
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let energy = ThermosetEnergy {
        libs: vec![],
        implicit_factor: energy_k,
        ..pimple_box_energy()
    };
    couette_case(
        dir,
        dt * steps as f64,
        dt,
        thermoset(energy.to_dict()),
        "div(tauFiber) Gauss linear; div(phi,T) Gauss upwind; div(phi,cure) Gauss upwind;",
    );
    let fv_solution = fs::read_to_string(dir.join("system/fvSolution")).unwrap();
    fs::write(
        dir.join("system/fvSolution"),
        fv_solution.replace(
            "solvers\n{\n",
            "solvers\n{\n    \"(T|cure)\" { solver PBiCGStab; preconditioner DILU; \
             tolerance 1e-14; relTol 0; }\n",
        ),
    )
    .unwrap();
    let viscosity = CastroMacoskoDict {
        model: castro_macosko(),
        rho: RHO_MELT,
        implicit_factor: k,
        t_default: T0,
    };
    write_dict(
        dir,
        "constant/transportProperties",
        "dictionary",
        Dict::new()
            .entry("transportModel", Value::word("castroMacosko"))
            .sub("castroMacoskoCoeffs", viscosity.to_dict()),
    );
    let matrix = MatrixViscosity::Field {
        nu_field: "nuMatrix",
        implicit_factor: option_k,
    };
    fv_options(dir, &suspension(matrix, ViscosityForm::Printed, None));
    write_couette_a(dir);
    let bc = couette_boundary();
    write_dict(
        dir,
        "0/T",
        "volScalarField",
        scalar_field("[0 0 0 1 0 0 0]", &[T0], &bc),
    );
    write_dict(
        dir,
        "0/cure",
        "volScalarField",
        scalar_field("[0 0 0 0 0 0 0]", &[0.05], &bc),
    );
    run(dir, "blockMesh", &[]);
    let (ok, log) = launch(dir, "pimpleFoam", &[], &[]);
    let mut fields = Vec::new();
    if ok {
        let end = dir.join(format!("{}", dt * steps as f64));
        let u = read_vector_field(&end.join("U")).unwrap();
        fields.push(u.iter().flatten().copied().collect());
        for f in ["T", "cure", "nuMatrix"] {
            fields.push(read_scalar_field(&end.join(f)).unwrap());
        }
    }
    (ok, log, fields)
}

/// The implicit factor is given once, in castroMacoskoCoeffs (what foamfit writes): the
/// fiber option and thermosetEnergy read it from the viscosity model and the run is
/// bit for bit the one with the factor in all three dictionaries; a disagreeing entry
/// in either stops the run.
#[test]
fn implicit_factor_is_given_once() {
    if !openfoam_ready("thermal plugin", "implicit_factor_is_given_once") {
        return;
    }
    let k = 5.0;
    let (ok, log3, three) = curing_couette(k, Some(k), Some(k));
    assert!(ok, "all three given:\n{log3}");
    let (ok, log1, once) = curing_couette(k, None, None);
    assert!(ok, "castroMacosko's only:\n{log1}");
    assert!(
        log1.contains(
            "anisotropicViscosity fiberViscosity: implicit viscosity 5*nuMatrix \
             (implicitFactor(nuMatrix) of the viscosity model)"
        ),
        "{log1}"
    );
    for (name, (a, b)) in ["U", "T", "cure", "nuMatrix"]
        .iter()
        .zip(three.iter().zip(once.iter()))
    {
        assert!(
            a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()),
            "{name} differs between the factor in three places and in one"
        );
    }
    // The parts act: the fiber stress drives a flow across the gap, the viscous heating
    // (which counts the implicit part k nuMatrix) warms the melt
    let uy = three[0].chunks(3).map(|u| u[1].abs()).fold(0.0, f64::max);
    let dt_max = three[1].iter().map(|t| t - T0).fold(0.0, f64::max);
    println!(
        "implicit factor once: U, T, cure, nuMatrix bit-identical to the factor in three \
         dictionaries; max |U_y| {uy:.3e} m/s, max dT {dt_max:.3e} K"
    );
    assert!(uy > 1e-9 && dt_max > 0.0, "{uy} {dt_max}");

    for (what, option_k, energy_k) in [
        ("anisotropicViscosity fiberViscosity", Some(k + 0.5), None),
        ("thermosetEnergy thermoset", None, Some(k + 0.5)),
    ] {
        let (ok, log, _) = curing_couette(k, option_k, energy_k);
        let line = log
            .lines()
            .find(|l| l.contains(&format!("{what}: implicitFactor 5.5 disagrees")))
            .unwrap_or_else(|| panic!("{what}: no FatalError about the factor:\n{log}"));
        assert!(
            !ok,
            "{what}: a disagreeing implicitFactor must stop the run"
        );
        println!("stopped with: {}", line.trim());
    }
}

// ---------------------------------------------------------------------------------------
// (d) viscous heating in steady plane Couette flow

const SHEAR_RATE: f64 = 100.0; // 1 m/s over 1 cm

/// Runs the Couette case from its steady linear profile for `steps` steps of `dt` with
/// thermosetEnergy (no cure, no conduction, adiabatic) and, when `fibers` is given, the
/// anisotropicViscosity option with that uniform A. Returns the written T per cell.
fn heated_couette(
    nu_matrix: f64,
    k: f64,
    fibers: Option<([f64; 6], ViscosityForm)>,
    dt: f64,
    steps: usize,
) -> Vec<f64> {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // The matrix's viscous heating from the constant nu; with the fibers also
    // tauFiber:D and the solver's implicit part k nu
    let energy = ThermosetEnergy {
        implicit_factor: fibers.is_some().then_some(k),
        ..melt_energy(0.0, NO_CURE)
    };
    couette_case(
        dir,
        dt * steps as f64,
        dt,
        thermoset(constant_nu(&energy, nu_matrix)),
        "div(tauFiber) Gauss linear; div(phi,T) Gauss upwind; div(phi,cure) Gauss upwind;",
    );
    let fv_solution = fs::read_to_string(dir.join("system/fvSolution")).unwrap();
    fs::write(
        dir.join("system/fvSolution"),
        fv_solution.replace(
            "solvers\n{\n",
            "solvers\n{\n    \"(T|cure)\" { solver PBiCGStab; preconditioner DILU; \
             tolerance 1e-14; relTol 0; }\n",
        ),
    )
    .unwrap();
    // The solver's implicit viscosity: the matrix's, or k times it with the fibers
    let nu_solver = if fibers.is_some() {
        k * nu_matrix
    } else {
        nu_matrix
    };
    write(
        dir,
        "constant/transportProperties",
        "dictionary",
        &format!("transportModel Newtonian;\nnu {nu_solver:?};\n"),
    );
    if let Some((a, form)) = fibers {
        let matrix = MatrixViscosity::Constant {
            nu: nu_matrix,
            nu_implicit: None,
        };
        fv_options(dir, &suspension(matrix, form, None));
        write_dict(
            dir,
            "0/A",
            "volSymmTensorField",
            field("[0 0 0 0 0 0 0]", Value::uniform(&a), &couette_boundary()),
        );
    }
    // The steady solution u_x = G y as the initial field
    let u: Vec<[f64; 3]> = (0..NX * NY)
        .map(|c| {
            let y = ((c / NX) as f64 + 0.5) / NY as f64 * 0.01;
            [SHEAR_RATE * y, 0.0, 0.0]
        })
        .collect();
    write_dict(
        dir,
        "0/U",
        "volVectorField",
        field(
            "[0 1 -1 0 0 0 0]",
            Value::nonuniform_vector(&u),
            "    bottom { type noSlip; }\n    top { type fixedValue; value uniform (1 0 0); }\n\
             left { type cyclic; }\n    right { type cyclic; }\n    frontAndBack { type empty; }",
        ),
    );
    let bc = couette_boundary();
    write_dict(
        dir,
        "0/T",
        "volScalarField",
        scalar_field("[0 0 0 1 0 0 0]", &[T0], &bc),
    );
    write_dict(
        dir,
        "0/cure",
        "volScalarField",
        scalar_field("[0 0 0 0 0 0 0]", &[0.0], &bc),
    );
    run(dir, "blockMesh", &[]);
    let log = run(dir, "pimpleFoam", &[]);
    if fibers.is_some() {
        assert!(log.contains("anisotropicViscosity fiberViscosity: adding div(tauFiber)"));
    }
    let end = format!("{}", dt * steps as f64);
    let u_end = read_vector_field(&dir.join(&end).join("U")).unwrap();
    for (c, v) in u_end.iter().enumerate() {
        let y = ((c / NX) as f64 + 0.5) / NY as f64 * 0.01;
        assert!(
            (v[0] - SHEAR_RATE * y).abs() < 1e-9 && v[1].abs() < 1e-9,
            "the Couette flow must stay steady: cell {c} U {v:?}"
        );
    }
    read_scalar_field(&dir.join(&end).join("T")).unwrap()
}

#[test]
fn viscous_heating_matches_tau_d() {
    if !openfoam_ready("thermal plugin", "viscous_heating_matches_tau_d") {
        return;
    }
    use foamfit::numerics::closure::{Closure, Ibof5};
    use foamfit::numerics::material::directional_viscosities;
    use foamfit::numerics::tensor::SymTensor;

    let (nu, dt, steps) = (0.1, 1e-3, 10);
    let t_end = dt * steps as f64;
    // D of u_x = G y: D_xy = G/2; D:D = G^2/2
    let d = SymTensor([0.0, SHEAR_RATE / 2.0, 0.0, 0.0, 0.0, 0.0]);

    // Newtonian: rho cp dT/dt = 2 rho nu D:D
    let newtonian = heated_couette(nu, 1.0, None, dt, steps);
    let expected = T0 + t_end * 2.0 * nu * d.ddot(&d) / CP_MELT;
    let worst = newtonian
        .iter()
        .map(|&t| rel(t - T0, expected - T0))
        .fold(0.0, f64::max);
    println!(
        "viscous heating, Newtonian: dT = {:.6e} K in {t_end} s (expected {:.6e}), max rel \
         error {worst:.2e}",
        newtonian[0] - T0,
        expected - T0
    );
    assert!(worst < 1e-9, "{worst:e}");

    // Fibers: the full eq. 9 stress, tau:D = c1 (A4:D):D + 4 c3 (A.D):D + 2 eta23 D:D
    // (trace-free D), from the implicit part k nu and the registered tauFiber; for each
    // viscosity form, whose directional viscosities foamfit's Rust computes
    // independently of the plugin
    let a = SymTensor([0.5, 0.25, 0.0, 0.25, 0.0, 0.25]);
    let k = 20.0;
    let mut heating = Vec::new();
    for form in ViscosityForm::ALL {
        let p = directional_viscosities(form, nu, 0.1, 22.16);
        let (c1, c3) = (p.eta11 - 4.0 * p.eta12 + p.eta23, p.eta12 - p.eta23);
        let form_tau_d = c1 * Ibof5.a4(&a).ddot(&d).ddot(&d)
            + 4.0 * c3 * a.dot_sym(&d).ddot(&d)
            + 2.0 * p.eta23 * d.ddot(&d);
        let fibers = heated_couette(nu, k, Some((a.0, form)), dt, steps);
        let expected = T0 + t_end * form_tau_d / CP_MELT;
        let worst = fibers
            .iter()
            .map(|&t| rel(t - T0, expected - T0))
            .fold(0.0, f64::max);
        println!(
            "viscous heating, fibers ({form} form, k = {k}): dT = {:.6e} K (expected {:.6e}, \
             {:.3} x the matrix's), max rel error {worst:.2e}",
            fibers[0] - T0,
            expected - T0,
            form_tau_d / (2.0 * nu * d.ddot(&d))
        );
        assert!(worst < 1e-9, "{form}: {worst:e}");
        heating.push(form_tau_d);
    }
    // ViscosityForm::ALL starts with the printed form, the one the check below is about
    let tau_d = heating[0];
    // The forms differ (else the loop would not tell them apart)
    assert!(rel(heating[0], heating[1]) > 1e-2 && rel(heating[1], heating[2]) > 1e-2);
    // Without implicitFactor, 2 rho nu D:D + tauFiber:D would miss 2 (k - 1) nu D:D of
    // the solver's implicit part: here it would even be negative (a viscous cooling)
    let without_k = tau_d - 2.0 * (k - 1.0) * nu * d.ddot(&d);
    println!("  (2 nu D:D + tauFiber:D without implicitFactor: {without_k:.4e} W/kg instead of {tau_d:.4e})");
    assert!(rel(without_k, tau_d) > 1e-3 && without_k < 0.0);
}

#[test]
fn bad_values_stop_the_run_naming_the_cell() {
    if !openfoam_ready("thermal plugin", "bad_values_stop_the_run_naming_the_cell") {
        return;
    }
    // A temperature in the wrong unit (Celsius, below 0): refused before exp(-E/(R T))
    // overflows (which OpenFOAM's floating-point trap would turn into a bare SIGFPE)
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    setup_pimple_box(dir, 0.1, &pimple_box_energy());
    write_dict(
        dir,
        "0/T",
        "volScalarField",
        scalar_field(
            "[0 0 0 1 0 0 0]",
            &[-5.0],
            "    walls { type zeroGradient; }",
        ),
    );
    run(dir, "blockMesh", &[]);
    let (ok, log) = launch(dir, "pimpleFoam", &[], &[]);
    assert!(!ok, "pimpleFoam must stop");
    let line = log
        .lines()
        .find(|l| l.contains("thermosetEnergy thermoset: T = -5 (must be finite and > 0 K)"))
        .unwrap_or_else(|| panic!("no FatalError naming T:\n{log}"));
    println!("stopped with: {}", line.trim());
    assert!(
        line.contains("in cell 0 at (") && line.contains("(time 0.1)"),
        "{line}"
    );

    // Without trapping (FOAM_SIGFPE=false) an overflowing source is named before the
    // solve: with A1 = 1e300 1/s and a heat of reaction of 1e300 J/kg (the largest
    // OpenFOAM reads) rho dH R overflows
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let mut energy = pimple_box_energy();
    energy.cure.a1 = 1e300;
    energy.cure.heat_of_reaction = 1e300;
    setup_pimple_box(dir, 0.1, &energy);
    run(dir, "blockMesh", &[]);
    let (ok, log) = launch(dir, "pimpleFoam", &[], &[("FOAM_SIGFPE", "false")]);
    assert!(!ok, "pimpleFoam must stop");
    let line = log
        .lines()
        .find(|l| l.contains("thermosetEnergy thermoset: heat source = inf in cell 0 at ("))
        .unwrap_or_else(|| panic!("no FatalError naming the heat source:\n{log}"));
    println!("stopped with: {}", line.trim());
}

#[test]
fn interfoam_with_all_three_parts() {
    if !openfoam_ready("thermal plugin", "interfoam_with_all_three_parts") {
        return;
    }
    // The VOF box at rest with castroMacosko in the melt's phase dictionary (its rho taken
    // from there), anisotropicViscosity with nuField, and thermosetEnergy with the phase
    let m = castro_macosko();
    let k = 5.0;
    let dt = 0.1;
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // The coefficients without their own rho: the plugin takes the phase's
    let coeffs = CastroMacoskoDict {
        model: m,
        rho: RHO_MELT,
        implicit_factor: k,
        t_default: T0,
    }
    .to_dict()
    .without("rho");
    let melt = Dict::new()
        .entry("transportModel", Value::word("castroMacosko"))
        .sub("castroMacoskoCoeffs", coeffs);
    let energy = ThermosetEnergy {
        implicit_factor: Some(k),
        ..vof_box_energy()
    };
    // Three steps, each written
    setup_vof_box(dir, (dt, 0.3, 0.1), melt, energy.to_dict());
    fv_options(
        dir,
        &suspension(
            MatrixViscosity::Field {
                nu_field: "nuMatrix",
                implicit_factor: Some(k),
            },
            ViscosityForm::Printed,
            Some("alpha.melt"),
        ),
    );
    write(
        dir,
        "0/A",
        "volSymmTensorField",
        "dimensions [0 0 0 0 0 0 0];\ninternalField uniform (0.5 0.25 0 0.25 0 0.25);\n\
         boundaryField { walls { type zeroGradient; } }\n",
    );
    run(dir, "blockMesh", &[]);
    let log = run(dir, "interFoam", &[]);
    for expected in [
        "Selecting incompressible transport model castroMacosko",
        "castroMacosko nu1: ",
        "matrix viscosity from the field nuMatrix, implicit viscosity 5*nuMatrix",
        "anisotropicViscosity fiberViscosity: adding div(rho*tauFiber) to the U equation",
        "thermosetEnergy thermoset execute: T: min = ",
    ] {
        assert!(log.contains(expected), "no '{expected}' in the log");
    }
    // The viscosity of step n is corrected inside step n, before thermosetEnergy
    // updates T and cure at its end: it belongs to T and cure of step n - 1. U = 0, so
    // the shear rate is 0 and eta = eta0(T) times the cure factor.
    let at = |t: &str, f: &str| read_scalar_field(&dir.join(t).join(f)).unwrap();
    let (t_prev, c_prev) = (at("0.2", "T"), at("0.2", "cure"));
    let (nu_m, nu1) = (at("0.3", "nuMatrix"), at("0.3", "nu1"));
    for i in 0..8 {
        let eta = m.eta(t_prev[i], 0.0, c_prev[i]);
        assert!(
            rel(nu_m[i], eta / RHO_MELT) < 1e-12,
            "cell {i}: nuMatrix {} vs eta/rho {}",
            nu_m[i],
            eta / RHO_MELT
        );
        assert!(rel(nu1[i], k * nu_m[i]) < 1e-15);
    }
    // The melt heated and cured, so the viscosity moved from its TDefault value
    let eta_start = m.eta(T0, 0.0, 0.0) / RHO_MELT;
    println!(
        "interFoam: nuMatrix of the melt cell 0 at 0.3 s {:.6e} (T {:.4} K, cure {:.5} at \
         0.2 s), {:.3e} at T0",
        nu_m[0], t_prev[0], c_prev[0], eta_start
    );
    assert!(rel(nu_m[0], eta_start) > 1e-3);
}

#[test]
fn conduction_with_mixture_properties() {
    if !openfoam_ready("thermal plugin", "conduction_with_mixture_properties") {
        return;
    }
    // The VOF box at rest without cure, with conduction: melt and air cells of
    // different rho cp and lambda exchange heat through the 12 inner faces (lambda
    // linearly interpolated to the faces, as Gauss linear does), adiabatic walls.
    let (lambda_melt, lambda_air) = (50.0, 5.0);
    let (dt, steps) = (0.1, 10);
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let t_end = dt * steps as f64;
    let mut fo = vof_box_energy();
    fo.melt.lambda = lambda_melt;
    fo.air.as_mut().unwrap().lambda = lambda_air;
    (fo.cure.a1, fo.cure.a2) = (0.0, 0.0);
    setup_vof_box(
        dir,
        (dt, t_end, t_end),
        newtonian_melt(),
        constant_nu(&fo, 1e-3),
    );
    let t_init: Vec<f64> = (0..8).map(|i| 400.0 + 10.0 * i as f64).collect();
    write_dict(
        dir,
        "0/T",
        "volScalarField",
        scalar_field(
            "[0 0 0 1 0 0 0]",
            &t_init,
            "    walls { type zeroGradient; }",
        ),
    );
    run(dir, "blockMesh", &[]);
    run(dir, "interFoam", &[]);
    let t_of = read_scalar_field(&dir.join(format!("{t_end}")).join("T")).unwrap();

    // The discrete solution: rhoCp_i (T_i' - T_i)/dt = sum_f lambda_f (T_n' - T_i')/dx^2
    // (orthogonal cubes, dx = 5 mm), cell i = x + 2 y + 4 z as blockMesh numbers them
    let dx = 0.005;
    let rho_cp: Vec<f64> = BOX_ALPHA
        .iter()
        .map(|&a| a * RHO_MELT * CP_MELT + (1.0 - a) * RHO_AIR * CP_AIR)
        .collect();
    let lambda: Vec<f64> = BOX_ALPHA
        .iter()
        .map(|&a| a * lambda_melt + (1.0 - a) * lambda_air)
        .collect();
    let mut t = t_init.clone();
    for _ in 0..steps {
        let mut m = nalgebra::SMatrix::<f64, 8, 8>::zeros();
        let mut b = nalgebra::SVector::<f64, 8>::zeros();
        for i in 0..8 {
            m[(i, i)] += rho_cp[i] / dt;
            b[i] = rho_cp[i] / dt * t[i];
            for bit in [1, 2, 4] {
                let n = i ^ bit;
                let g = 0.5 * (lambda[i] + lambda[n]) / (dx * dx);
                m[(i, i)] += g;
                m[(i, n)] -= g;
            }
        }
        let next = m
            .lu()
            .solve(&b)
            .expect("the implicit step's matrix is regular");
        t = next.iter().copied().collect();
    }
    let worst = (0..8).map(|i| (t_of[i] - t[i]).abs()).fold(0.0, f64::max);
    let energy = |t: &[f64]| -> f64 { (0..8).map(|i| rho_cp[i] * t[i]).sum() };
    let drift = rel(energy(&t_of), energy(&t_init));
    let spread = |t: &[f64]| {
        t.iter().copied().fold(f64::MIN, f64::max) - t.iter().copied().fold(f64::MAX, f64::min)
    };
    println!(
        "conduction: max |T_OpenFOAM - T_discrete| = {worst:.2e} K after {steps} steps; \
         energy drift {drift:.1e}; spread {:.2} K -> {:.2} K",
        spread(&t_init),
        spread(&t_of)
    );
    assert!(worst < 1e-9, "{worst:e}");
    assert!(drift < 1e-13, "{drift:e}");
    assert!(spread(&t_of) < 0.5 * spread(&t_init));
}

#[test]
fn upwind_transport_in_a_channel() {
    if !openfoam_ready("thermal plugin", "upwind_transport_in_a_channel") {
        return;
    }
    // 1-D channel (8 cells along x, y and z empty), uniform u = 1 cm/s, T and cure fixed
    // at the inlet: with "Gauss upwind" the implicit Euler update of each cell is
    // T_i' (1 + C) = T_i + C T_(i-1)', C = u dt/dx (no conduction, no cure, no heating)
    let (n, dt, steps, u) = (8usize, 0.1, 5usize, 0.01);
    let dx = 0.01 / n as f64;
    let (t_in, c_in) = (500.0, 0.2);
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write(
        dir,
        "system/blockMeshDict",
        "dictionary",
        &format!(
            "scale 0.01;\nvertices ((0 0 0) (1 0 0) (1 0.1 0) (0 0.1 0) (0 0 0.1) (1 0 0.1) \
             (1 0.1 0.1) (0 0.1 0.1));\nblocks (hex (0 1 2 3 4 5 6 7) ({n} 1 1) simpleGrading \
             (1 1 1));\nboundary\n(\n    inlet {{ type patch; faces ((0 4 7 3)); }}\n\
             outlet {{ type patch; faces ((2 6 5 1)); }}\n\
             sides {{ type empty; faces ((1 5 4 0) (3 7 6 2) (0 3 2 1) (4 5 6 7)); }}\n);\n"
        ),
    );
    let energy = ThermosetEnergy {
        viscous_heating: false,
        ..melt_energy(0.0, NO_CURE)
    };
    write_dict(
        dir,
        "system/controlDict",
        "dictionary",
        control_dict(
            "pimpleFoam",
            dt * steps as f64,
            dt,
            &format!("writeControl timeStep;\nwriteInterval {steps};\npurgeWrite 0;\n"),
            thermoset(constant_nu(&energy, 1e-3)),
        ),
    );
    write(
        dir,
        "system/fvSchemes",
        "dictionary",
        "ddtSchemes { default Euler; }\ngradSchemes { default Gauss linear; }\n\
         divSchemes { default none; div(phi,U) Gauss linear; \
         div((nuEff*dev2(T(grad(U))))) Gauss linear; div(phi,T) Gauss upwind; \
         div(phi,cure) Gauss upwind; }\nlaplacianSchemes { default Gauss linear corrected; }\n\
         interpolationSchemes { default linear; }\nsnGradSchemes { default corrected; }\n",
    );
    write(
        dir,
        "system/fvSolution",
        "dictionary",
        "solvers\n{\n    p { solver PCG; preconditioner DIC; tolerance 1e-14; relTol 0; }\n\
         pFinal { $p; }\n    \"U.*\" { solver PBiCGStab; preconditioner DILU; tolerance 1e-14; \
         relTol 0; }\n    \"(T|cure)\" { solver PBiCGStab; preconditioner DILU; \
         tolerance 1e-14; relTol 0; }\n}\nPIMPLE { momentumPredictor yes; nOuterCorrectors 1; \
         nCorrectors 2; nNonOrthogonalCorrectors 0; }\n",
    );
    write(
        dir,
        "constant/transportProperties",
        "dictionary",
        "transportModel Newtonian;\nnu 1e-3;\n",
    );
    turbulence_laminar(dir);
    write(
        dir,
        "0/U",
        "volVectorField",
        &format!(
            "dimensions [0 1 -1 0 0 0 0];\ninternalField uniform ({u:?} 0 0);\nboundaryField\n{{\n\
             inlet {{ type fixedValue; value uniform ({u:?} 0 0); }}\n\
             outlet {{ type zeroGradient; }}\n    sides {{ type empty; }}\n}}\n"
        ),
    );
    let bc = |inlet: &str| {
        format!(
            "    inlet {{ {inlet} }}\n    outlet {{ type zeroGradient; }}\n    sides {{ type empty; }}"
        )
    };
    write_dict(
        dir,
        "0/p",
        "volScalarField",
        scalar_field(
            "[0 2 -2 0 0 0 0]",
            &[0.0],
            "    inlet { type zeroGradient; }\n    outlet { type fixedValue; value uniform 0; }\n\
             sides { type empty; }",
        ),
    );
    write_dict(
        dir,
        "0/T",
        "volScalarField",
        scalar_field(
            "[0 0 0 1 0 0 0]",
            &[T0],
            &bc(&format!("type fixedValue; value uniform {t_in:?};")),
        ),
    );
    write_dict(
        dir,
        "0/cure",
        "volScalarField",
        scalar_field(
            "[0 0 0 0 0 0 0]",
            &[0.0],
            &bc(&format!("type fixedValue; value uniform {c_in:?};")),
        ),
    );
    run(dir, "blockMesh", &[]);
    run(dir, "pimpleFoam", &[]);
    let end = format!("{}", dt * steps as f64);
    let t_of = read_scalar_field(&dir.join(&end).join("T")).unwrap();
    let c_of = read_scalar_field(&dir.join(&end).join("cure")).unwrap();

    let courant = u * dt / dx;
    let (mut t, mut c) = (vec![T0; n], vec![0.0; n]);
    for _ in 0..steps {
        let (mut up_t, mut up_c) = (t_in, c_in);
        for i in 0..n {
            t[i] = (t[i] + courant * up_t) / (1.0 + courant);
            c[i] = (c[i] + courant * up_c) / (1.0 + courant);
            (up_t, up_c) = (t[i], c[i]);
        }
    }
    let et = (0..n).map(|i| (t_of[i] - t[i]).abs()).fold(0.0, f64::max);
    let ec = (0..n).map(|i| (c_of[i] - c[i]).abs()).fold(0.0, f64::max);
    println!(
        "upwind channel (Courant {courant}): max |dT| {et:.2e} K, max |dcure| {ec:.2e} against \
         the implicit upwind recurrence; T {:.3} .. {:.3} K",
        t_of[n - 1],
        t_of[0]
    );
    assert!(et < 1e-9 && ec < 1e-12, "{et:e} {ec:e}");
    assert!(
        t_of[0] > T0 + 30.0 && t_of[n - 1] > T0,
        "the front must enter"
    );
}
