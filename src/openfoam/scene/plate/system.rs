//! `system/`: blockMeshDict, controlDict (the plugin's function objects and the sample
//! sets), fvSchemes, fvSolution, decomposeParDict.

use std::path::Path;

use crate::numerics::model::ModelSpec;
use crate::openfoam::format::dict::{Dict, FoamFileWriter, Value};
use crate::openfoam::plugin::{FiberOrientation, PhaseThermal, ThermosetEnergy};
use crate::openfoam::scene::case_files::{self, linear_solver, RunControl};
use crate::openfoam::scene::plate::{
    banner, dictionary, write, PlateError, Setup, MAX_ALPHA_CO, MAX_CO, MAX_ORIENTATION_COURANT,
    MAX_STRAIN_PER_SUBSTEP, OUTER_TOLERANCE, P_RELAXATION, SOLVER, U_RELAXATION,
};

/// `system/blockMeshDict`.
pub(super) fn block_mesh_dict(s: &Setup, out: &Path) -> Result<(), PlateError> {
    let (case, mesh) = (s.case, &s.mesh);
    let bm = FoamFileWriter::new("dictionary", "blockMeshDict")
        .location("system")
        .banner(banner(&format!(
            "blockMeshDict, resolution '{}', {} cells",
            case.resolution.name(),
            mesh.n_cells()
        )))
        .body(Dict::new().raw(mesh.block_mesh_dict()));
    write(bm, &out.join("system/blockMeshDict"))?;

    Ok(())
}

/// `system/controlDict`: the solver's time control, the plugin's `fiberOrientation`
/// (coupled `A` and the passive fields) and `thermosetEnergy` function objects, and the
/// sample sets.
pub(super) fn control_dict(s: &Setup, out: &Path) -> Result<(), PlateError> {
    let control = Dict::new()
        .entry("application", Value::word(SOLVER))
        .comment("The plugin, at the top level so the fvOption type is known.")
        .entry("libs", Value::list([Value::string(s.lib.clone())]))
        .blank();
    let control = run_control(s)
        .append_to(control)
        .entry("adjustTimeStep", Value::word("yes"))
        .comment(
            "Creeping flow (Re ~ 1e-3): momentum is implicit and converged by the outer\n\
             iterations, so the flow Courant number may exceed 1; the interface Courant\n\
             number bounds MULES (semi-implicit: MULESCorr yes).",
        )
        .entry("maxCo", MAX_CO)
        .entry("maxAlphaCo", MAX_ALPHA_CO)
        .entry("maxDeltaT", s.fill_time / 200.0)
        .blank()
        .comment(
            "Time per part of the solver in <time>/uniform/profiling (scripts/plate-profile.sh).",
        )
        .sub("profiling", profiling())
        .blank()
        .sub("functions", function_objects(s));
    write(
        dictionary("controlDict", "system", control),
        &out.join("system/controlDict"),
    )?;

    Ok(())
}

/// The time control: continued from the latest time, ascii output at every
/// `write_interval` of adjustable run time.
fn run_control(s: &Setup) -> RunControl {
    RunControl {
        continue_from_latest: true,
        end_time: s.end_time,
        end_note: None,
        delta_t: 1e-5,
        delta_t_note: None,
        write_control: "adjustableRunTime",
        write_interval: Value::from(s.write_interval),
        purge_write: 0,
        write_format: "ascii",
        write_precision: 10,
        compress: false,
        time_precision: 8,
    }
}

/// `profiling`: the time per part of the solver, without the machine information.
fn profiling() -> Dict {
    Dict::new()
        .entry("active", Value::word("true"))
        .entry("cpuInfo", Value::word("false"))
        .entry("memInfo", Value::word("false"))
        .entry("sysInfo", Value::word("false"))
}

/// `functions`: the coupled orientation (`A`), the passive ones (`A_<name>`, same flow,
/// not fed back: the flow sees only `A`), the energy equation of a thermal case, and the
/// sample sets.
fn function_objects(s: &Setup) -> Dict {
    let mut functions =
        Dict::new().sub("fiberOrientation1", fiber_orientation(&s.lib, &s.spec, "A"));
    for (field, spec) in &s.passive_specs {
        functions.push_sub(
            format!("fiberOrientation_{field}"),
            fiber_orientation(&s.lib, spec, field),
        );
    }
    if let Some(energy) = thermoset_energy(s) {
        functions.push_sub("thermosetEnergy1", energy);
    }
    functions.sub("samples", samples(s))
}

