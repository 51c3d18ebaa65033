//! Round trip of every field kind through HDF5 (read back with the hdf5 crate),
//! the XDMF index, selections, bad data, kill safety and path refusal.

mod output_support;

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use hdf5::types::VarLenUnicode;
use output_support as sup;
use systole::output::{
    ElementKind, OutputError, OutputOptions, OutputWriter, Selection, Snapshot, resolve_run_dir,
    summarize,
};

fn units(ds: &hdf5::Dataset) -> String {
    ds.attr("units")
        .unwrap()
        .read_scalar::<VarLenUnicode>()
        .unwrap()
        .as_str()
        .to_owned()
}

fn str_attr(loc: &hdf5::Location, name: &str) -> String {
    loc.attr(name)
        .unwrap()
        .read_scalar::<VarLenUnicode>()
        .unwrap()
        .as_str()
        .to_owned()
}

#[test]
fn every_field_kind_round_trips_through_hdf5() {
    let dir = tempfile::tempdir().unwrap();
    let t = 2e-3;
    let w = sup::write_run(dir.path(), 3, ElementKind::Tet4);
    assert_eq!(w.snapshot_count(), 3);
    let snap = sup::snapshot(t, ElementKind::Tet4);
    let f = hdf5::File::open(dir.path().join("snap_000002.h5")).unwrap();

    // Provenance.
    assert_eq!(str_attr(&f, "format"), "systole-snapshot");
    assert_eq!(
        f.attr("format_version")
            .unwrap()
            .read_scalar::<u32>()
            .unwrap(),
        1
    );
    assert_eq!(str_attr(&f, "code_version"), sup::CODE_VERSION);
    assert_eq!(
        f.attr("snapshot_index")
            .unwrap()
            .read_scalar::<u64>()
            .unwrap(),
        2
    );
    assert_eq!(f.attr("time_s").unwrap().read_scalar::<f64>().unwrap(), t);
    let case = f.dataset("case_toml").unwrap();
    assert_eq!(
        case.read_scalar::<VarLenUnicode>().unwrap().as_str(),
        sup::CASE_TEXT
    );
    assert_eq!(f.dataset("time").unwrap().read_scalar::<f64>().unwrap(), t);
    assert_eq!(units(&f.dataset("time").unwrap()), "s");

    // Fluid: geometry attributes, node coordinates, f64 scalar, f32 vector, f64 tensor.
    let grid = snap.fluid.as_ref().unwrap();
    let g = f.group("fluid").unwrap();
    assert_eq!(
        g.attr("origin_m").unwrap().read_raw::<f64>().unwrap(),
        grid.origin_m
    );
    assert_eq!(
        g.attr("spacing_m").unwrap().read_raw::<f64>().unwrap(),
        grid.spacing_m
    );
    assert_eq!(
        g.attr("cells").unwrap().read_raw::<u64>().unwrap(),
        [5, 4, 3]
    );
    let y = g.dataset("node_coordinates/y").unwrap();
    assert_eq!(units(&y), "m");
    let y = y.read_raw::<f64>().unwrap();
    assert_eq!(y.len(), 5);
    approx::assert_relative_eq!(y[4], 0.002 + 4.0 * 0.002, epsilon = 1e-15);
    let [nx, ny, nz] = sup::FLUID_CELLS;
    let p = g.dataset("cell_fields/pressure").unwrap();
    assert_eq!(p.shape(), [nz, ny, nx]);
    assert_eq!(units(&p), "Pa");
    assert_eq!(str_attr(&p, "kind"), "scalar");
    assert!(p.dtype().unwrap().is::<f64>());
    let p = p.read::<f64, ndarray::Ix3>().unwrap();
    let u = g.dataset("cell_fields/velocity").unwrap();
    assert_eq!(u.shape(), [nz, ny, nx, 3]);
    assert!(u.dtype().unwrap().is::<f32>(), "f32 fields must stay f32");
    assert_eq!(units(&u), "m/s");
    let u = u.read::<f32, ndarray::Ix4>().unwrap();
    for (i, j, k) in [(0, 0, 0), (4, 0, 0), (0, 3, 0), (0, 0, 2), (3, 2, 1)] {
        assert_eq!(
            p[[k, j, i]],
            sup::fluid_pressure(i, j, k, t),
            "pressure at {i} {j} {k}"
        );
        for c in 0..3 {
            assert_eq!(u[[k, j, i, c]], sup::fluid_velocity(i, j, k, c, t));
        }
    }
    let s = g.dataset("cell_fields/viscous_stress").unwrap();
    assert_eq!(s.shape(), [nz, ny, nx, 6]);
    assert_eq!(str_attr(&s, "kind"), "symmetric_tensor");
    let s = s.read::<f64, ndarray::Ix4>().unwrap();
    assert_eq!(s[[2, 1, 3, 5]], 6.0 * sup::fluid_pressure(3, 1, 2, t));

    // Solid: nodes, connectivity, sets, node and element fields.
    let mesh = snap.solid.as_ref().unwrap();
    let g = f.group("solid").unwrap();
    assert_eq!(str_attr(&g, "element_kind"), "Tet4");
    let nodes = g.dataset("nodes").unwrap();
    assert_eq!(nodes.shape(), [27, 3]);
    assert_eq!(units(&nodes), "m");
    assert_eq!(
        nodes.read_raw::<f64>().unwrap(),
        mesh.nodes_m.as_flattened()
    );
    let el = g.dataset("elements").unwrap();
    assert_eq!(el.shape(), [48, 4]);
    assert_eq!(units(&el), "1");
    let el: Vec<usize> = el
        .read_raw::<i64>()
        .unwrap()
        .into_iter()
        .map(|i| i as usize)
        .collect();
    assert_eq!(el, mesh.elements);
    for set in &mesh.element_sets {
        let d = g.dataset(&format!("element_sets/{}", set.name)).unwrap();
        let got: Vec<usize> = d
            .read_raw::<i64>()
            .unwrap()
            .into_iter()
            .map(|i| i as usize)
            .collect();
        assert_eq!(got, set.elements);
    }
    let disp = g.dataset("node_fields/displacement").unwrap();
    assert_eq!((disp.shape(), units(&disp)), (vec![27, 3], "m".to_owned()));
    assert_eq!(
        disp.read_raw::<f64>().unwrap(),
        match &mesh.node_fields[0].values {
            systole::output::FieldValues::F64(v) => v.clone(),
            _ => unreachable!(),
        }
    );
    let ten = g.dataset("element_fields/active_tension").unwrap();
    assert_eq!(ten.shape(), [48]);
    assert_eq!(ten.read_raw::<f64>().unwrap()[47], 48.0e3 * (1.0 + t));
    let strain = g.dataset("element_fields/green_strain").unwrap();
    assert_eq!(
        (strain.shape(), units(&strain)),
        (vec![48, 6], "1".to_owned())
    );
    assert_eq!(strain.read_raw::<f32>().unwrap()[7], 7.0e-3 + t as f32);

    // Surfaces: vertices, triangles, per-vertex and per-face fields.
    let surf = &snap.surfaces[0];
    let g = f.group("surfaces/endocardium").unwrap();
    assert_eq!(
        g.dataset("vertices").unwrap().read_raw::<f64>().unwrap(),
        surf.vertices_m.as_flattened()
    );
    let tri = g.dataset("triangles").unwrap();
    assert_eq!(tri.shape(), [12, 3]);
    let tri: Vec<usize> = tri
        .read_raw::<i64>()
        .unwrap()
        .into_iter()
        .map(|i| i as usize)
        .collect();
    assert_eq!(tri, surf.triangles.as_flattened());
    let wp = g.dataset("vertex_fields/wall_pressure").unwrap();
    assert_eq!((wp.shape(), units(&wp)), (vec![12], "Pa".to_owned()));
    let wss = g.dataset("face_fields/wss").unwrap();
    assert_eq!((wss.shape(), units(&wss)), (vec![12, 3], "Pa".to_owned()));
    assert_eq!(wss.read_raw::<f32>().unwrap()[35], 3.5 + t as f32);
    assert!(f.group("surfaces/aortic_root").is_ok());

    // Particles.
    let g = f.group("particles").unwrap();
    let parts = snap.particles.as_ref().unwrap();
    assert_eq!(
        g.dataset("positions").unwrap().read_raw::<f64>().unwrap(),
        parts.positions_m.as_flattened()
    );
    let v = g.dataset("velocities").unwrap();
    assert_eq!(units(&v), "m/s");
    assert_eq!(
        v.read_raw::<f64>().unwrap(),
        parts.velocities_m_s.as_flattened()
    );
    let alive: Vec<bool> = g
        .dataset("alive")
        .unwrap()
        .read_raw::<u8>()
        .unwrap()
        .iter()
        .map(|&a| a == 1)
        .collect();
    assert_eq!(alive, parts.alive);

    // Time series.
    let ts = hdf5::File::open(dir.path().join("timeseries.h5")).unwrap();
    assert_eq!(str_attr(&ts, "format"), "systole-time-series");
    assert_eq!(
        str_attr(&ts.group("time_series").unwrap(), "column_order")
            .split(',')
            .count(),
        6
    );
    let pr = ts.dataset("time_series/lv_pressure_pa").unwrap();
    assert_eq!(units(&pr), "Pa");
    let pr = pr.read_raw::<f64>().unwrap();
    assert_eq!(pr.len(), 30);
    assert_eq!(pr[29], 1.6e4 * 29e-3);
    assert_eq!(
        units(&ts.dataset("time_series/lv_volume_m3").unwrap()),
        "m3"
    );

    // Every dataset of every file carries units, the case text and the code version.
    for name in [
        "snap_000000.h5",
        "snap_000001.h5",
        "snap_000002.h5",
        "timeseries.h5",
    ] {
        let s = summarize(dir.path().join(name)).unwrap();
        assert_eq!(s.datasets_without_units().count(), 0, "{name}:\n{s}");
        assert_eq!(s.code_version.as_deref(), Some(sup::CODE_VERSION));
        assert_eq!(s.case_toml_bytes, Some(sup::CASE_TEXT.len()));
    }
}

