/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

Class
    Foam::matrixImplicitFactor

Description
    The one place of the implicit factor k of a curing matrix: the solver's
    implicit viscosity is k nuMatrix. The castroMacosko viscosityModel, which
    makes the solver's viscosity k nuMatrix, publishes its implicitFactor
    as the registered uniformDimensionedScalarField implicitFactor(nuMatrix);
    the anisotropicViscosity fvOption (nuField), which subtracts k nuMatrix
    again, and the thermosetEnergy function object, which adds the implicit
    part back to the viscous heating, read it from there. Their own
    implicitFactor entry is only needed when no viscosity model publishes a
    factor (nuMatrix from elsewhere, e.g. readFields); given beside a
    published factor it must be the same number, else the run stops.

SourceFiles
    matrixImplicitFactor.C

\*---------------------------------------------------------------------------*/

#ifndef matrixImplicitFactor_H
#define matrixImplicitFactor_H

#include "objectRegistry.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                    Class matrixImplicitFactor Declaration
\*---------------------------------------------------------------------------*/

class matrixImplicitFactor
{
public:

    // Static Member Functions

        //- The name the factor of the field nuField is registered under,
        //  implicitFactor(nuField)
        static word objectName(const word& nuField);

        //- The factor published for nuField, if any (nullptr otherwise)
        static const scalar* published
        (
            const objectRegistry& db,
            const word& nuField
        );

        //- The implicit factor a reader of nuField uses: the published one,
        //  else its own entry (given: whether there is one) or 1.
        //  FatalError naming who when both are there and differ.
        static scalar lookup
        (
            const objectRegistry& db,
            const word& nuField,
            const bool given,
            const scalar entry,
            const string& who
        );
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
