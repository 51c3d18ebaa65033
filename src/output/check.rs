//! Checks of a snapshot before anything is written: lengths, indices, names, finiteness.

use std::path::Path;

use super::data::{Field, Snapshot};
use super::error::{OutputError, Result};
use super::options::{Group, SelectEntry, Selection};

/// Longest accepted name of a field, set or surface.
const MAX_NAME_LEN: usize = 64;

/// Whether `name` can be an HDF5 link name, an XDMF name and part of a file name:
/// 1 to 64 characters among `A-Z a-z 0-9 _ - .`, not starting with `.`.
pub(crate) fn name_problem(name: &str) -> Option<String> {
    if name.is_empty() || name.len() > MAX_NAME_LEN {
        return Some(format!("name must have 1 to {MAX_NAME_LEN} characters"));
    }
    if name.starts_with('.') {
        return Some("name must not start with `.`".into());
    }
    if let Some(c) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || "_-.".contains(*c)))
    {
        return Some(format!(
            "character {c:?} not allowed; use letters, digits, `_`, `-`, `.`"
        ));
    }
    None
}

fn invalid(path: &Path, place: impl Into<String>, reason: impl Into<String>) -> OutputError {
    OutputError::InvalidData {
        path: path.into(),
        place: place.into(),
        reason: reason.into(),
    }
}

fn check_name(path: &Path, place: &str, name: &str) -> Result<()> {
    match name_problem(name) {
        Some(r) => Err(invalid(path, place, format!("name {name:?}: {r}"))),
        None => Ok(()),
    }
}

fn check_unit(path: &Path, place: &str, unit: &str) -> Result<()> {
    if unit.trim().is_empty() || unit.contains('\0') {
        return Err(invalid(
            path,
            place,
            "unit must be a non-empty SI unit string (`1` if dimensionless)",
        ));
    }
    Ok(())
}

/// Checks a list of fields that must each have `items` items.
fn check_fields(path: &Path, place: &str, fields: &[Field], items: usize) -> Result<()> {
    for (i, f) in fields.iter().enumerate() {
        let p = format!("{place}[{}]", f.name);
        check_name(path, &p, &f.name)?;
        check_unit(path, &p, &f.unit)?;
        if fields[..i].iter().any(|g| g.name == f.name) {
            return Err(invalid(path, p, "two fields have this name"));
        }
        let want = items * f.kind.components();
        if f.values.len() != want {
            return Err(invalid(
                path,
                p,
                format!(
                    "{} values given, expected {items} items x {} components = {want}",
                    f.values.len(),
                    f.kind.components()
                ),
            ));
        }
        if let Some((index, value)) = f.values.first_non_finite() {
            return Err(OutputError::NonFinite {
                path: path.into(),
                place: p,
                index,
                value,
            });
        }
    }
    Ok(())
}

fn check_points(path: &Path, place: &str, points: &[[f64; 3]]) -> Result<()> {
    if let Some(i) = points.as_flattened().iter().position(|x| !x.is_finite()) {
        let value = points.as_flattened()[i].to_string();
        return Err(OutputError::NonFinite {
            path: path.into(),
            place: place.into(),
            index: i,
            value,
        });
    }
    Ok(())
}

fn check_indices(
    path: &Path,
    place: &str,
    indices: &[usize],
    bound: usize,
    what: &str,
) -> Result<()> {
    if let Some(i) = indices.iter().position(|&n| n >= bound) {
        return Err(invalid(
            path,
            format!("{place}[{i}]"),
            format!("{what} index {} out of range 0..{bound}", indices[i]),
        ));
    }
    Ok(())
}