#[test]
fn xdmf_lists_every_array_with_its_hdf5_shape() {
    let dir = tempfile::tempdir().unwrap();
    sup::write_run(dir.path(), 2, ElementKind::Hex8);
    let text = std::fs::read_to_string(dir.path().join("run.xdmf")).unwrap();
    assert!(text.contains("GridType=\"Collection\" CollectionType=\"Temporal\""));
    assert_eq!(text.matches("CollectionType=\"Spatial\"").count(), 2);
    assert!(text.contains("TopologyType=\"3DRectMesh\" Dimensions=\"4 5 6\""));
    assert!(
        text.contains("TopologyType=\"Hexahedron\" NumberOfElements=\"8\" NodesPerElement=\"8\"")
    );
    assert!(text.contains("TopologyType=\"Polyvertex\""));
    assert!(text.contains("<Set Name=\"actuator_1\" SetType=\"Cell\">"));
    assert!(text.contains("AttributeType=\"Tensor6\" Center=\"Cell\""));
    let refs = sup::xdmf_refs(&text);
    // 2 snapshots x (fluid 3 coords + 3 fields, solid 2 + 3 fields + 2 sets,
    // 2 surfaces x (2 + 3 fields), particles 2 + 2 fields).
    assert_eq!(refs.len(), 2 * (6 + 7 + 10 + 4));
    for (dims, file, path) in &refs {
        let f = hdf5::File::open(dir.path().join(file)).unwrap();
        let ds = f
            .dataset(path)
            .unwrap_or_else(|e| panic!("{file}:{path}: {e}"));
        assert_eq!(&ds.shape(), dims, "{file}:{path}");
        assert!(!units(&ds).is_empty());
    }
    for part in [
        "solid",
        "surface_endocardium",
        "surface_aortic_root",
        "particles",
    ] {
        let t = std::fs::read_to_string(dir.path().join(format!("run_{part}.xdmf"))).unwrap();
        assert_eq!(t.matches("GridType=\"Uniform\"").count(), 2, "{part}");
        assert_eq!(sup::listed_files(&t), ["snap_000000.h5", "snap_000001.h5"]);
    }
    assert!(!dir.path().join("run_fluid.xdmf").exists());
}

