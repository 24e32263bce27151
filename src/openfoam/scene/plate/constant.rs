//! `constant/`: transportProperties (melt and pseudo-air), turbulenceProperties, g, and
//! fvOptions (the plugin's `anisotropicViscosity`).

use std::path::Path;

use crate::openfoam::format::dict::{Dict, FoamFileWriter, Value};
use crate::openfoam::plugin::{
    AnisotropicViscosity, CastroMacoskoDict, MatrixViscosity, STABILITY_MARGIN,
};
use crate::openfoam::scene::plate::{
    banner, dictionary, write, PlateError, Setup, AIR_VISCOSITY_RATIO,
};

/// `constant/transportProperties`: the melt's implicit viscosity (Newtonian or
/// Castro-Macosko) and the pseudo-air.
pub(super) fn transport_properties(s: &Setup, out: &Path) -> Result<(), PlateError> {
    let case = s.case;
    let (rho, nu_m, nu_impl, implicit_factor) = (s.rho, s.nu_m, s.nu_impl, s.implicit_factor);
    let melt_transport = match &case.thermal {
        None => Dict::new()
            .entry("transportModel", Value::word("Newtonian"))
            .entry("nu", nu_impl)
            .entry("rho", rho),
        Some(th) => {
            let coeffs = CastroMacoskoDict {
                model: th.viscosity,
                rho,
                implicit_factor,
                t_default: th.temperature_inlet,
            };
            Dict::new()
                .entry("transportModel", Value::word("castroMacosko"))
                .sub("castroMacoskoCoeffs", coeffs.to_dict())
                .entry("rho", rho)
        }
    };
    let transport = Dict::new()
        .entry("phases", Value::list(["melt", "air"]))
        .blank()
        .comment(format!(
            "melt: nu is the part of the viscous stress the solver treats implicitly.\n{}",
            match (case.anisotropic, case.thermal.is_some()) {
                (true, false) => format!(
                    "With the fiber stress it is the stabilising value {nu_impl:.6} m2/s ({STABILITY_MARGIN} x the\nlargest effective viscosity of eqs. 9-11 for matrix nu {nu_m:.6} m2/s); the\nfvOption adds the rest explicitly, so that the sum is eq. 9."
                ),
                (false, false) => "Newtonian matrix: nu = eta/rho.".to_string(),
                (true, true) => format!(
                    "Castro-Macosko matrix viscosity nuMatrix(T, shear rate, cure); the solver's\nviscosity is {implicit_factor:.4} x nuMatrix ({STABILITY_MARGIN} x the largest effective\nviscosity of eqs. 9-11 over the matrix's), the fvOption adds the rest explicitly.\nThe factor is given once, as castroMacosko's implicitFactor: the fvOption and\nthermosetEnergy read it from there (implicitFactor(nuMatrix))."
                ),
                (false, true) => "Castro-Macosko matrix viscosity nuMatrix(T, shear rate, cure).".to_string(),
            }
        ))
        .sub("melt", melt_transport)
        .comment(format!(
            "air: a pseudo-air of the melt's density and 1/{AIR_VISCOSITY_RATIO} of its matrix viscosity.\n\
             Real air (rho 1, nu 1.5e-5) gives spurious interface velocities of 10x the\n\
             flow (time steps of 1e-6 s); in this creeping flow the air's inertia is\n\
             irrelevant and its viscous resistance is ~1 % of the melt's."
        ))
        .sub(
            "air",
            Dict::new()
                .entry("transportModel", Value::word("Newtonian"))
                .entry("nu", nu_m / AIR_VISCOSITY_RATIO)
                .entry("rho", rho),
        )
        .blank()
        .entry("sigma", 0);
    write(
        dictionary("transportProperties", "constant", transport),
        &out.join("constant/transportProperties"),
    )?;
    Ok(())
}

/// `constant/turbulenceProperties`: laminar.
pub(super) fn turbulence_properties(out: &Path) -> Result<(), PlateError> {
    write(
        dictionary(
            "turbulenceProperties",
            "constant",
            Dict::new().entry("simulationType", Value::word("laminar")),
        ),
        &out.join("constant/turbulenceProperties"),
    )?;
    Ok(())
}

/// `constant/g`.
pub(super) fn gravity(out: &Path) -> Result<(), PlateError> {
    let g = FoamFileWriter::new("uniformDimensionedVectorField", "g")
        .location("constant")
        .banner(banner("g: gravity neglected (Re << 1, viscosity 1e3 Pa s)"))
        .body(
            Dict::new()
                .entry("dimensions", Value::dimensions([0, 1, -2, 0, 0, 0, 0]))
                .entry("value", Value::list([0.0, 0.0, 0.0])),
        );
    write(g, &out.join("constant/g"))?;
    Ok(())
}

/// `constant/fvOptions`: the anisotropic viscosity (empty when Newtonian).
pub(super) fn fv_options(s: &Setup, out: &Path) -> Result<(), PlateError> {
    let case = s.case;
    let (phi, r_geom, nu_m, nu_impl) = (s.phi, s.r_geom, s.nu_m, s.nu_impl);
    let mut fvopt = Dict::new();
    if case.anisotropic {
        let option = AnisotropicViscosity {
            fields: vec!["U".into()],
            a: "A".into(),
            volume_fraction: phi,
            aspect_ratio: r_geom,
            phase: Some("alpha.melt".into()),
            matrix: match &case.thermal {
                None => MatrixViscosity::Constant {
                    nu: nu_m,
                    nu_implicit: Some(nu_impl),
                },
                // The factor: castroMacosko's (it publishes it, the option reads it)
                Some(_) => MatrixViscosity::Field {
                    nu_field: "nuMatrix",
                    implicit_factor: None,
                },
            },
            viscosity_form: case.params.fiber.viscosity_form,
        };
        fvopt.push_sub("fiberViscosity", option.to_dict());
    }
    write(
        dictionary("fvOptions", "constant", fvopt),
        &out.join("constant/fvOptions"),
    )?;

    Ok(())
}
