//! Plain-data snapshot types handed to the writer by the solvers.
//!
//! Everything is in SI units and every field carries its name and its unit
//! string (UDUNITS spelling: `m`, `m/s`, `Pa`, `1` for dimensionless). The
//! types own their data and know nothing of the solvers; a solver copies its
//! state into them at output time.
//!
//! Layout conventions (these are what the files store):
//!
//! - A field holds `n_items * components` values, item-major: the components
//!   of one item are contiguous. Vectors are $(x, y, z)$; symmetric tensors
//!   are stored as 6 components in the order $(xx, yy, zz, xy, yz, xz)$, the
//!   order of XDMF's `Tensor6` and ParaView.
//! - On a [`UniformGrid`] the cells are numbered $c = i + n_x (j + n_y k)$
//!   ($x$ fastest). The HDF5 dataset has shape `[n_z, n_y, n_x]` (scalar) or
//!   `[n_z, n_y, n_x, components]`, which is the same memory order.
//! - Element node ordering follows VTK (which XDMF follows).

/// Storage precision of a field's values.
#[derive(Debug, Clone, PartialEq)]
pub enum FieldValues {
    /// Single precision (halves the file size of fluid fields).
    F32(Vec<f32>),
    /// Double precision.
    F64(Vec<f64>),
}

impl FieldValues {
    /// Number of stored values.
    pub fn len(&self) -> usize {
        match self {
            FieldValues::F32(v) => v.len(),
            FieldValues::F64(v) => v.len(),
        }
    }

    /// Whether no value is stored.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Bytes per value (4 or 8).
    pub fn precision_bytes(&self) -> usize {
        match self {
            FieldValues::F32(_) => 4,
            FieldValues::F64(_) => 8,
        }
    }

    /// Index and text of the first NaN or infinite value, if any.
    pub fn first_non_finite(&self) -> Option<(usize, String)> {
        match self {
            FieldValues::F32(v) => v
                .iter()
                .position(|x| !x.is_finite())
                .map(|i| (i, v[i].to_string())),
            FieldValues::F64(v) => v
                .iter()
                .position(|x| !x.is_finite())
                .map(|i| (i, v[i].to_string())),
        }
    }
}

impl From<Vec<f32>> for FieldValues {
    fn from(v: Vec<f32>) -> Self {
        FieldValues::F32(v)
    }
}

impl From<Vec<f64>> for FieldValues {
    fn from(v: Vec<f64>) -> Self {
        FieldValues::F64(v)
    }
}

/// Tensor rank of a field, which fixes its number of components.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum FieldKind {
    /// One component.
    Scalar,
    /// Three components $(x, y, z)$.
    Vector,
    /// Six components $(xx, yy, zz, xy, yz, xz)$ of a symmetric tensor.
    SymmetricTensor,
}

impl FieldKind {
    /// Components per item: 1, 3 or 6.
    pub fn components(self) -> usize {
        match self {
            FieldKind::Scalar => 1,
            FieldKind::Vector => 3,
            FieldKind::SymmetricTensor => 6,
        }
    }

    /// XDMF `AttributeType`.
    pub fn xdmf_attribute_type(self) -> &'static str {
        match self {
            FieldKind::Scalar => "Scalar",
            FieldKind::Vector => "Vector",
            FieldKind::SymmetricTensor => "Tensor6",
        }
    }

    /// Name stored in the `kind` attribute of the dataset.
    pub fn label(self) -> &'static str {
        match self {
            FieldKind::Scalar => "scalar",
            FieldKind::Vector => "vector",
            FieldKind::SymmetricTensor => "symmetric_tensor",
        }
    }
}

/// A named field with its SI unit, one item per cell, node, element, vertex or face.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// Name, used as the HDF5 dataset name and the ParaView array name
    /// (letters, digits, `_`, `-`, `.`; no `/`).
    pub name: String,
    /// SI unit, UDUNITS spelling (`m/s`, `Pa`, `1/s`, `1`).
    pub unit: String,
    /// Scalar, vector or symmetric tensor.
    pub kind: FieldKind,
    /// `n_items * kind.components()` values, item-major.
    pub values: FieldValues,
}

impl Field {
    /// A field of any kind and precision.
    pub fn new(
        name: impl Into<String>,
        unit: impl Into<String>,
        kind: FieldKind,
        values: impl Into<FieldValues>,
    ) -> Self {
        Field {
            name: name.into(),
            unit: unit.into(),
            kind,
            values: values.into(),
        }
    }