/// One `fiberOrientation` function object: projected, RK4 sub-steps bounded in strain
/// and in orientation Courant number (why: the comments it writes).
fn fiber_orientation(lib: &str, spec: &ModelSpec, field: &str) -> Dict {
    let mut object = FiberOrientation::new(vec![lib.to_string()], field, *spec);
    object.projection = true;
    object.max_strain_per_substep = Some(MAX_STRAIN_PER_SUBSTEP);
    object.max_courant = Some(MAX_ORIENTATION_COURANT);
    object
        .to_dict()
        .before(
            "maxStrainPerSubstep",
            Dict::new().comment(
                "|L| dt reaches 0.5..3 at the flow's Courant-limited step: one Euler step\n\
                 of the orientation ODE per time step leaves the PSD set there; RK4\n\
                 sub-steps with |L| h <= 0.25 per cell (RK4 local error ~ (|L| h)^5 / 120\n\
                 = 8e-6; 0.05 doubled the cost of a step with four models).",
            ),
        )
        .before(
            "maxCourant",
            Dict::new().comment(
                "The flow's step is Courant-limited at maxCo 10 (creeping flow); the\n\
                 orientation is advanced in cycles of at most Courant number 2 with the\n\
                 flow frozen (without: up to 0.035 off in A at CT1).",
            ),
        )
}

/// `thermosetEnergy` of a thermal case (none when isothermal): melt and air properties,
/// cure, viscous heating (the solver's implicit factor is castroMacosko's, which the
/// plugin reads from there).
fn thermoset_energy(s: &Setup) -> Option<Dict> {
    let th = s.case.thermal.as_ref()?;
    let energy = ThermosetEnergy {
        libs: vec![s.lib.clone()],
        phase: Some("alpha.melt".into()),
        // castroMacosko's, read by the plugin from there
        implicit_factor: None,
        viscous_heating: true,
        melt: PhaseThermal {
            rho: s.rho,
            cp: th.specific_heat,
            lambda: th.conductivity,
        },
        air: Some(PhaseThermal {
            rho: th.air.density,
            cp: th.air.specific_heat,
            lambda: th.air.conductivity,
        }),
        cure: th.cure,
    };
    Some(energy.to_dict())
}

/// `samples`: the sampled fields at the sample sets' points, at every write.
fn samples(s: &Setup) -> Dict {
    Dict::new()
        .entry("type", Value::word("sets"))
        .entry("libs", Value::list([Value::string("libsampling.so")]))
        .entry("writeControl", Value::word("writeTime"))
        .entry("interpolationScheme", Value::word("cellPoint"))
        .entry("setFormat", Value::word("raw"))
        .entry("fields", Value::list(sampled_fields(s)))
        .entry("sets", Value::Raw(sample_sets_text(&s.sets)))
}

/// The sampled fields: `A`, `alpha.melt`, `U`, the passive orientations, and `T` and
/// `cure` of a thermal case.
fn sampled_fields(s: &Setup) -> Vec<Value> {
    let mut sampled = vec![
        Value::word("A"),
        Value::word("alpha.melt"),
        Value::word("U"),
    ];
    for (field, _) in &s.passive_specs {
        sampled.push(Value::word(field.clone()));
    }
    if s.case.thermal.is_some() {
        sampled.push(Value::word("T"));
        sampled.push(Value::word("cure"));
    }
    sampled
}

/// The sample sets as v1912 reads `sets`: a list `( name { ... } name { ... } )` of
/// point clouds.
fn sample_sets_text(sets: &[(String, Vec<[f64; 3]>)]) -> String {
    let mut text = String::from("(\n");
    for (name, pts) in sets {
        text.push_str(&format!(
            "            {name}\n            {{\n                type    cloud;\n                axis    xyz;\n                points\n                (\n"
        ));
        for p in pts {
            text.push_str(&format!(
                "                    ({:e} {:e} {:e})\n",
                p[0], p[1], p[2]
            ));
        }
        text.push_str("                );\n            }\n");
    }
    text.push_str("        )");
    text
}

/// `system/fvSchemes`.
pub(super) fn fv_schemes(s: &Setup, out: &Path) -> Result<(), PlateError> {
    let passive_specs = &s.passive_specs;
    let div = Dict::new()
            .entry("default", Value::word("none"))
            .entry(
                "div(rhoPhi,U)",
                Value::seq(["Gauss", "linearUpwind", "grad(U)"]),
            )
            .entry("div(phi,alpha)", Value::seq(["Gauss", "vanLeer"]))
            .entry("div(phirb,alpha)", Value::seq(["Gauss", "linear"]))
            .entry(
                "div(((rho*nuEff)*dev2(T(grad(U)))))",
                Value::seq(["Gauss", "linear"]),
            )
            // The orientation: linearUpwind (second order). On the centre-gated disk
            // against the exact streamline solution upwind's error along the flow was
            // 2e-2 at 1.1 mm cells whatever the cells across, linearUpwind's 1.3e-3
            // (docs/disk.md); on the standard plate (8 mm cells) the two differ by
            // 0.045-0.10 in A at CT1/CT2 (docs/plate.md). Unbounded: projection on.
            .comment("linearUpwind for the orientation: upwind's diffusion along the flow dominates its error")
            .entries(
                std::iter::once("A".to_string())
                    .chain(passive_specs.iter().map(|(f, _)| f.clone()))
                    .map(|f| {
                        let grad = format!("grad({f})");
                        (
                            format!("div(phi,{f})"),
                            Value::seq(["Gauss", "linearUpwind", grad.as_str()]),
                        )
                    }),
            )
            .entry("div(phi,T)", Value::seq(["Gauss", "upwind"]))
            .entry("div(phi,cure)", Value::seq(["Gauss", "upwind"]))
            .entry("div(tauFiber)", Value::seq(["Gauss", "linear"]));
    let schemes = case_files::fv_schemes(None, None, div);
    write(
        dictionary("fvSchemes", "system", schemes),
        &out.join("system/fvSchemes"),
    )?;

    Ok(())
}