/// Checks every part of `snap` and that each field the selection names exists.
pub(crate) fn check_snapshot(path: &Path, snap: &Snapshot, sel: &Selection) -> Result<()> {
    if !snap.time_s.is_finite() {
        return Err(OutputError::NonFinite {
            path: path.into(),
            place: "time_s".into(),
            index: 0,
            value: snap.time_s.to_string(),
        });
    }
    if let Some(g) = &snap.fluid {
        for a in 0..3 {
            if g.cells[a] == 0 {
                return Err(invalid(
                    path,
                    format!("fluid.cells[{a}]"),
                    "must be at least 1",
                ));
            }
            if !(g.spacing_m[a].is_finite() && g.spacing_m[a] > 0.0) {
                return Err(invalid(
                    path,
                    format!("fluid.spacing_m[{a}]"),
                    format!("{} m: must be finite and > 0", g.spacing_m[a]),
                ));
            }
            if !g.origin_m[a].is_finite() {
                return Err(invalid(
                    path,
                    format!("fluid.origin_m[{a}]"),
                    "must be finite",
                ));
            }
        }
        check_fields(path, "fluid.cell_fields", &g.cell_fields, g.cell_count())?;
    }
    if let Some(m) = &snap.solid {
        let npe = m.element_kind.nodes();
        if m.elements.len() % npe != 0 {
            return Err(invalid(
                path,
                "solid.elements",
                format!(
                    "length {} is not a multiple of {npe} ({:?})",
                    m.elements.len(),
                    m.element_kind
                ),
            ));
        }
        check_points(path, "solid.nodes_m", &m.nodes_m)?;
        check_indices(path, "solid.elements", &m.elements, m.nodes_m.len(), "node")?;
        let ne = m.element_count();
        for (i, s) in m.element_sets.iter().enumerate() {
            let p = format!("solid.element_sets[{}]", s.name);
            check_name(path, &p, &s.name)?;
            if m.element_sets[..i].iter().any(|t| t.name == s.name) {
                return Err(invalid(path, p, "two element sets have this name"));
            }
            check_indices(path, &p, &s.elements, ne, "element")?;
        }
        check_fields(path, "solid.node_fields", &m.node_fields, m.nodes_m.len())?;
        check_fields(path, "solid.element_fields", &m.element_fields, ne)?;
        if let Some(f) = m
            .node_fields
            .iter()
            .find(|f| m.element_fields.iter().any(|g| g.name == f.name))
        {
            return Err(invalid(
                path,
                format!("solid.element_fields[{}]", f.name),
                "a node field has the same name (ParaView would show one of them only)",
            ));
        }
    }
    for (i, s) in snap.surfaces.iter().enumerate() {
        let p = format!("surfaces[{}]", s.name);
        check_name(path, &p, &s.name)?;
        if snap.surfaces[..i].iter().any(|t| t.name == s.name) {
            return Err(invalid(path, p, "two surfaces have this name"));
        }
        check_points(path, &format!("{p}.vertices_m"), &s.vertices_m)?;
        check_indices(
            path,
            &format!("{p}.triangles"),
            s.triangles.as_flattened(),
            s.vertices_m.len(),
            "vertex",
        )?;
        check_fields(
            path,
            &format!("{p}.vertex_fields"),
            &s.vertex_fields,
            s.vertices_m.len(),
        )?;
        check_fields(
            path,
            &format!("{p}.face_fields"),
            &s.face_fields,
            s.triangles.len(),
        )?;
    }
    if let Some(p) = &snap.particles {
        let n = p.positions_m.len();
        if p.velocities_m_s.len() != n || p.alive.len() != n {
            return Err(invalid(
                path,
                "particles",
                format!(
                    "{n} positions but {} velocities and {} alive flags",
                    p.velocities_m_s.len(),
                    p.alive.len()
                ),
            ));
        }
        check_points(path, "particles.positions_m", &p.positions_m)?;
        check_points(path, "particles.velocities_m_s", &p.velocities_m_s)?;
    }
    if let Selection::Only(entries) = sel {
        for e in entries {
            check_selected_field_exists(path, snap, e)?;
        }
    }
    Ok(())
}

/// A selection entry naming a field of a group present in the snapshot must find that field
/// (this catches typos in the case's output section at the first snapshot).
fn check_selected_field_exists(path: &Path, snap: &Snapshot, e: &SelectEntry) -> Result<()> {
    let Some(want) = &e.field else { return Ok(()) };
    let names: Option<Vec<&str>> = match e.group {
        Group::Fluid => snap
            .fluid
            .as_ref()
            .map(|g| g.cell_fields.iter().map(|f| f.name.as_str()).collect()),
        Group::Solid => snap.solid.as_ref().map(|m| {
            m.node_fields
                .iter()
                .chain(&m.element_fields)
                .map(|f| f.name.as_str())
                .collect()
        }),
        Group::Surfaces => (!snap.surfaces.is_empty()).then(|| {
            snap.surfaces
                .iter()
                .flat_map(|s| s.vertex_fields.iter().chain(&s.face_fields))
                .map(|f| f.name.as_str())
                .collect()
        }),
        Group::Particles => None, // names checked at parse time
    };
    match names {
        Some(names) if !names.contains(&want.as_str()) => Err(OutputError::SelectedFieldMissing {
            path: path.into(),
            entry: format!("{}.{want}", e.group.name()),
            available: if names.is_empty() {
                "none".into()
            } else {
                names.join(", ")
            },
        }),
        _ => Ok(()),
    }
}
