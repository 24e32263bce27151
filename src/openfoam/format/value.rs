//! The value types of OpenFOAM fields, apart from the parser that produces them and the
//! field reader that uses them: [`ValueKind`] (components per value), [`Geometry`] and
//! [`FieldClass`] (`volSymmTensorField`, ...), [`FieldValues`] (`uniform` or `nonuniform`).
//!
//! Both [`crate::openfoam::format::parse`] (typed lists) and [`crate::openfoam::format::field`] (field files) depend on this
//! module, and it on neither, so the openfoam module graph has no cycle.

/// The value type of a field: how many components each cell has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ValueKind {
    Scalar,
    Vector,
    SphericalTensor,
    SymmTensor,
    Tensor,
}

impl ValueKind {
    /// Components per value: 1, 3, 1, 6, 9.
    pub fn n_components(self) -> usize {
        match self {
            ValueKind::Scalar | ValueKind::SphericalTensor => 1,
            ValueKind::Vector => 3,
            ValueKind::SymmTensor => 6,
            ValueKind::Tensor => 9,
        }
    }

    /// OpenFOAM's type name: `scalar`, `vector`, `sphericalTensor`, `symmTensor`, `tensor`.
    pub fn type_name(self) -> &'static str {
        match self {
            ValueKind::Scalar => "scalar",
            ValueKind::Vector => "vector",
            ValueKind::SphericalTensor => "sphericalTensor",
            ValueKind::SymmTensor => "symmTensor",
            ValueKind::Tensor => "tensor",
        }
    }

    /// The inverse of [`ValueKind::type_name`].
    pub fn from_type_name(s: &str) -> Option<Self> {
        Some(match s {
            "scalar" => ValueKind::Scalar,
            "vector" => ValueKind::Vector,
            "sphericalTensor" => ValueKind::SphericalTensor,
            "symmTensor" => ValueKind::SymmTensor,
            "tensor" => ValueKind::Tensor,
            _ => return None,
        })
    }

    fn class_part(self) -> &'static str {
        match self {
            ValueKind::Scalar => "Scalar",
            ValueKind::Vector => "Vector",
            ValueKind::SphericalTensor => "SphericalTensor",
            ValueKind::SymmTensor => "SymmTensor",
            ValueKind::Tensor => "Tensor",
        }
    }
}

/// Where a field lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Geometry {
    /// Cell centres (`vol...Field`).
    Vol,
    /// Faces (`surface...Field`).
    Surface,
    /// Points (`point...Field`).
    Point,
}

/// A field class such as `volSymmTensorField`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FieldClass {
    pub geometry: Geometry,
    pub kind: ValueKind,
}

impl FieldClass {
    pub const VOL_SCALAR: FieldClass = FieldClass::vol(ValueKind::Scalar);
    pub const VOL_VECTOR: FieldClass = FieldClass::vol(ValueKind::Vector);
    pub const VOL_SYMM_TENSOR: FieldClass = FieldClass::vol(ValueKind::SymmTensor);
    pub const VOL_TENSOR: FieldClass = FieldClass::vol(ValueKind::Tensor);

    /// The `vol...Field` class of `kind`.
    pub const fn vol(kind: ValueKind) -> Self {
        FieldClass {
            geometry: Geometry::Vol,
            kind,
        }
    }

    /// Parses `volScalarField`, `surfaceVectorField`, `pointSymmTensorField`, ...
    pub fn from_name(name: &str) -> Option<Self> {
        let (geometry, rest) = if let Some(r) = name.strip_prefix("vol") {
            (Geometry::Vol, r)
        } else if let Some(r) = name.strip_prefix("surface") {
            (Geometry::Surface, r)
        } else if let Some(r) = name.strip_prefix("point") {
            (Geometry::Point, r)
        } else {
            return None;
        };
        let kind = match rest.strip_suffix("Field")? {
            "Scalar" => ValueKind::Scalar,
            "Vector" => ValueKind::Vector,
            "SphericalTensor" => ValueKind::SphericalTensor,
            "SymmTensor" => ValueKind::SymmTensor,
            "Tensor" => ValueKind::Tensor,
            _ => return None,
        };
        Some(FieldClass { geometry, kind })
    }

    /// The OpenFOAM class name, e.g. `volSymmTensorField`.
    pub fn name(&self) -> String {
        let g = match self.geometry {
            Geometry::Vol => "vol",
            Geometry::Surface => "surface",
            Geometry::Point => "point",
        };
        format!("{g}{}Field", self.kind.class_part())
    }
}

impl std::fmt::Display for FieldClass {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

/// Values of an internal field or a patch.
#[derive(Debug, Clone, PartialEq)]
pub enum FieldValues {
    /// `uniform v`: one value (its components) for every cell.
    Uniform(Vec<f64>),
    /// `nonuniform List<T> ...`: flat, row-major (`data[i * n_components + c]`).
    NonUniform { n_components: usize, data: Vec<f64> },
}

impl FieldValues {
    /// Components per value.
    pub fn n_components(&self) -> usize {
        match self {
            FieldValues::Uniform(v) => v.len(),
            FieldValues::NonUniform { n_components, .. } => *n_components,
        }
    }

    /// Number of values of a non-uniform list; `None` for a uniform value.
    pub fn len(&self) -> Option<usize> {
        match self {
            FieldValues::Uniform(_) => None,
            FieldValues::NonUniform { n_components, data } => {
                Some(data.len().checked_div(*n_components).unwrap_or(0))
            }
        }
    }

    /// True for a non-uniform list with no values.
    pub fn is_empty(&self) -> bool {
        self.len() == Some(0)
    }

    /// The value of cell `i` (any `i` for a uniform value); `None` out of range.
    pub fn cell(&self, i: usize) -> Option<&[f64]> {
        match self {
            FieldValues::Uniform(v) => Some(v),
            FieldValues::NonUniform { n_components, data } => {
                let start = i.checked_mul(*n_components)?;
                data.get(start..start.checked_add(*n_components)?)
            }
        }
    }

    /// The flat values for `n` cells: a uniform value repeated, or a copy of the list.
    /// `None` when a non-uniform list does not have `n` values.
    pub fn expand(&self, n: usize) -> Option<Vec<f64>> {
        match self {
            FieldValues::Uniform(v) => Some(v.repeat(n)),
            FieldValues::NonUniform { data, .. } => (self.len() == Some(n)).then(|| data.clone()),
        }
    }
}
