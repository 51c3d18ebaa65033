#!/usr/bin/env python3
"""Manual check: open run.xdmf with VTK's XDMF reader, the library ParaView uses.

Not run by the test suite (the `vtk` wheel is about 750 MB installed). Usage:

    pip install vtk            # or: pip install --target /tmp/vtkpkg vtk; PYTHONPATH=/tmp/vtkpkg
    python3 tests/python/check_vtk.py RUN_DIR

for a run written by the output tests' synthetic snapshot (see
tests/output_support/mod.rs; `SYSTOLE_KEEP_RUN=DIR cargo test --release --test
output_python -- --ignored` writes one). It checks the time steps, that every
block is there, and that fluid cell (i, j, k) carries the pressure
1000 t + 100 i + 10 j + k at the right place (catches an axis swap), and
prints the blocks. The PyPI wheel has the XDMF2 reader (`vtkXdmfReader`,
ParaView's "Xdmf Reader"); ParaView also has the XDMF3 readers.
"""

import sys

from vtkmodules.vtkIOXdmf2 import vtkXdmfReader
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as SDDP


def blocks(obj, prefix=""):
    if obj.IsA("vtkMultiBlockDataSet"):
        for i in range(obj.GetNumberOfBlocks()):
            name = obj.GetMetaData(i).Get(obj.NAME()) if obj.HasMetaData(i) else str(i)
            yield from blocks(obj.GetBlock(i), f"{prefix}{name.split('[')[0]}/")
    elif obj is not None:
        yield prefix.rstrip("/"), obj


def main(run_dir):
    r = vtkXdmfReader()
    r.SetFileName(f"{run_dir}/run.xdmf")
    r.UpdateInformation()
    times = r.GetOutputInformation(0).Get(SDDP.TIME_STEPS())
    print("time steps:", times)
    assert times is not None and len(times) >= 1
    for t in times:
        r.UpdateTimeStep(t)
        got = dict(blocks(r.GetOutputDataObject(0)))
        print(f"t = {t}: " + ", ".join(
            f"{k} ({v.GetClassName()}, {v.GetNumberOfPoints()} points, {v.GetNumberOfCells()} cells)"
            for k, v in got.items()))
        for want in ("fluid", "solid/Data", "surface_endocardium", "particles"):
            assert want in got, f"block {want} missing at t = {t}"
        fluid = got["fluid"]
        nx, ny, nz = (d - 1 for d in fluid.GetDimensions())
        p = fluid.GetCellData().GetArray("pressure")
        for i, j, k in [(0, 0, 0), (nx - 1, 0, 0), (0, ny - 1, 0), (0, 0, nz - 1), (1, 2, 1)]:
            c = i + nx * (j + ny * k)
            want = 1000 * t + 100 * i + 10 * j + k
            assert abs(p.GetValue(c) - want) < 1e-9, (i, j, k, p.GetValue(c), want)
            # The cell's bounds must be those of cell (i, j, k) of the grid.
            b = fluid.GetCell(c).GetBounds()
            x0, dx = fluid.GetXCoordinates().GetValue(0), fluid.GetXCoordinates().GetValue(1) - fluid.GetXCoordinates().GetValue(0)
            assert abs(b[0] - (x0 + i * dx)) < 1e-12, (b, i)
        u = fluid.GetCellData().GetArray("velocity")
        assert u.GetNumberOfComponents() == 3
        s = fluid.GetCellData().GetArray("viscous_stress")
        assert s.GetNumberOfComponents() in (6, 9)
        part = got["particles"]
        assert part.GetPointData().GetArray("alive") is not None
    print("check_vtk.py: OK")


if __name__ == "__main__":
    main(sys.argv[1])