#[test]
fn every_element_kind_round_trips_with_its_xdmf_topology() {
    for (kind, topo, nodes) in [
        (ElementKind::Tet4, "Tetrahedron", 4),
        (ElementKind::Tet10, "Tetrahedron_10", 10),
        (ElementKind::Hex8, "Hexahedron", 8),
        (ElementKind::Hex20, "Hexahedron_20", 20),
        (ElementKind::Hex27, "Hexahedron_27", 27),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let mut w = OutputWriter::create(dir.path(), "", "v", OutputOptions::default()).unwrap();
        let mesh = sup::solid(kind, 1, 0.0);
        let snap = Snapshot {
            time_s: 0.0,
            solid: Some(mesh.clone()),
            ..Default::default()
        };
        w.write_snapshot(&snap).unwrap();
        let f = hdf5::File::open(dir.path().join("snap_000000.h5")).unwrap();
        let el = f.dataset("solid/elements").unwrap();
        assert_eq!(el.shape(), [mesh.element_count(), nodes], "{kind:?}");
        let el: Vec<usize> = el
            .read_raw::<i64>()
            .unwrap()
            .into_iter()
            .map(|i| i as usize)
            .collect();
        assert_eq!(el, mesh.elements);
        assert_eq!(
            f.dataset("solid/nodes").unwrap().read_raw::<f64>().unwrap(),
            mesh.nodes_m.as_flattened()
        );
        assert_eq!(
            str_attr(&f.group("solid").unwrap(), "element_kind"),
            kind.label()
        );
        let x = std::fs::read_to_string(dir.path().join("run_solid.xdmf")).unwrap();
        assert!(
            x.contains(&format!(
                "TopologyType=\"{topo}\" NumberOfElements=\"{}\" NodesPerElement=\"{nodes}\"",
                mesh.element_count()
            )),
            "{x}"
        );
    }
}

