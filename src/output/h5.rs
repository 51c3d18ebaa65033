//! The HDF5 layout of snapshot and time-series files, and the record of what was written
//! (used to write the XDMF).

use std::path::Path;

use hdf5::types::VarLenUnicode;
use hdf5::{Dataset, Group as H5Group, H5Type, Location};
use ndarray::{ArrayViewD, IxDyn};

use super::data::{Field, FieldValues, Snapshot, TimeSeries};
use super::error::{OutputError, Result};
use super::options::{Group, Selection};

/// Format name stored in the `format` attribute of a snapshot file's root.
pub const SNAPSHOT_FORMAT: &str = "systole-snapshot";
/// Format name stored in the `format` attribute of the time-series file's root.
pub const TIME_SERIES_FORMAT: &str = "systole-time-series";
/// Layout version stored in `format_version`; bump when the layout changes.
pub const FORMAT_VERSION: u32 = 1;

/// Unit string of dimensionless or non-physical datasets (indices, flags, text).
pub const UNIT_NONE: &str = "1";

/// Reference to one HDF5 dataset as XDMF needs it.
/// One of the writer's fixed XDMF names (an alias, so that serde's derive
/// does not take a `&'static str` field as borrowed from its input).
pub(crate) type StaticName = &'static str;

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct DataRef {
    /// Absolute path inside the file.
    pub h5_path: String,
    /// Dataset shape.
    pub dims: Vec<usize>,
    /// XDMF `NumberType`: `Float`, `Int` or `UInt`.
    #[serde(deserialize_with = "super::restart::interned")]
    pub number_type: StaticName,
    /// Bytes per value.
    pub precision: usize,
}

/// One XDMF attribute (a field).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct AttrRef {
    pub name: String,
    #[serde(deserialize_with = "super::restart::interned")]
    pub attribute_type: StaticName,
    /// `Node` or `Cell`.
    #[serde(deserialize_with = "super::restart::interned")]
    pub center: StaticName,
    pub data: DataRef,
}

/// The topology and geometry of one spatial part of a snapshot.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) enum Shape {
    /// Rectilinear grid: cells `[nz, ny, nx]`, node coordinate arrays x, y, z.
    Rect {
        cells_zyx: [usize; 3],
        coords_xyz: [DataRef; 3],
    },
    /// Unstructured mesh of one cell kind.
    Unstructured {
        #[serde(deserialize_with = "super::restart::interned")]
        topology_type: StaticName,
        nodes_per_element: usize,
        elements: usize,
        connectivity: DataRef,
        geometry: DataRef,
    },
}

/// What was written for one part (fluid, solid, a surface, particles).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct PartRecord {
    /// Grid name in XDMF: `fluid`, `solid`, `surface_<name>`, `particles`.
    pub name: String,
    pub shape: Shape,
    pub attributes: Vec<AttrRef>,
    /// Element sets as XDMF cell sets: (name, indices).
    pub sets: Vec<(String, DataRef)>,
}

pub(crate) fn h5err(path: &Path, op: impl Into<String>) -> impl FnOnce(hdf5::Error) -> OutputError {
    let path = path.to_path_buf();
    let op = op.into();
    move |source| OutputError::Hdf5 { path, op, source }
}

fn vlu(path: &Path, place: &str, s: &str) -> Result<VarLenUnicode> {
    s.parse::<VarLenUnicode>()
        .map_err(|e| OutputError::InvalidData {
            path: path.into(),
            place: place.into(),
            reason: format!("cannot be stored as an HDF5 string: {e}"),
        })
}

/// Writes a scalar string attribute.
pub(crate) fn write_str_attr(path: &Path, loc: &Location, name: &str, value: &str) -> Result<()> {
    let v = vlu(path, name, value)?;
    loc.new_attr::<VarLenUnicode>()
        .shape(())
        .create(name)
        .and_then(|a| a.write_scalar(&v))
        .map_err(h5err(path, format!("writing attribute {name}")))
}

fn write_attr<T: H5Type>(path: &Path, loc: &Location, name: &str, value: &T) -> Result<()> {
    loc.new_attr::<T>()
        .shape(())
        .create(name)
        .and_then(|a| a.write_scalar(value))
        .map_err(h5err(path, format!("writing attribute {name}")))
}

fn write_array_attr<T: H5Type>(path: &Path, loc: &Location, name: &str, value: &[T]) -> Result<()> {
    loc.new_attr::<T>()
        .shape(value.len())
        .create(name)
        .and_then(|a| a.write_raw(value))
        .map_err(h5err(path, format!("writing attribute {name}")))
}

