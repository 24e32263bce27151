/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

\*---------------------------------------------------------------------------*/

#include "matrixImplicitFactor.H"
#include "uniformDimensionedFields.H"
#include "error.H"

// * * * * * * * * * * * * * Static Member Functions * * * * * * * * * * * * //

Foam::word Foam::matrixImplicitFactor::objectName(const word& nuField)
{
    return "implicitFactor(" + nuField + ')';
}


const Foam::scalar* Foam::matrixImplicitFactor::published
(
    const objectRegistry& db,
    const word& nuField
)
{
    const uniformDimensionedScalarField* kPtr =
        db.findObject<uniformDimensionedScalarField>(objectName(nuField));
    return kPtr ? &kPtr->value() : nullptr;
}


Foam::scalar Foam::matrixImplicitFactor::lookup
(
    const objectRegistry& db,
    const word& nuField,
    const bool given,
    const scalar entry,
    const string& who
)
{
    const scalar* kPtr = published(db, nuField);
    if (!kPtr)
    {
        return given ? entry : scalar(1);
    }
    if (given && entry != *kPtr)
    {
        FatalErrorInFunction
            << who.c_str() << ": implicitFactor " << entry << " disagrees"
            << " with the " << objectName(nuField) << " = " << *kPtr
            << " (difference " << entry - *kPtr << ")"
            << " of the viscosity model that makes the solver's implicit"
            << " viscosity (castroMacosko's implicitFactor). Give the factor"
            << " once, in castroMacoskoCoeffs, and leave it out here"
            << exit(FatalError);
    }
    return *kPtr;
}


// ************************************************************************* //