/// `system/fvSolution`.
pub(super) fn fv_solution(out: &Path) -> Result<(), PlateError> {
    let solution = Dict::new()
        .sub(
            "solvers",
            Dict::new()
                .sub(
                    "alpha.melt.*",
                    Dict::new()
                        .entry("nAlphaCorr", 2)
                        .entry("nAlphaSubCycles", 1)
                        .entry("cAlpha", 1)
                        .entry("MULESCorr", Value::word("yes"))
                        .entry("nLimiterIter", 3)
                        .entry("solver", Value::word("smoothSolver"))
                        .entry("smoother", Value::word("symGaussSeidel"))
                        .entry("tolerance", 1e-10)
                        .entry("relTol", 0),
                )
                .sub("pcorr.*", linear_solver("GAMG", "DIC", 1e-9, 0.0))
                // v1912 uses the Final settings in every outer iteration when
                // nCorrectors is 1 (pisoControl::finalInnerIter). They must be tight:
                // MULES needs a divergence-free flux, and relTol 0.01 left local
                // continuity errors of 1e-3 that grew alpha to 1.003 and blew the run
                // up at 0.85 s (coarse, 50 cm^3/s).
                // PCG: GAMG needs 40-150 cycles here (thin cells, 100x viscosity
                // jump at the front) and was 3x slower per step.
                .sub("p_rgh", linear_solver("GAMG", "DIC", 1e-9, 0.01))
                .sub("p_rghFinal", linear_solver("PCG", "DIC", 1e-9, 0.0))
                .sub(
                    "(U|UFinal)",
                    linear_solver("smoothSolver", "symGaussSeidel", 1e-10, 0.01),
                )
                .sub("A.*", linear_solver("PBiCGStab", "DILU", 1e-12, 0.0))
                .sub("(T|cure)", linear_solver("PBiCGStab", "DILU", 1e-12, 0.0)),
        )
        .comment(
            "Viscous numbers nu dt/dx^2 of 1e3..1e5: PISO (one outer iteration) diverges,\n\
             so each step iterates momentum and pressure to convergence (SIMPLE-like,\n\
             under-relaxed, at most 50 outer iterations, 13.6 on average on the coarse fill).",
        )
        .sub(
            "PIMPLE",
            Dict::new()
                .entry("momentumPredictor", Value::word("yes"))
                .entry("nOuterCorrectors", 50)
                .entry("nCorrectors", 1)
                .entry("nNonOrthogonalCorrectors", 0)
                .sub(
                    "residualControl",
                    Dict::new()
                        .sub(
                            "U",
                            Dict::new()
                                .entry("tolerance", OUTER_TOLERANCE)
                                .entry("relTol", 0),
                        )
                        .sub(
                            "p_rgh",
                            Dict::new()
                                .entry("tolerance", OUTER_TOLERANCE)
                                .entry("relTol", 0),
                        ),
                ),
        )
        .comment(
            "The last outer iteration is relaxed like the others. Unrelaxed (Final factors 1)\n\
             it restarted p_rgh from an initial residual of 0.3-0.4 in every step (the\n\
             relaxed iterations had reached 4e-3), so the next step began off its fixed\n\
             point: at 11 cells across 39 % of the steps ran into the cap of 50 outer\n\
             iterations, at 13 and 17 across all of them until MULES failed. Relaxed, the\n\
             13-across fill converged in 4.0 outer iterations per step (docs/plate.md).\n\
             At convergence (residualControl) the factors do not change the solution.",
        )
        .sub(
            "relaxationFactors",
            Dict::new()
                .sub(
                    "fields",
                    Dict::new()
                        .entry("p_rgh", P_RELAXATION)
                        .entry("p_rghFinal", P_RELAXATION),
                )
                .sub(
                    "equations",
                    Dict::new()
                        .entry("U", U_RELAXATION)
                        .entry("UFinal", U_RELAXATION),
                ),
        );
    write(
        dictionary("fvSolution", "system", solution),
        &out.join("system/fvSolution"),
    )?;

    Ok(())
}

/// `system/decomposeParDict`.
pub(super) fn decompose_par_dict(out: &Path) -> Result<(), PlateError> {
    // Debian's scotch/metis/kahip are stubs: the cuboid's `simple` decomposition.
    write(
        crate::openfoam::scene::case_files::decompose_par_dict(2),
        &out.join("system/decomposeParDict"),
    )?;

    Ok(())
}