/// Writes `data` with `shape` as dataset `name` of `group` with its `units` attribute.
fn write_dataset<T: H5Type>(
    path: &Path,
    group: &H5Group,
    name: &str,
    data: &[T],
    shape: &[usize],
    units: &str,
) -> Result<Dataset> {
    let full = format!("{}/{name}", group.name());
    let view =
        ArrayViewD::from_shape(IxDyn(shape), data).map_err(|e| OutputError::InvalidData {
            path: path.into(),
            place: full.clone(),
            reason: format!("{} values do not fit shape {shape:?}: {e}", data.len()),
        })?;
    let ds = group
        .new_dataset_builder()
        .with_data(&view)
        .create(name)
        .map_err(h5err(path, format!("writing dataset {full}")))?;
    write_str_attr(path, &ds, "units", units)?;
    Ok(ds)
}

fn create_group(path: &Path, parent: &H5Group, name: &str) -> Result<H5Group> {
    parent
        .create_group(name)
        .map_err(h5err(path, format!("creating group {name}")))
}

fn data_ref<T>(ds: &Dataset, number_type: &'static str) -> DataRef {
    DataRef {
        h5_path: ds.name(),
        dims: ds.shape(),
        number_type,
        precision: std::mem::size_of::<T>(),
    }
}

/// Writes one field; `lead` is the shape of the items (`[n]` or `[nz, ny, nx]`).
fn write_field(
    path: &Path,
    group: &H5Group,
    field: &Field,
    lead: &[usize],
    center: &'static str,
    location_label: &str,
) -> Result<AttrRef> {
    let mut shape = lead.to_vec();
    if field.kind.components() > 1 {
        shape.push(field.kind.components());
    }
    let (ds, data) = match &field.values {
        FieldValues::F32(v) => {
            let ds = write_dataset(path, group, &field.name, v, &shape, &field.unit)?;
            let r = data_ref::<f32>(&ds, "Float");
            (ds, r)
        }
        FieldValues::F64(v) => {
            let ds = write_dataset(path, group, &field.name, v, &shape, &field.unit)?;
            let r = data_ref::<f64>(&ds, "Float");
            (ds, r)
        }
    };
    write_str_attr(path, &ds, "kind", field.kind.label())?;
    write_str_attr(path, &ds, "center", location_label)?;
    Ok(AttrRef {
        name: field.name.clone(),
        attribute_type: field.kind.xdmf_attribute_type(),
        center,
        data,
    })
}

/// Where a list of fields lives: XDMF centre and the label stored in `center`.
#[derive(Clone, Copy)]
struct Placement {
    xdmf_center: &'static str,
    label: &'static str,
}

const CELL: Placement = Placement {
    xdmf_center: "Cell",
    label: "cell",
};
const NODE: Placement = Placement {
    xdmf_center: "Node",
    label: "node",
};
const ELEMENT: Placement = Placement {
    xdmf_center: "Cell",
    label: "element",
};
const VERTEX: Placement = Placement {
    xdmf_center: "Node",
    label: "vertex",
};
const FACE: Placement = Placement {
    xdmf_center: "Cell",
    label: "face",
};

/// Writes the selected `fields` into a new group `group_name` of `parent`.
fn write_fields(
    path: &Path,
    parent: &H5Group,
    group_name: &str,
    fields: &[Field],
    lead: &[usize],
    place: Placement,
    selected: impl Fn(&str) -> bool,
) -> Result<Vec<AttrRef>> {
    let g = create_group(path, parent, group_name)?;
    fields
        .iter()
        .filter(|f| selected(&f.name))
        .map(|f| write_field(path, &g, f, lead, place.xdmf_center, place.label))
        .collect()
}

fn points_dataset(
    path: &Path,
    g: &H5Group,
    name: &str,
    pts: &[[f64; 3]],
    units: &str,
) -> Result<DataRef> {
    let ds = write_dataset(path, g, name, pts.as_flattened(), &[pts.len(), 3], units)?;
    Ok(data_ref::<f64>(&ds, "Float"))
}

fn index_dataset(
    path: &Path,
    g: &H5Group,
    name: &str,
    idx: &[usize],
    shape: &[usize],
) -> Result<DataRef> {
    // i64 rather than u64: ParaView's XDMF reader is safest with signed 64-bit indices.
    let v: Vec<i64> = idx.iter().map(|&i| i as i64).collect();
    let ds = write_dataset(path, g, name, &v, shape, UNIT_NONE)?;
    Ok(data_ref::<i64>(&ds, "Int"))
}

