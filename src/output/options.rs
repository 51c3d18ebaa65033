//! What to write: the output section of a case chooses groups and fields by name.

use super::error::{OutputError, Result};

/// The four snapshot groups.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    /// `/fluid`: the lattice and its cell fields.
    Fluid,
    /// `/solid`: the finite-element mesh and its fields.
    Solid,
    /// `/surfaces/<name>`: triangulated surfaces and their fields.
    Surfaces,
    /// `/particles`: tracer particles.
    Particles,
}

impl Group {
    /// Name used in selections and as the HDF5 group name.
    pub fn name(self) -> &'static str {
        match self {
            Group::Fluid => "fluid",
            Group::Solid => "solid",
            Group::Surfaces => "surfaces",
            Group::Particles => "particles",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        [
            Group::Fluid,
            Group::Solid,
            Group::Surfaces,
            Group::Particles,
        ]
        .into_iter()
        .find(|g| g.name() == s)
    }
}

/// One entry of a selection: a whole group (`"solid"`) or one field of it (`"fluid.velocity"`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SelectEntry {
    /// The group.
    pub group: Group,
    /// A field name, or `None` for every field of the group.
    pub field: Option<String>,
}

/// Which groups and fields go into the snapshot files.
///
/// The geometry of a selected group (grid coordinates, nodes and connectivity,
/// element sets, triangles, particle positions) is always written; the
/// selection only chooses the fields. A group is written if it is named alone
/// or if one of its fields is named. Field names are matched exactly; for
/// `solid` a name matches node and element fields, for `surfaces` vertex and
/// face fields of every surface, for `particles` the names are `velocities`
/// and `alive`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Selection {
    /// Everything the snapshot holds.
    #[default]
    All,
    /// Only the listed groups and fields.
    Only(Vec<SelectEntry>),
}

impl Selection {
    /// Parses entries such as `["fluid.velocity", "fluid.pressure", "solid", "particles"]`.
    ///
    /// # Errors
    /// [`OutputError::BadSelection`] for an unknown group, an empty field name
    /// or an empty list (which would write nothing: omit the selection instead).
    pub fn parse<S: AsRef<str>>(entries: &[S]) -> Result<Self> {
        if entries.is_empty() {
            return Err(OutputError::BadSelection {
                entry: String::new(),
                reason: "the selection is empty, so nothing would be written; list at least one \
                         group or field, or leave the selection out to write everything"
                    .into(),
            });
        }
        let mut out = Vec::with_capacity(entries.len());
        for e in entries {
            let e = e.as_ref();
            let (group, field) = match e.split_once('.') {
                Some((g, f)) => (g, Some(f)),
                None => (e, None),
            };
            let group = Group::parse(group).ok_or_else(|| OutputError::BadSelection {
                entry: e.into(),
                reason: format!(
                    "unknown group `{group}`; allowed: fluid, solid, surfaces, particles, \
                     optionally followed by `.<field>`"
                ),
            })?;
            if let Some(f) = field {
                if f.is_empty() || f.contains('/') {
                    return Err(OutputError::BadSelection {
                        entry: e.into(),
                        reason: "the field name after `.` must be non-empty and contain no `/`"
                            .into(),
                    });
                }
                if group == Group::Particles && f != "velocities" && f != "alive" {
                    return Err(OutputError::BadSelection {
                        entry: e.into(),
                        reason: "particle fields are `velocities` and `alive` (positions are \
                                 always written)"
                            .into(),
                    });
                }
            }
            out.push(SelectEntry {
                group,
                field: field.map(str::to_owned),
            });
        }
        Ok(Selection::Only(out))
    }

    /// Whether anything of `group` is written.
    pub fn group_selected(&self, group: Group) -> bool {
        match self {
            Selection::All => true,
            Selection::Only(v) => v.iter().any(|e| e.group == group),
        }
    }

    /// Whether field `name` of `group` is written.
    pub fn field_selected(&self, group: Group, name: &str) -> bool {
        match self {
            Selection::All => true,
            Selection::Only(v) => v
                .iter()
                .any(|e| e.group == group && e.field.as_deref().is_none_or(|f| f == name)),
        }
    }
}

/// Options of an [`OutputWriter`](super::OutputWriter).
///
/// The output frequency is not here: the time loop decides when to call
/// `write_snapshot` (the case's output section gives the interval).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputOptions {
    /// Which groups and fields to write.
    pub selection: Selection,
    /// Whether to delete earlier Systole output found in the run folder
    /// (only files this writer makes: `snap_*.h5`, `run.xdmf`, `run_*.xdmf`, `timeseries.h5`, their
    /// temporaries). When false, such files make [`OutputWriter::create`](super::OutputWriter::create) fail.
    pub overwrite: bool,
    /// Whether to `fsync` each file and the folder before and after the rename.
    /// Without it a power cut (not a kill) can lose recent snapshots. Default true.
    pub fsync: bool,
}

impl Default for OutputOptions {
    fn default() -> Self {
        OutputOptions {
            selection: Selection::All,
            overwrite: false,
            fsync: true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_and_match() {
        let s = Selection::parse(&["fluid.velocity", "solid", "particles.alive"]).unwrap();
        assert!(s.group_selected(Group::Fluid));
        assert!(s.field_selected(Group::Fluid, "velocity"));
        assert!(!s.field_selected(Group::Fluid, "pressure"));
        assert!(s.field_selected(Group::Solid, "anything"));
        assert!(!s.group_selected(Group::Surfaces));
        assert!(s.field_selected(Group::Particles, "alive"));
        assert!(!s.field_selected(Group::Particles, "velocities"));
    }

    #[test]
    fn bad_entries_are_named() {
        for bad in ["fluids", "fluid.", "particles.mass", ""] {
            let err = Selection::parse(&[bad]).unwrap_err();
            assert!(err.to_string().contains(&format!("`{bad}`")), "{err}");
        }
        assert!(Selection::parse::<&str>(&[]).is_err());
    }
}