    /// A scalar field.
    pub fn scalar(
        name: impl Into<String>,
        unit: impl Into<String>,
        values: impl Into<FieldValues>,
    ) -> Self {
        Self::new(name, unit, FieldKind::Scalar, values)
    }

    /// A vector field (3 components per item, item-major).
    pub fn vector(
        name: impl Into<String>,
        unit: impl Into<String>,
        values: impl Into<FieldValues>,
    ) -> Self {
        Self::new(name, unit, FieldKind::Vector, values)
    }

    /// A symmetric tensor field (6 components $(xx, yy, zz, xy, yz, xz)$ per item).
    pub fn symmetric_tensor(
        name: impl Into<String>,
        unit: impl Into<String>,
        values: impl Into<FieldValues>,
    ) -> Self {
        Self::new(name, unit, FieldKind::SymmetricTensor, values)
    }
}

/// The fluid lattice: a uniform Cartesian grid of cells with cell-centred fields.
///
/// Cell $(i, j, k)$ spans $[o_x + i\,h_x, o_x + (i+1)\,h_x] \times \dots$; its
/// centre is at $o + (i + \tfrac12, j + \tfrac12, k + \tfrac12) \odot h$.
#[derive(Debug, Clone, PartialEq)]
pub struct UniformGrid {
    /// Corner of cell (0, 0, 0), m.
    pub origin_m: [f64; 3],
    /// Cell size along x, y, z, m (positive).
    pub spacing_m: [f64; 3],
    /// Number of cells along x, y, z (positive).
    pub cells: [usize; 3],
    /// Cell-centred fields, cell $i + n_x (j + n_y k)$ first index.
    pub cell_fields: Vec<Field>,
}

impl UniformGrid {
    /// Total number of cells $n_x n_y n_z$.
    pub fn cell_count(&self) -> usize {
        self.cells.iter().product()
    }
}

/// Finite-element kinds the writer knows, with their XDMF topology names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum ElementKind {
    /// Linear tetrahedron, 4 nodes.
    Tet4,
    /// Quadratic tetrahedron, 10 nodes (VTK order: corners, then edges 01, 12, 02, 03, 13, 23).
    Tet10,
    /// Trilinear hexahedron, 8 nodes.
    Hex8,
    /// Serendipity hexahedron, 20 nodes (VTK order).
    Hex20,
    /// Triquadratic hexahedron, 27 nodes (VTK order).
    Hex27,
}

impl ElementKind {
    /// Nodes per element.
    pub fn nodes(self) -> usize {
        match self {
            ElementKind::Tet4 => 4,
            ElementKind::Tet10 => 10,
            ElementKind::Hex8 => 8,
            ElementKind::Hex20 => 20,
            ElementKind::Hex27 => 27,
        }
    }

    /// XDMF `TopologyType` (also what meshio and ParaView recognise).
    pub fn xdmf_topology(self) -> &'static str {
        match self {
            ElementKind::Tet4 => "Tetrahedron",
            ElementKind::Tet10 => "Tetrahedron_10",
            ElementKind::Hex8 => "Hexahedron",
            ElementKind::Hex20 => "Hexahedron_20",
            ElementKind::Hex27 => "Hexahedron_27",
        }
    }

    /// Name stored in the `element_kind` attribute.
    pub fn label(self) -> &'static str {
        match self {
            ElementKind::Tet4 => "Tet4",
            ElementKind::Tet10 => "Tet10",
            ElementKind::Hex8 => "Hex8",
            ElementKind::Hex20 => "Hex20",
            ElementKind::Hex27 => "Hex27",
        }
    }

    /// Inverse of [`label`](Self::label).
    pub fn from_label(label: &str) -> Option<Self> {
        [
            Self::Tet4,
            Self::Tet10,
            Self::Hex8,
            Self::Hex20,
            Self::Hex27,
        ]
        .into_iter()
        .find(|k| k.label() == label)
    }
}

/// A named set of elements, for example the elements of one actuator.
#[derive(Debug, Clone, PartialEq)]
pub struct ElementSet {
    /// Name (`actuator_0`, `septum`, ...).
    pub name: String,
    /// Element indices (0-based) into [`SolidMesh::elements`].
    pub elements: Vec<usize>,
}

/// The myocardium's finite-element mesh in its current (deformed) configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct SolidMesh {
    /// Node positions, m.
    pub nodes_m: Vec<[f64; 3]>,
    /// One element kind for the whole mesh.
    pub element_kind: ElementKind,
    /// Connectivity, `n_elements * element_kind.nodes()` 0-based node indices, element-major.
    pub elements: Vec<usize>,
    /// Named element sets (actuators, regions).
    pub element_sets: Vec<ElementSet>,
    /// Fields with one item per node (displacement, velocity, ...).
    pub node_fields: Vec<Field>,
    /// Fields with one item per element (stress, active tension, ...).
    pub element_fields: Vec<Field>,
}