/// Root attributes and datasets common to every file: format, version, code version, case text.
fn write_provenance(
    path: &Path,
    file: &hdf5::File,
    format: &str,
    case_text: &str,
    code_version: &str,
) -> Result<()> {
    write_str_attr(path, file, "format", format)?;
    write_attr(path, file, "format_version", &FORMAT_VERSION)?;
    write_str_attr(path, file, "code_version", code_version)?;
    let text = vlu(path, "case_toml", case_text)?;
    let ds = file
        .new_dataset::<VarLenUnicode>()
        .shape(())
        .create("case_toml")
        .and_then(|d| d.write_scalar(&text).map(|_| d))
        .map_err(h5err(path, "writing dataset /case_toml"))?;
    write_str_attr(path, &ds, "units", UNIT_NONE)?;
    Ok(())
}

/// Creates (truncating) an HDF5 file without HDF5's advisory file lock.
///
/// The lock buys nothing here: a file is written once, under a temporary name,
/// by one writer, and readers only open renamed, complete files. It does harm:
/// the library opens files without `O_CLOEXEC`, so a process spawned while a
/// file is open inherits the descriptor and its lock, and a reader then fails
/// with "unable to lock file" until that process exits; and locking fails
/// outright on some cluster file systems. Readers ([`summarize`](super::summarize),
/// h5py, ParaView) keep the default shared lock, which never conflicts with a
/// writer that takes none (and HDF5 refuses to open one file twice in a process
/// with different locking flags, so a reader must not differ from the crate's
/// default).
pub(crate) fn create_file(path: &Path) -> Result<hdf5::File> {
    hdf5::File::with_options()
        .with_fapl(|p| p.file_locking(false))
        .create(path)
        .map_err(h5err(path, "creating the file"))
}

/// Everything stored in a snapshot file besides the parts.
pub(crate) struct Provenance<'a> {
    pub case_text: &'a str,
    pub code_version: &'a str,
    pub index: usize,
}