#[test]
fn selection_writes_only_the_named_fields() {
    let dir = tempfile::tempdir().unwrap();
    let sel = Selection::parse(&["fluid.velocity", "solid.displacement", "particles"]).unwrap();
    let opts = OutputOptions {
        selection: sel,
        ..Default::default()
    };
    let mut w = OutputWriter::create(dir.path(), "", "v", opts).unwrap();
    w.write_snapshot(&sup::snapshot(0.0, ElementKind::Tet4))
        .unwrap();
    let f = hdf5::File::open(dir.path().join("snap_000000.h5")).unwrap();
    assert!(f.dataset("fluid/cell_fields/velocity").is_ok());
    assert!(f.dataset("fluid/cell_fields/pressure").is_err());
    assert!(
        f.dataset("fluid/node_coordinates/x").is_ok(),
        "geometry is always written"
    );
    assert!(f.dataset("solid/node_fields/displacement").is_ok());
    assert!(f.dataset("solid/element_fields/active_tension").is_err());
    assert!(f.dataset("solid/element_sets/actuator_0").is_ok());
    assert!(f.group("surfaces").is_err());
    assert!(f.dataset("particles/alive").is_ok());
    let x = std::fs::read_to_string(dir.path().join("run.xdmf")).unwrap();
    assert!(!x.contains("pressure") && !x.contains("surface_"));

    // A selected field that the snapshot does not have is a typo in the case: refuse.
    let dir = tempfile::tempdir().unwrap();
    let opts = OutputOptions {
        selection: Selection::parse(&["fluid.velocty"]).unwrap(),
        ..Default::default()
    };
    let mut w = OutputWriter::create(dir.path(), "", "v", opts).unwrap();
    let err = w
        .write_snapshot(&sup::snapshot(0.0, ElementKind::Tet4))
        .unwrap_err();
    assert!(
        matches!(err, OutputError::SelectedFieldMissing { .. }),
        "{err}"
    );
    assert!(
        err.to_string().contains("fluid.velocty") && err.to_string().contains("velocity"),
        "{err}"
    );
    assert!(!dir.path().join("snap_000000.h5").exists());
}

