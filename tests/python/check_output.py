#!/usr/bin/env python3
"""Independent reader of a Systole run folder (h5py + meshio, no Systole code).

Usage: check_output.py RUN_DIR [--expect-snapshots N]

Checks, from the files alone:
  * run.xdmf parses as XDMF 3: one temporal collection of spatial collections
    with increasing times; every DataItem points into an existing, listed
    (never temporary) HDF5 file, at a dataset of exactly the stated shape and
    number type, with a non-empty `units` attribute; geometry is in `m`;
    topology sizes, attribute centres and component counts are consistent;
    connectivity and set indices are in range.
  * every HDF5 file in the folder stores the code version and the case text,
    and every one of its datasets has a `units` attribute.
  * meshio's XDMF TimeSeriesReader reads run_solid.xdmf, run_surface_*.xdmf and
    run_particles.xdmf (mesh and every step's fields) and finds the same
    arrays as h5py. The fluid grid (3DRectMesh) is checked with h5py + XML
    only, because meshio cannot read rectilinear grids.
  * timeseries.h5, if present: equal-length columns with units, time
    increasing.

Exit status: 0 if all is well, 1 with a list of problems, 3 if a Python
package is missing (install with `pip install h5py meshio`).
"""

import os
import sys
import xml.etree.ElementTree as ET

try:
    import numpy as np
    import h5py
    import meshio
except ImportError as e:  # the Rust test turns this into a loud failure
    print(f"check_output.py: {e}. Install the independent reader's packages with: "
          "pip install h5py meshio", file=sys.stderr)
    sys.exit(3)

NODES_PER_ELEMENT = {
    "Tetrahedron": 4, "Tetrahedron_10": 10, "Hexahedron": 8, "Hexahedron_20": 20,
    "Hexahedron_27": 27, "Triangle": 3, "Polyvertex": 1,
}
MESHIO_TYPE = {
    "Tetrahedron": "tetra", "Tetrahedron_10": "tetra10", "Hexahedron": "hexahedron",
    "Hexahedron_20": "hexahedron20", "Hexahedron_27": "hexahedron27", "Triangle": "triangle",
    "Polyvertex": "vertex",
}
COMPONENTS = {"Scalar": 1, "Vector": 3, "Tensor6": 6}
NUMPY_KIND = {"Float": "f", "Int": "i", "UInt": "u"}