/// Writes the complete snapshot file at `path` (a temporary name; the caller renames it).
/// Returns the record of every part written, for the XDMF.
pub(crate) fn write_snapshot_file(
    path: &Path,
    snap: &Snapshot,
    sel: &Selection,
    prov: &Provenance<'_>,
) -> Result<Vec<PartRecord>> {
    let file = create_file(path)?;
    write_provenance(
        path,
        &file,
        SNAPSHOT_FORMAT,
        prov.case_text,
        prov.code_version,
    )?;
    write_attr(path, &file, "snapshot_index", &(prov.index as u64))?;
    write_attr(path, &file, "time_s", &snap.time_s)?;
    write_dataset(path, &file, "time", &[snap.time_s], &[], "s")?;

    let mut parts = Vec::new();
    if let (Some(grid), true) = (&snap.fluid, sel.group_selected(Group::Fluid)) {
        let g = create_group(path, &file, "fluid")?;
        write_array_attr(path, &g, "origin_m", &grid.origin_m)?;
        write_array_attr(path, &g, "spacing_m", &grid.spacing_m)?;
        write_array_attr(path, &g, "cells", &grid.cells.map(|n| n as u64))?;
        let c = create_group(path, &g, "node_coordinates")?;
        let coord = |a: usize, name: &str| -> Result<DataRef> {
            let x: Vec<f64> = (0..=grid.cells[a])
                .map(|i| grid.origin_m[a] + i as f64 * grid.spacing_m[a])
                .collect();
            let ds = write_dataset(path, &c, name, &x, &[x.len()], "m")?;
            Ok(data_ref::<f64>(&ds, "Float"))
        };
        let coords_xyz = [coord(0, "x")?, coord(1, "y")?, coord(2, "z")?];
        let [nx, ny, nz] = grid.cells;
        let attributes = write_fields(
            path,
            &g,
            "cell_fields",
            &grid.cell_fields,
            &[nz, ny, nx],
            CELL,
            |n| sel.field_selected(Group::Fluid, n),
        )?;
        parts.push(PartRecord {
            name: "fluid".into(),
            shape: Shape::Rect {
                cells_zyx: [nz, ny, nx],
                coords_xyz,
            },
            attributes,
            sets: vec![],
        });
    }
    if let (Some(mesh), true) = (&snap.solid, sel.group_selected(Group::Solid)) {
        let g = create_group(path, &file, "solid")?;
        let npe = mesh.element_kind.nodes();
        let ne = mesh.element_count();
        write_str_attr(path, &g, "element_kind", mesh.element_kind.label())?;
        let geometry = points_dataset(path, &g, "nodes", &mesh.nodes_m, "m")?;
        let connectivity = index_dataset(path, &g, "elements", &mesh.elements, &[ne, npe])?;
        let sg = create_group(path, &g, "element_sets")?;
        let mut sets = Vec::with_capacity(mesh.element_sets.len());
        for s in &mesh.element_sets {
            sets.push((
                s.name.clone(),
                index_dataset(path, &sg, &s.name, &s.elements, &[s.elements.len()])?,
            ));
        }
        let mut attributes = write_fields(
            path,
            &g,
            "node_fields",
            &mesh.node_fields,
            &[mesh.nodes_m.len()],
            NODE,
            |n| sel.field_selected(Group::Solid, n),
        )?;
        attributes.extend(write_fields(
            path,
            &g,
            "element_fields",
            &mesh.element_fields,
            &[ne],
            ELEMENT,
            |n| sel.field_selected(Group::Solid, n),
        )?);
        parts.push(PartRecord {
            name: "solid".into(),
            shape: Shape::Unstructured {
                topology_type: mesh.element_kind.xdmf_topology(),
                nodes_per_element: npe,
                elements: ne,
                connectivity,
                geometry,
            },
            attributes,
            sets,
        });
    }
    if !snap.surfaces.is_empty() && sel.group_selected(Group::Surfaces) {
        let all = create_group(path, &file, "surfaces")?;
        for s in &snap.surfaces {
            let g = create_group(path, &all, &s.name)?;
            let geometry = points_dataset(path, &g, "vertices", &s.vertices_m, "m")?;
            let connectivity = index_dataset(
                path,
                &g,
                "triangles",
                s.triangles.as_flattened(),
                &[s.triangles.len(), 3],
            )?;
            let mut attributes = write_fields(
                path,
                &g,
                "vertex_fields",
                &s.vertex_fields,
                &[s.vertices_m.len()],
                VERTEX,
                |n| sel.field_selected(Group::Surfaces, n),
            )?;
            attributes.extend(write_fields(
                path,
                &g,
                "face_fields",
                &s.face_fields,
                &[s.triangles.len()],
                FACE,
                |n| sel.field_selected(Group::Surfaces, n),
            )?);
            parts.push(PartRecord {
                name: format!("surface_{}", s.name),
                shape: Shape::Unstructured {
                    topology_type: "Triangle",
                    nodes_per_element: 3,
                    elements: s.triangles.len(),
                    connectivity,
                    geometry,
                },
                attributes,
                sets: vec![],
            });
        }
    }
    if let (Some(p), true) = (&snap.particles, sel.group_selected(Group::Particles)) {
        let g = create_group(path, &file, "particles")?;
        let n = p.positions_m.len();
        let geometry = points_dataset(path, &g, "positions", &p.positions_m, "m")?;
        let ids: Vec<usize> = (0..n).collect();
        // XDMF's Polyvertex topology wants an explicit list of vertices.
        let connectivity = index_dataset(path, &g, "vertex_ids", &ids, &[n])?;
        let mut attributes = Vec::new();
        if sel.field_selected(Group::Particles, "velocities") {
            let data = points_dataset(path, &g, "velocities", &p.velocities_m_s, "m/s")?;
            attributes.push(AttrRef {
                name: "velocities".into(),
                attribute_type: "Vector",
                center: "Node",
                data,
            });
        }
        if sel.field_selected(Group::Particles, "alive") {
            let flags: Vec<u8> = p.alive.iter().map(|&a| u8::from(a)).collect();
            let ds = write_dataset(path, &g, "alive", &flags, &[n], UNIT_NONE)?;
            attributes.push(AttrRef {
                name: "alive".into(),
                attribute_type: "Scalar",
                center: "Node",
                data: data_ref::<u8>(&ds, "UInt"),
            });
        }
        parts.push(PartRecord {
            name: "particles".into(),
            shape: Shape::Unstructured {
                topology_type: "Polyvertex",
                nodes_per_element: 1,
                elements: n,
                connectivity,
                geometry,
            },
            attributes,
            sets: vec![],
        });
    }
    file.close().map_err(h5err(path, "closing the file"))?;
    Ok(parts)
}

/// Writes the time series as `/time_series/<column>` datasets (1-D, f64, with units).
pub(crate) fn write_time_series_file(
    path: &Path,
    ts: &TimeSeries,
    case_text: &str,
    code_version: &str,
) -> Result<()> {
    let file = create_file(path)?;
    write_provenance(path, &file, TIME_SERIES_FORMAT, case_text, code_version)?;
    let g = create_group(path, &file, "time_series")?;
    let order: Vec<&str> = ts.columns.iter().map(|c| c.name.as_str()).collect();
    write_str_attr(path, &g, "column_order", &order.join(","))?;
    for c in &ts.columns {
        write_dataset(path, &g, &c.name, &c.values, &[c.values.len()], &c.unit)?;
    }
    file.close().map_err(h5err(path, "closing the file"))?;
    Ok(())
}