/// Files in `dir` other than the empty-run XDMF.
fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

#[test]
fn bad_data_is_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let mut w = OutputWriter::create(dir.path(), "", "v", OutputOptions::default()).unwrap();
    let before = files(dir.path());
    assert_eq!(before, ["run.xdmf"]);
    let good = sup::snapshot(0.0, ElementKind::Tet4);
    let mut cases: Vec<(Snapshot, &str)> = vec![];
    let mut s = good.clone();
    s.fluid.as_mut().unwrap().cell_fields[1].values = vec![0.0f32; 7].into();
    cases.push((s, "fluid.cell_fields[velocity]"));
    let mut s = good.clone();
    if let systole::output::FieldValues::F64(v) =
        &mut s.solid.as_mut().unwrap().element_fields[0].values
    {
        v[5] = f64::NAN;
    }
    cases.push((s, "solid.element_fields[active_tension]"));
    let mut s = good.clone();
    s.solid.as_mut().unwrap().elements[9] = 27;
    cases.push((s, "solid.elements[9]"));
    let mut s = good.clone();
    s.solid.as_mut().unwrap().element_sets[1].elements.push(48);
    cases.push((s, "solid.element_sets[actuator_1]"));
    let mut s = good.clone();
    s.surfaces[1].name = "../../evil".into();
    cases.push((s, "surfaces[../../evil]"));
    let mut s = good.clone();
    s.surfaces[1].name = "endocardium".into();
    cases.push((s, "surfaces[endocardium]"));
    let mut s = good.clone();
    s.fluid.as_mut().unwrap().cell_fields[0].unit = " ".into();
    cases.push((s, "fluid.cell_fields[pressure]"));
    let mut s = good.clone();
    s.fluid.as_mut().unwrap().spacing_m[2] = 0.0;
    cases.push((s, "fluid.spacing_m[2]"));
    let mut s = good.clone();
    s.particles.as_mut().unwrap().alive.pop();
    cases.push((s, "particles"));
    let mut s = good.clone();
    s.particles.as_mut().unwrap().positions_m[2][1] = f64::INFINITY;
    cases.push((s, "particles.positions_m"));
    for (snap, place) in &cases {
        let err = w.write_snapshot(snap).unwrap_err();
        assert!(
            matches!(
                err,
                OutputError::InvalidData { .. } | OutputError::NonFinite { .. }
            ),
            "{err}"
        );
        assert!(
            err.to_string().contains(&format!("`{place}")),
            "expected `{place}` in: {err}"
        );
        assert_eq!(files(dir.path()), before, "after {place}");
    }
    // Time must increase.
    w.write_snapshot(&good).unwrap();
    let err = w.write_snapshot(&good).unwrap_err();
    assert!(
        matches!(err, OutputError::TimeNotIncreasing { .. }),
        "{err}"
    );
    // A bad time-series column.
    let mut ts = sup::time_series(3);
    ts.columns[2].values.pop();
    let err = w.write_time_series(&ts).unwrap_err();
    assert!(err.to_string().contains("lv_pressure_pa"), "{err}");
    let mut ts = sup::time_series(3);
    ts.columns[0].values[2] = ts.columns[0].values[1];
    let err = w.write_time_series(&ts).unwrap_err();
    assert!(
        err.to_string().contains("time_series[time_s]") && err.to_string().contains("row 2"),
        "{err}"
    );
    assert!(!dir.path().join("timeseries.h5").exists());
}

#[test]
fn existing_output_is_kept_unless_overwrite_is_set() {
    let dir = tempfile::tempdir().unwrap();
    sup::write_run(dir.path(), 1, ElementKind::Tet4);
    std::fs::write(dir.path().join("notes.txt"), "mine").unwrap();
    std::fs::write(dir.path().join("runbook.xdmf"), "mine").unwrap();
    let err = OutputWriter::create(dir.path(), "", "v", OutputOptions::default()).unwrap_err();
    assert!(matches!(err, OutputError::RunDirNotEmpty { .. }), "{err}");
    assert!(dir.path().join("snap_000000.h5").exists());
    let opts = OutputOptions {
        overwrite: true,
        ..Default::default()
    };
    OutputWriter::create(dir.path(), "", "v", opts).unwrap();
    assert_eq!(
        files(dir.path()),
        ["notes.txt", "run.xdmf", "runbook.xdmf"],
        "overwrite deletes only Systole's files"
    );
}