class Checker:
    def __init__(self, run_dir):
        self.dir = run_dir
        self.problems = []
        self.files = {}
        self.arrays_checked = 0

    def fail(self, msg):
        self.problems.append(msg)

    def h5(self, name):
        if name not in self.files:
            self.files[name] = h5py.File(os.path.join(self.dir, name), "r")
        return self.files[name]

    def units(self, ds):
        u = ds.attrs.get("units")
        if isinstance(u, bytes):
            u = u.decode()
        return u

    def data_item(self, item, where):
        """Opens the dataset a DataItem names and checks shape, type, units. Returns the array."""
        if item.get("Format") != "HDF":
            self.fail(f"{where}: DataItem Format {item.get('Format')!r}, expected HDF")
            return None
        dims = tuple(int(d) for d in item.get("Dimensions").split())
        fname, path = item.text.strip().split(":", 1)
        if fname.startswith(".") or fname.endswith(".tmp") or os.sep in fname:
            self.fail(f"{where}: references {fname!r}, a temporary or foreign file")
            return None
        if not os.path.isfile(os.path.join(self.dir, fname)):
            self.fail(f"{where}: {fname} does not exist")
            return None
        f = self.h5(fname)
        if path not in f:
            self.fail(f"{where}: {fname}:{path} does not exist")
            return None
        ds = f[path]
        shape = ds.shape if ds.shape != () else (1,)
        if shape != dims:
            self.fail(f"{where}: {fname}:{path} has shape {ds.shape}, XDMF says {dims}")
        kind = NUMPY_KIND.get(item.get("NumberType", "Float"))
        prec = int(item.get("Precision", "4"))
        if ds.dtype.kind != kind or ds.dtype.itemsize != prec:
            self.fail(f"{where}: {fname}:{path} is {ds.dtype}, XDMF says "
                      f"{item.get('NumberType')} {prec}")
        u = self.units(ds)
        if not u:
            self.fail(f"{where}: {fname}:{path} has no units attribute")
        self.arrays_checked += 1
        return ds[()], u

    def grid(self, g, where):
        """Checks one Uniform grid. Returns (topology type, n_points, n_cells)."""
        name = g.get("Name")
        where = f"{where}/{name}"
        topo = g.find("Topology")
        geom = g.find("Geometry")
        if topo is None or geom is None:
            self.fail(f"{where}: missing Topology or Geometry")
            return None
        ttype = topo.get("TopologyType")
        if ttype == "3DRectMesh":
            nodes_zyx = [int(d) for d in topo.get("Dimensions").split()]
            cells_lead = tuple(n - 1 for n in nodes_zyx)
            n_points = int(np.prod(nodes_zyx))
            points_lead = tuple(nodes_zyx)
            if geom.get("GeometryType") != "VXVYVZ":
                self.fail(f"{where}: GeometryType {geom.get('GeometryType')}, expected VXVYVZ")
            items = geom.findall("DataItem")
            if len(items) != 3:
                self.fail(f"{where}: VXVYVZ needs 3 DataItems, found {len(items)}")
                return None
            for axis, item, n in zip("xyz", items, reversed(nodes_zyx)):
                r = self.data_item(item, f"{where}/Geometry/{axis}")
                if r is None:
                    continue
                v, u = r
                if v.shape != (n,) or u != "m" or not np.all(np.diff(v) > 0):
                    self.fail(f"{where}: {axis} coordinates: shape {v.shape} (want {n}), "
                              f"units {u!r}, increasing {bool(np.all(np.diff(v) > 0))}")
        else:
            npe = NODES_PER_ELEMENT.get(ttype)
            if npe is None:
                self.fail(f"{where}: unknown TopologyType {ttype!r}")
                return None
            if int(topo.get("NodesPerElement")) != npe:
                self.fail(f"{where}: {ttype} with NodesPerElement {topo.get('NodesPerElement')}")
            ne = int(topo.get("NumberOfElements"))
            r = self.data_item(topo.find("DataItem"), f"{where}/Topology")
            pr = self.data_item(geom.find("DataItem"), f"{where}/Geometry")
            if r is None or pr is None:
                return None
            conn, _ = r
            pts, pu = pr
            if geom.get("GeometryType") != "XYZ" or pts.ndim != 2 or pts.shape[1] != 3 or pu != "m":
                self.fail(f"{where}: geometry {geom.get('GeometryType')} {pts.shape} in {pu!r}")
            n_points = pts.shape[0]
            want = (ne,) if npe == 1 else (ne, npe)
            if conn.shape != want:
                self.fail(f"{where}: connectivity shape {conn.shape}, expected {want}")
            if conn.size and (conn.min() < 0 or conn.max() >= n_points):
                self.fail(f"{where}: connectivity out of range 0..{n_points}")
            if not np.all(np.isfinite(pts)):
                self.fail(f"{where}: non-finite coordinates")
            cells_lead = (ne,)
            points_lead = (n_points,)
        for a in g.findall("Attribute"):
            aw = f"{where}/Attribute[{a.get('Name')}]"
            r = self.data_item(a.find("DataItem"), aw)
            if r is None:
                continue
            v, _ = r
            lead = cells_lead if a.get("Center") == "Cell" else points_lead
            if a.get("Center") not in ("Cell", "Node"):
                self.fail(f"{aw}: Center {a.get('Center')!r}")
            c = COMPONENTS.get(a.get("AttributeType"))
            want = lead if c == 1 else lead + (c,)
            if v.shape != want:
                self.fail(f"{aw}: shape {v.shape}, expected {want} "
                          f"({a.get('AttributeType')} on {a.get('Center')})")
            if v.dtype.kind == "f" and not np.all(np.isfinite(v)):
                self.fail(f"{aw}: non-finite values")
        for s in g.findall("Set"):
            sw = f"{where}/Set[{s.get('Name')}]"
            r = self.data_item(s.find("DataItem"), sw)
            if r is not None and r[0].size and (r[0].min() < 0 or r[0].max() >= cells_lead[0]):
                self.fail(f"{sw}: element index out of range")
        return ttype, n_points, cells_lead

    def run_xdmf(self):
        path = os.path.join(self.dir, "run.xdmf")
        root = ET.parse(path).getroot()
        if root.tag != "Xdmf" or not root.get("Version", "").startswith("3"):
            self.fail(f"run.xdmf: root {root.tag} version {root.get('Version')}, expected Xdmf 3")
        temporal = [g for g in root.iter("Grid") if g.get("CollectionType") == "Temporal"]
        if len(temporal) != 1 or temporal[0].get("GridType") != "Collection":
            self.fail(f"run.xdmf: expected one temporal collection, found {len(temporal)}")
            return []
        steps = temporal[0].findall("Grid")
        times = []
        for k, step in enumerate(steps):
            if step.get("CollectionType") != "Spatial":
                self.fail(f"run.xdmf step {k}: not a spatial collection")
            t = float(step.find("Time").get("Value"))
            times.append(t)
            files = set()
            for g in step.findall("Grid"):
                self.grid(g, f"run.xdmf step {k}")
                files |= {d.text.strip().split(":")[0] for d in g.iter("DataItem")}
            if len(files) != 1:
                self.fail(f"run.xdmf step {k}: refers to {len(files)} files, expected one")
            else:
                f = self.h5(files.pop())
                if float(f.attrs["time_s"]) != t:
                    self.fail(f"run.xdmf step {k}: Time {t} but the file says {f.attrs['time_s']}")
        if any(b <= a for a, b in zip(times, times[1:])):
            self.fail(f"run.xdmf: times not increasing: {times}")
        return times

    def every_hdf5_file(self):
        names = sorted(n for n in os.listdir(self.dir) if n.endswith(".h5"))
        for n in names:
            f = self.h5(n)
            for key in ("code_version", "format", "format_version"):
                if key not in f.attrs:
                    self.fail(f"{n}: root attribute {key} missing")
            if "case_toml" not in f:
                self.fail(f"{n}: /case_toml missing")

            def visit(name, obj):
                if isinstance(obj, h5py.Dataset) and not self.units(obj):
                    self.fail(f"{n}:/{name} has no units attribute")
            f.visititems(visit)
        return names

    def time_series(self):
        path = os.path.join(self.dir, "timeseries.h5")
        if not os.path.exists(path):
            return None
        g = self.h5("timeseries.h5")["time_series"]
        lens = {k: g[k].shape for k in g}
        if len(set(lens.values())) != 1:
            self.fail(f"timeseries.h5: columns of unequal length {lens}")
        t = g["time_s"][()]
        if self.units(g["time_s"]) != "s" or np.any(np.diff(t) <= 0):
            self.fail("timeseries.h5: time_s not in s or not increasing")
        return len(t), sorted(g)

    def meshio_parts(self, n_steps):
        parts = sorted(n for n in os.listdir(self.dir) if n.startswith("run_") and n.endswith(".xdmf"))
        if "run_solid.xdmf" not in parts:
            self.fail("run_solid.xdmf missing (meshio must read the solid mesh)")
        report = []
        for p in parts:
            root = ET.parse(os.path.join(self.dir, p)).getroot()
            grids = list(root.iter("Grid"))[1:]
            ttype = grids[0].find("Topology").get("TopologyType")
            first = grids[0].find("Geometry/DataItem").text.strip().split(":")
            ref_points = self.h5(first[0])[first[1]][()]
            with meshio.xdmf.TimeSeriesReader(os.path.join(self.dir, p)) as r:
                points, cells = r.read_points_cells()
                if len(cells) != 1 or cells[0].type != MESHIO_TYPE[ttype]:
                    self.fail(f"{p}: meshio cell blocks {[c.type for c in cells]}, expected "
                              f"{MESHIO_TYPE[ttype]}")
                if not np.array_equal(points, ref_points):
                    self.fail(f"{p}: meshio's points differ from h5py's")
                if r.num_steps != n_steps and not p.startswith("run_surface") and \
                        not p == "run_particles.xdmf":
                    self.fail(f"{p}: {r.num_steps} steps, run.xdmf has {n_steps}")
                n_cells = len(cells[0].data)
                for k in range(r.num_steps):
                    t, point_data, cell_data = r.read_data(k)
                    # meshio's arrays must equal h5py's for the same step.
                    for a in grids[k].findall("Attribute"):
                        fname, path = a.find("DataItem").text.strip().split(":")
                        ref = self.h5(fname)[path][()]
                        got = point_data.get(a.get("Name"))
                        if got is None:
                            got = cell_data.get(a.get("Name"), [None])[0]
                        if got is None or not np.array_equal(got, ref):
                            self.fail(f"{p} step {k}: meshio's {a.get('Name')} differs from h5py's")
                    if abs(t - float(grids[k].find("Time").get("Value"))) > 0:
                        self.fail(f"{p} step {k}: meshio time {t}")
                    for name, v in point_data.items():
                        if v.shape[0] != len(points):
                            self.fail(f"{p} step {k}: point field {name} has {v.shape[0]} "
                                      f"items for {len(points)} points")
                    for name, blocks in cell_data.items():
                        if blocks[0].shape[0] != n_cells:
                            self.fail(f"{p} step {k}: cell field {name} has {blocks[0].shape[0]} "
                                      f"items for {n_cells} cells")
                report.append(f"{p}: meshio read {len(points)} points, {n_cells} "
                              f"{cells[0].type} cells, {r.num_steps} steps, fields "
                              f"{sorted(point_data) + sorted(cell_data)}")
        return report


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    run_dir = argv[1]
    expect = None
    if "--expect-snapshots" in argv:
        expect = int(argv[argv.index("--expect-snapshots") + 1])
    c = Checker(run_dir)
    times = c.run_xdmf()
    if expect is not None and len(times) != expect:
        c.fail(f"run.xdmf lists {len(times)} snapshots, expected {expect}")
    h5_files = c.every_hdf5_file()
    ts = c.time_series()
    report = c.meshio_parts(len(times)) if times else []
    for f in c.files.values():
        f.close()
    print(f"run.xdmf: {len(times)} snapshots at t = {times} s; "
          f"{c.arrays_checked} arrays checked (shape, type, units)")
    print(f"HDF5 files with units on every dataset: {h5_files}")
    if ts:
        print(f"timeseries.h5: {ts[0]} rows of {ts[1]}")
    for line in report:
        print(line)
    if c.problems:
        print(f"check_output.py: {len(c.problems)} problem(s):", file=sys.stderr)
        for p in c.problems:
            print("  " + p, file=sys.stderr)
        return 1
    print("check_output.py: OK")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