impl SolidMesh {
    /// Number of elements.
    pub fn element_count(&self) -> usize {
        self.elements.len() / self.element_kind.nodes()
    }
}

/// A triangulated surface (endocardium, aortic wall) with per-vertex and per-face fields.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    /// Name, used as the HDF5 group `/surfaces/<name>` and in ParaView.
    pub name: String,
    /// Vertex positions, m.
    pub vertices_m: Vec<[f64; 3]>,
    /// Triangles as 0-based vertex indices, counter-clockwise seen from the outward normal.
    pub triangles: Vec<[usize; 3]>,
    /// One item per vertex.
    pub vertex_fields: Vec<Field>,
    /// One item per triangle (WSS, TAWSS, ...).
    pub face_fields: Vec<Field>,
}

/// Tracer particles.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Particles {
    /// Positions, m.
    pub positions_m: Vec<[f64; 3]>,
    /// Velocities, m/s.
    pub velocities_m_s: Vec<[f64; 3]>,
    /// Whether each particle is still in the domain (dead ones keep their last position).
    pub alive: Vec<bool>,
}

/// One state of the simulation to be written as a snapshot file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Snapshot {
    /// Simulated time, s.
    pub time_s: f64,
    /// Fluid grid and its cell fields.
    pub fluid: Option<UniformGrid>,
    /// Solid mesh and its fields.
    pub solid: Option<SolidMesh>,
    /// Surfaces, with distinct names.
    pub surfaces: Vec<Surface>,
    /// Tracer particles.
    pub particles: Option<Particles>,
}

/// A column of a [`TimeSeries`].
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Name, with the unit in it by convention (`lv_volume_m3`).
    pub name: String,
    /// SI unit (`m3`, `Pa`, `m3/s`, `deg`, `s`).
    pub unit: String,
    /// One value per row.
    pub values: Vec<f64>,
}

/// Scalars recorded over time: `time_s`, `lv_volume_m3`, `lv_pressure_pa`,
/// `aortic_pressure_pa`, `flow_m3_s`, `twist_deg`, and any others.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TimeSeries {
    /// Columns of equal length. By convention the first is `time_s`.
    pub columns: Vec<Column>,
}

impl TimeSeries {
    /// An empty series with the given `(name, unit)` columns.
    pub fn new<'a>(columns: impl IntoIterator<Item = (&'a str, &'a str)>) -> Self {
        TimeSeries {
            columns: columns
                .into_iter()
                .map(|(name, unit)| Column {
                    name: name.into(),
                    unit: unit.into(),
                    values: vec![],
                })
                .collect(),
        }
    }

    /// The usual heart columns: time, LV volume and pressure, aortic pressure, flow, twist.
    pub fn heart() -> Self {
        Self::new([
            ("time_s", "s"),
            ("lv_volume_m3", "m3"),
            ("lv_pressure_pa", "Pa"),
            ("aortic_pressure_pa", "Pa"),
            ("flow_m3_s", "m3/s"),
            ("twist_deg", "deg"),
        ])
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |c| c.values.len())
    }

    /// Appends one row, one value per column in column order.
    ///
    /// # Errors
    /// [`TimeSeriesRowError`] if the row length differs from the number of
    /// columns or a value is not finite; the series is left unchanged.
    pub fn push_row(&mut self, row: &[f64]) -> Result<(), TimeSeriesRowError> {
        if row.len() != self.columns.len() {
            return Err(TimeSeriesRowError::Length {
                given: row.len(),
                columns: self.columns.len(),
            });
        }
        if let Some(i) = row.iter().position(|v| !v.is_finite()) {
            return Err(TimeSeriesRowError::NonFinite {
                column: self.columns[i].name.clone(),
                value: row[i],
            });
        }
        for (c, &v) in self.columns.iter_mut().zip(row) {
            c.values.push(v);
        }
        Ok(())
    }
}

/// A bad row given to [`TimeSeries::push_row`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TimeSeriesRowError {
    /// Wrong number of values.
    #[error("time-series row has {given} values, but the series has {columns} columns")]
    Length {
        /// Values given.
        given: usize,
        /// Columns in the series.
        columns: usize,
    },
    /// NaN or infinite value.
    #[error("time-series column `{column}`: non-finite value {value}")]
    NonFinite {
        /// Column name.
        column: String,
        /// The value.
        value: f64,
    },
}