#[test]
fn paths_outside_the_run_dir_are_refused() {
    let root = tempfile::tempdir().unwrap();
    let base = root.path().join("runs");
    std::fs::create_dir(&base).unwrap();
    let outside = root.path().join("outside");
    for bad in ["../outside", "a/../../outside", "/tmp/systole-abs"] {
        let err = resolve_run_dir(&base, Path::new(bad)).unwrap_err();
        assert!(
            matches!(err, OutputError::OutsideRunDir { .. }),
            "{bad}: {err}"
        );
    }
    std::fs::create_dir(&outside).unwrap();
    std::os::unix::fs::symlink(&outside, base.join("link")).unwrap();
    let err = resolve_run_dir(&base, Path::new("link/run1")).unwrap_err();
    assert!(matches!(err, OutputError::OutsideRunDir { .. }), "{err}");
    assert!(
        !outside.join("run1").exists(),
        "nothing created through the link"
    );
    assert!(!Path::new("/tmp/systole-abs").exists());

    let ok = resolve_run_dir(&base, Path::new("./heart/run1")).unwrap();
    assert!(ok.starts_with(base.canonicalize().unwrap()) && ok.is_dir());
    let w = OutputWriter::create(&ok, "", "v", OutputOptions::default()).unwrap();
    for bad in ["../x.h5", "sub/x.h5", "/etc/x.h5", "..", ""] {
        assert!(
            matches!(
                w.path_in_run_dir(bad),
                Err(OutputError::OutsideRunDir { .. })
            ),
            "{bad}"
        );
    }
    assert_eq!(w.path_in_run_dir("x.h5").unwrap(), ok.join("x.h5"));
}

#[test]
fn summarize_reports_structure_and_rejects_bad_files() {
    let dir = tempfile::tempdir().unwrap();
    sup::write_run(dir.path(), 1, ElementKind::Tet10);
    let s = summarize(dir.path().join("snap_000000.h5")).unwrap();
    assert_eq!(s.format.as_deref(), Some("systole-snapshot"));
    assert_eq!((s.time_s, s.snapshot_index), (Some(0.0), Some(0)));
    let u = s
        .datasets
        .iter()
        .find(|d| d.path == "/fluid/cell_fields/velocity")
        .unwrap();
    assert_eq!(
        (u.shape.clone(), u.units.as_deref()),
        (vec![3, 4, 5, 3], Some("m/s"))
    );
    assert!(s.groups.contains(&"/surfaces/aortic_root".to_owned()));
    let text = s.to_string();
    assert!(
        text.contains("/solid/elements")
            && text.contains("[48, 10]")
            && text.contains("0.1.0-test"),
        "{text}"
    );
    let json = serde_json::to_value(&s).unwrap();
    assert_eq!(json["code_version"], "0.1.0-test");

    let txt = dir.path().join("case.toml");
    std::fs::write(&txt, "[fluid]\n").unwrap();
    let err = summarize(&txt).unwrap_err();
    assert!(matches!(err, OutputError::NotHdf5 { .. }), "{err}");
    assert!(err.to_string().contains("case.toml"));

    let bytes = std::fs::read(dir.path().join("snap_000000.h5")).unwrap();
    for cut in [bytes.len() / 2, bytes.len() - 100, 600] {
        let trunc = dir.path().join("truncated.h5");
        std::fs::write(&trunc, &bytes[..cut]).unwrap();
        let err = summarize(&trunc).unwrap_err();
        assert!(
            matches!(err, OutputError::Corrupt { .. }),
            "cut at {cut}: {err}"
        );
        assert!(err.to_string().contains("truncated.h5"));
    }
    assert!(matches!(
        summarize(dir.path().join("missing.h5")),
        Err(OutputError::Io { .. })
    ));
}

