//! `0/`: the initial and boundary fields: `alpha.melt` (melt upstream of the sprue), `U`
//! (the inlet's volume flow), `p_rgh`, the orientation fields (quasi-isotropic), and with
//! the non-isothermal model `T` and `cure`.

use std::path::Path;

use crate::openfoam::format::dict::{Dict, FoamFileWriter, Value};
use crate::openfoam::scene::plate::{banner, patch, write, PlateError, Setup};
use crate::openfoam::scene::plate::{Symmetry, ThermosetMaterial};

/// The quasi-isotropic melt from the screw chamber (paper Sect. 3.3.2).
const ISOTROPIC: [f64; 6] = [1.0 / 3.0, 0.0, 0.0, 1.0 / 3.0, 0.0, 1.0 / 3.0];

/// A field file of `0/`. On a half or quarter model the symmetry planes take OpenFOAM's
/// constraint types (symmetryPlane) from `caseDicts/setConstraintTypes`.
fn field(
    s: &Setup,
    class: &str,
    name: &str,
    dims: [i32; 7],
    internal: Value,
    bf: Dict,
) -> FoamFileWriter {
    let bf = if s.case.symmetry == Symmetry::Full {
        bf
    } else {
        Dict::new()
            .raw("#includeEtc \"caseDicts/setConstraintTypes\"")
            .append(bf)
    };
    FoamFileWriter::new(class, name)
        .location("0")
        .banner(banner(name))
        .body(
            Dict::new()
                .entry("dimensions", Value::dimensions(dims))
                .blank()
                .entry("internalField", internal)
                .blank()
                .sub("boundaryField", bf),
        )
}

/// A scalar's boundary conditions: a value at the inlet, `walls` as given, and
/// inletOutlet at the vents (backflow takes `vent`).
fn scalar_bf(comment: Option<&str>, inlet: f64, walls: Dict, vent: f64) -> Dict {
    let mut d = Dict::new();
    if let Some(c) = comment {
        d = d.comment(c);
    }
    d.sub(
        "inlet",
        patch("fixedValue").entry("value", Value::uniform(&[inlet])),
    )
    .sub("walls", walls)
    .sub(
        "vents",
        patch("inletOutlet")
            .entry("inletValue", Value::uniform(&[vent]))
            .entry("value", Value::uniform(&[vent])),
    )
}

/// The initial melt fraction per cell: 1 above the nozzle's lower end (nozzle, head,
/// chamber), 0 in the sprue and the plate.
fn initial_alpha(s: &Setup) -> Vec<f64> {
    let z_melt = s.mesh.z_nozzle;
    s.mesh
        .cell_heights()
        .iter()
        .map(|&z| if z > z_melt { 1.0 } else { 0.0 })
        .collect()
}

/// `0/alpha.melt`.
pub(super) fn alpha(s: &Setup, out: &Path) -> Result<(), PlateError> {
    let alpha_bf = scalar_bf(None, 1.0, patch("zeroGradient"), 0.0);
    write(
        field(
            s,
            "volScalarField",
            "alpha.melt",
            [0; 7],
            Value::nonuniform_scalar(&initial_alpha(s)),
            alpha_bf,
        ),
        &out.join("0/alpha.melt"),
    )
}

/// `0/U`: at rest, the volume flow at the inlet.
pub(super) fn velocity(s: &Setup, out: &Path) -> Result<(), PlateError> {
    let zero3 = Value::uniform(&[0.0, 0.0, 0.0]);
    let u_bf = Dict::new()
        .sub(
            "inlet",
            // The inlet patch of a half or quarter model takes its share of the flow.
            patch("flowRateInletVelocity")
                .entry("volumetricFlowRate", s.q * s.case.symmetry.fraction())
                .entry("value", zero3.clone()),
        )
        .sub("walls", patch("noSlip"))
        .sub(
            "vents",
            patch("pressureInletOutletVelocity").entry("value", zero3.clone()),
        );
    write(
        field(
            s,
            "volVectorField",
            "U",
            [0, 1, -1, 0, 0, 0, 0],
            zero3,
            u_bf,
        ),
        &out.join("0/U"),
    )
}

/// `0/p_rgh`.
pub(super) fn pressure(s: &Setup, out: &Path) -> Result<(), PlateError> {
    let p_bf = Dict::new()
        .sub(
            "inlet",
            patch("fixedFluxPressure").entry("value", Value::uniform(&[0.0])),
        )
        .sub(
            "walls",
            patch("fixedFluxPressure").entry("value", Value::uniform(&[0.0])),
        )
        .sub(
            "vents",
            patch("totalPressure")
                .entry("p0", Value::uniform(&[0.0]))
                .entry("value", Value::uniform(&[0.0])),
        );
    write(
        field(
            s,
            "volScalarField",
            "p_rgh",
            [1, -1, -2, 0, 0, 0, 0],
            Value::uniform(&[0.0]),
            p_bf,
        ),
        &out.join("0/p_rgh"),
    )
}

/// `0/<name>`: an orientation field (the coupled `A` or a passive one), quasi-isotropic.
pub(super) fn orientation(s: &Setup, name: &str, out: &Path) -> Result<(), PlateError> {
    let a_bf = Dict::new()
        .comment("quasi-isotropic melt from the screw chamber (paper Sect. 3.3.2)")
        .sub(
            "inlet",
            patch("fixedValue").entry("value", Value::uniform(&ISOTROPIC)),
        )
        .sub("walls", patch("zeroGradient"))
        .sub("vents", patch("zeroGradient"));
    write(
        field(
            s,
            "volSymmTensorField",
            name,
            [0; 7],
            Value::uniform(&ISOTROPIC),
            a_bf,
        ),
        &out.join("0").join(name),
    )
}

/// `0/T`: melt at the inlet temperature upstream, the cavity (air) at the mould's.
pub(super) fn temperature(s: &Setup, th: &ThermosetMaterial, out: &Path) -> Result<(), PlateError> {
    let t0: Vec<f64> = initial_alpha(s)
        .iter()
        .map(|&a| {
            if a > 0.5 {
                th.temperature_inlet
            } else {
                th.temperature_wall
            }
        })
        .collect();
    let t_bf = scalar_bf(
        Some("paper Table 1 / Sect. 3.3.2: 120 C at the inlet, 175 C at the walls and outlet"),
        th.temperature_inlet,
        patch("fixedValue").entry("value", Value::uniform(&[th.temperature_wall])),
        th.temperature_wall,
    );
    write(
        field(
            s,
            "volScalarField",
            "T",
            [0, 0, 0, 1, 0, 0, 0],
            Value::nonuniform_scalar(&t0),
            t_bf,
        ),
        &out.join("0/T"),
    )
}

/// `0/cure`: uncured.
pub(super) fn cure(s: &Setup, out: &Path) -> Result<(), PlateError> {
    let cure_bf = scalar_bf(
        Some("uncured compound from the screw chamber"),
        0.0,
        patch("zeroGradient"),
        0.0,
    );
    write(
        field(
            s,
            "volScalarField",
            "cure",
            [0; 7],
            Value::uniform(&[0.0]),
            cure_bf,
        ),
        &out.join("0/cure"),
    )
}
