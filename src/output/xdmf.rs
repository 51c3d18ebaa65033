//! XDMF 3 sidecars: the XML that tells ParaView (and meshio) where the arrays are.

use std::fmt::Write;

use super::h5::{DataRef, PartRecord, Shape};

/// One complete snapshot as listed in the XDMF.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct SnapshotRecord {
    pub index: usize,
    pub time_s: f64,
    /// File name relative to the run folder (`snap_000012.h5`).
    pub file: String,
    pub parts: Vec<PartRecord>,
}

fn dims(d: &[usize]) -> String {
    if d.is_empty() {
        return "1".into();
    }
    d.iter()
        .map(|n| n.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

fn data_item(out: &mut String, indent: &str, file: &str, d: &DataRef) {
    let _ = writeln!(
        out,
        "{indent}<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"{}\" Format=\"HDF\">{file}:{}</DataItem>",
        dims(&d.dims),
        d.number_type,
        d.precision,
        d.h5_path
    );
}

/// Writes one part as a `Uniform` grid; `time` adds a `<Time>` child (for the per-part files).
fn uniform_grid(out: &mut String, indent: &str, file: &str, part: &PartRecord, time: Option<f64>) {
    let i2 = format!("{indent}  ");
    let i3 = format!("{indent}    ");
    let _ = writeln!(
        out,
        "{indent}<Grid Name=\"{}\" GridType=\"Uniform\">",
        part.name
    );
    if let Some(t) = time {
        let _ = writeln!(out, "{i2}<Time Value=\"{t:e}\"/>");
    }
    match &part.shape {
        Shape::Rect {
            cells_zyx,
            coords_xyz,
        } => {
            // Topology dimensions count nodes, slowest axis (z) first.
            let nodes = cells_zyx.map(|n| n + 1);
            let _ = writeln!(
                out,
                "{i2}<Topology TopologyType=\"3DRectMesh\" Dimensions=\"{}\"/>",
                dims(&nodes)
            );
            let _ = writeln!(out, "{i2}<Geometry GeometryType=\"VXVYVZ\">");
            for c in coords_xyz {
                data_item(out, &i3, file, c);
            }
            let _ = writeln!(out, "{i2}</Geometry>");
        }
        Shape::Unstructured {
            topology_type,
            nodes_per_element,
            elements,
            connectivity,
            geometry,
        } => {
            let _ = writeln!(
                out,
                "{i2}<Topology TopologyType=\"{topology_type}\" NumberOfElements=\"{elements}\" NodesPerElement=\"{nodes_per_element}\">"
            );
            data_item(out, &i3, file, connectivity);
            let _ = writeln!(out, "{i2}</Topology>");
            let _ = writeln!(out, "{i2}<Geometry GeometryType=\"XYZ\">");
            data_item(out, &i3, file, geometry);
            let _ = writeln!(out, "{i2}</Geometry>");
        }
    }
    for a in &part.attributes {
        let _ = writeln!(
            out,
            "{i2}<Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"{}\">",
            a.name, a.attribute_type, a.center
        );
        data_item(out, &i3, file, &a.data);
        let _ = writeln!(out, "{i2}</Attribute>");
    }
    for (name, d) in &part.sets {
        let _ = writeln!(out, "{i2}<Set Name=\"{name}\" SetType=\"Cell\">");
        data_item(out, &i3, file, d);
        let _ = writeln!(out, "{i2}</Set>");
    }
    let _ = writeln!(out, "{indent}</Grid>");
}

/// Whether XDMF can show the part (ParaView rejects empty unstructured topologies).
fn drawable(part: &PartRecord) -> bool {
    match &part.shape {
        Shape::Rect { .. } => true,
        Shape::Unstructured { elements, .. } => *elements > 0,
    }
}

fn header(out: &mut String, code_version: &str, what: &str) {
    let _ = writeln!(out, "<?xml version=\"1.0\" encoding=\"utf-8\"?>");
    let _ = writeln!(
        out,
        "<!-- Systole {} output: {what}. Lists only complete snapshots; rewritten atomically after each. -->",
        code_version.replace("--", "- -")
    );
    let _ = writeln!(out, "<Xdmf Version=\"3.0\">");
    let _ = writeln!(out, "  <Domain>");
}

fn footer(out: &mut String) {
    let _ = writeln!(out, "  </Domain>");
    let _ = writeln!(out, "</Xdmf>");
}

/// `run.xdmf`: a temporal collection whose steps are spatial collections of every part.
pub(crate) fn run_xdmf(code_version: &str, snaps: &[SnapshotRecord]) -> String {
    let mut out = String::new();
    header(
        &mut out,
        code_version,
        "all parts, open this one in ParaView",
    );
    let _ = writeln!(
        out,
        "    <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">"
    );
    for s in snaps {
        let _ = writeln!(
            out,
            "      <Grid Name=\"snap_{:06}\" GridType=\"Collection\" CollectionType=\"Spatial\">",
            s.index
        );
        let _ = writeln!(out, "        <Time Value=\"{:e}\"/>", s.time_s);
        for p in s.parts.iter().filter(|p| drawable(p)) {
            uniform_grid(&mut out, "        ", &s.file, p, None);
        }
        let _ = writeln!(out, "      </Grid>");
    }
    let _ = writeln!(out, "    </Grid>");
    footer(&mut out);
    out
}

/// `run_<part>.xdmf`: a temporal collection of uniform grids of one part, the layout
/// meshio's `TimeSeriesReader` reads (mesh from the first step, attributes from each).
pub(crate) fn part_xdmf(code_version: &str, part_name: &str, snaps: &[SnapshotRecord]) -> String {
    let mut out = String::new();
    header(&mut out, code_version, &format!("part `{part_name}` alone"));
    let _ = writeln!(
        out,
        "    <Grid Name=\"{part_name}\" GridType=\"Collection\" CollectionType=\"Temporal\">"
    );
    for s in snaps {
        for p in s
            .parts
            .iter()
            .filter(|p| p.name == part_name && drawable(p))
        {
            uniform_grid(&mut out, "      ", &s.file, p, Some(s.time_s));
        }
    }
    let _ = writeln!(out, "    </Grid>");
    footer(&mut out);
    out
}