/// Checks a run folder as a reader would after a kill: every XDMF parses, lists
/// consecutive complete snapshots whose every referenced dataset reads back.
/// Returns the number of listed snapshots.
fn check_killed_run(dir: &Path) -> usize {
    if !dir.join("run.xdmf").exists() {
        // Killed before `OutputWriter::create` finished: then there is no snapshot either.
        let names = files(dir);
        assert!(
            names
                .iter()
                .all(|n| n.starts_with('.') && n.ends_with(".tmp")),
            "{names:?}"
        );
        return 0;
    }
    let run = std::fs::read_to_string(dir.join("run.xdmf")).unwrap();
    assert!(run.trim_end().ends_with("</Xdmf>"), "run.xdmf is complete");
    let listed = sup::listed_files(&run);
    for (k, f) in listed.iter().enumerate() {
        assert_eq!(f, &format!("snap_{k:06}.h5"));
        summarize(dir.join(f)).unwrap_or_else(|e| panic!("listed snapshot unreadable: {e}"));
    }
    for (dims, file, path) in sup::xdmf_refs(&run) {
        let ds = hdf5::File::open(dir.join(&file))
            .unwrap()
            .dataset(&path)
            .unwrap();
        assert_eq!(ds.shape(), dims);
        assert_eq!(
            ds.read_raw::<f64>().unwrap().len(),
            dims.iter().product::<usize>()
        );
    }
    for name in files(dir) {
        if name.starts_with("run_") {
            let t = std::fs::read_to_string(dir.join(&name)).unwrap();
            assert!(t.trim_end().ends_with("</Xdmf>"));
            for f in sup::listed_files(&t) {
                assert!(
                    listed.contains(&f),
                    "{name} lists {f}, which run.xdmf does not"
                );
            }
        }
    }
    if dir.join("timeseries.h5").exists() {
        summarize(dir.join("timeseries.h5")).unwrap();
    }
    listed.len()
}

const CHILD_ENV: &str = "SYSTOLE_OUTPUT_TEST_CHILD";

/// Not a test on its own: the body of the child processes the kill tests start.
/// Mode `abort`: two snapshots, a third prepared, then abort before the rename.
/// Mode `loop`: writes snapshots of a larger grid until killed.
#[test]
fn child_process_for_kill_tests() {
    let Ok(spec) = std::env::var(CHILD_ENV) else {
        return;
    };
    let (mode, dir) = spec.split_once(':').unwrap();
    let mut w = OutputWriter::create(
        dir,
        sup::CASE_TEXT,
        sup::CODE_VERSION,
        OutputOptions::default(),
    )
    .unwrap();
    match mode {
        "abort" => {
            w.write_snapshot(&sup::snapshot(0.0, ElementKind::Tet4))
                .unwrap();
            w.write_snapshot(&sup::snapshot(1e-3, ElementKind::Tet4))
                .unwrap();
            w.write_time_series(&sup::time_series(20)).unwrap();
            let pending = w
                .prepare_snapshot(&sup::snapshot(2e-3, ElementKind::Tet4))
                .unwrap();
            assert!(pending.temporary_path().exists());
            std::process::abort();
        }
        "loop" => {
            let mut snap = sup::snapshot(0.0, ElementKind::Tet4);
            let mut grid = sup::fluid(0.0);
            grid.cells = [40, 40, 40];
            let n = 40 * 40 * 40;
            grid.cell_fields = vec![
                systole::output::Field::scalar("pressure", "Pa", vec![1.0f64; n]),
                systole::output::Field::vector("velocity", "m/s", vec![0.5f32; 3 * n]),
            ];
            snap.fluid = Some(grid);
            for k in 0.. {
                snap.time_s = k as f64 * 1e-3;
                w.write_snapshot(&snap).unwrap();
                w.write_time_series(&sup::time_series(k + 1)).unwrap();
            }
        }
        _ => panic!("unknown mode {mode}"),
    }
}

fn spawn_child(mode: &str, dir: &Path) -> std::process::Child {
    Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "child_process_for_kill_tests",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD_ENV, format!("{mode}:{}", dir.display()))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap()
}

#[test]
fn abort_between_snapshot_and_rename_keeps_last_complete_snapshot() {
    let dir = tempfile::tempdir().unwrap();
    let status = spawn_child("abort", dir.path()).wait().unwrap();
    assert!(!status.success(), "the child must have aborted");
    let names = files(dir.path());
    assert!(
        names.contains(&".snap_000002.h5.tmp".to_owned()),
        "{names:?}"
    );
    assert!(!names.contains(&"snap_000002.h5".to_owned()), "{names:?}");
    assert_eq!(
        check_killed_run(dir.path()),
        2,
        "run.xdmf lists exactly the two complete snapshots"
    );
    let s = summarize(dir.path().join("snap_000001.h5")).unwrap();
    assert_eq!(s.time_s, Some(1e-3));
    let run = std::fs::read_to_string(dir.path().join("run.xdmf")).unwrap();
    assert!(!run.contains(".tmp") && !run.contains("snap_000002"));
    // A later run in the same folder with overwrite clears the leftovers.
    OutputWriter::create(
        dir.path(),
        "",
        "v",
        OutputOptions {
            overwrite: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(files(dir.path()), ["run.xdmf"]);
}

fn wait_for(path: &Path) {
    let start = std::time::Instant::now();
    while !path.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "{} never appeared",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(1));
    }
}

#[test]
fn sigkill_at_arbitrary_moments_never_leaves_unreadable_output() {
    let mut listed = vec![];
    let mut left_temporaries = 0;
    // Kill 0..150 ms after the writer exists, then once right after a snapshot's rename.
    for (delay_ms, after) in [
        (0, "run.xdmf"),
        (3, "run.xdmf"),
        (17, "run.xdmf"),
        (45, "run.xdmf"),
        (150, "run.xdmf"),
        (0, "snap_000002.h5"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let mut child = spawn_child("loop", dir.path());
        wait_for(&dir.path().join(after));
        std::thread::sleep(Duration::from_millis(delay_ms));
        child.kill().unwrap(); // SIGKILL: no destructor, no flush
        child.wait().unwrap();
        listed.push(check_killed_run(dir.path()));
        left_temporaries += files(dir.path())
            .iter()
            .filter(|n| n.ends_with(".tmp"))
            .count();
    }
    eprintln!(
        "snapshots listed after each SIGKILL: {listed:?}; temporary files left: {left_temporaries}"
    );
    assert!(
        listed[5] >= 2,
        "killed after snap_000002.h5 appeared, so 2 or 3 are listed: {listed:?}"
    );
}

/// Measurement aid, not a test: write throughput of a 128^3 fluid snapshot
/// (pressure f32 + velocity f32, 33.5 MB), with and without fsync.
/// `cargo test --release --test output_roundtrip -- --ignored --nocapture measure`
#[test]
#[ignore = "measurement aid; prints timings"]
fn measure_write_throughput() {
    let n = 128;
    let cells = n * n * n;
    let grid = systole::output::UniformGrid {
        origin_m: [0.0; 3],
        spacing_m: [1e-4; 3],
        cells: [n; 3],
        cell_fields: vec![
            systole::output::Field::scalar("pressure", "Pa", vec![1.0f32; cells]),
            systole::output::Field::vector("velocity", "m/s", vec![0.5f32; 3 * cells]),
        ],
    };
    let mb = (cells * 16) as f64 / 1e6;
    for fsync in [true, false] {
        let dir = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
        let opts = OutputOptions {
            fsync,
            ..Default::default()
        };
        let mut w = OutputWriter::create(dir.path(), "", "v", opts).unwrap();
        let mut snap = Snapshot {
            fluid: Some(grid.clone()),
            ..Default::default()
        };
        let start = std::time::Instant::now();
        let reps = 5;
        for k in 0..reps {
            snap.time_s = k as f64;
            w.write_snapshot(&snap).unwrap();
        }
        let s = start.elapsed().as_secs_f64() / reps as f64;
        eprintln!(
            "fsync {fsync}: {:.1} ms per {mb:.1} MB snapshot = {:.0} MB/s",
            s * 1e3,
            mb / s
        );
    }
}
