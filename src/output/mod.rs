//! HDF5 + XDMF output of a run.
//!
//! # Output files
//!
//! A run writes into one folder, its *run folder*, and nowhere else:
//!
//! | file | what it holds |
//! |---|---|
//! | `snap_000000.h5`, `snap_000001.h5`, ... | one complete snapshot each (HDF5) |
//! | `run.xdmf` | XDMF 3 index of every complete snapshot: open this in ParaView |
//! | `run_solid.xdmf`, `run_surface_<name>.xdmf`, `run_particles.xdmf` | the same, one part each (meshio reads these) |
//! | `timeseries.h5` | scalars over time: `time_s`, `lv_volume_m3`, `lv_pressure_pa`, ... |
//! | `restart.bin` | the state to resume an FSI run from (`systole run --resume`), rewritten every `output.restart_interval_min`, removed when the run completes ([`restart`]) |
//! | `.snap_000012.h5.tmp`, `.run.xdmf.tmp` | a file being written; left only by a killed run, never referenced |
//!
//! ## Writing it
//!
//! ```no_run
//! use systole::output::*;
//! # fn main() -> Result<(), OutputError> {
//! let options = OutputOptions {
//!     selection: Selection::parse(&["fluid.velocity", "solid", "particles"])?,
//!     ..Default::default()
//! };
//! let mut out = OutputWriter::create("runs/demo", "case text", systole::VERSION, options)?;
//! let mut series = TimeSeries::heart();
//! // In the time loop, every output interval (the case decides the interval):
//! let grid = UniformGrid {
//!     origin_m: [0.0; 3],
//!     spacing_m: [1e-3; 3],
//!     cells: [2, 2, 2],
//!     cell_fields: vec![Field::vector("velocity", "m/s", vec![0.0f32; 24])],
//! };
//! out.write_snapshot(&Snapshot { time_s: 0.0, fluid: Some(grid), ..Default::default() })?;
//! series.push_row(&[0.0, 1.2e-4, 1.0e3, 1.0e4, 0.0, 0.0]).expect("6 finite values");
//! out.write_time_series(&series)?;
//! # Ok(()) }
//! ```
//!
//! The writer checks every snapshot before touching a file: lengths, indices,
//! names, units, strictly increasing times, and that no value is NaN or
//! infinite (a diverged solver must report its own error; the writer will not
//! store a NaN).
//!
//! ## Layout of a snapshot file
//!
//! Every dataset has a `units` attribute holding an SI unit in UDUNITS spelling
//! (`m`, `m/s`, `Pa`, `1/s`; `1` for indices, flags and text). Fields also carry
//! `kind` (`scalar`, `vector`, `symmetric_tensor`) and `center`.
//!
//! ```text
//! /                      attributes: format = "systole-snapshot", format_version = 1,
//!                        code_version, snapshot_index, time_s
//! /case_toml             the case file text, as read (string)
//! /time                  simulated time, s (scalar)
//! /fluid                 attributes origin_m[3], spacing_m[3], cells[3] (x, y, z order)
//! /fluid/node_coordinates/{x,y,z}      cell corner coordinates, m, [n_x+1], [n_y+1], [n_z+1]
//! /fluid/cell_fields/<name>            [n_z, n_y, n_x] or [n_z, n_y, n_x, 3 | 6]
//! /solid                 attribute element_kind (Tet4, Tet10, Hex8, Hex20, Hex27)
//! /solid/nodes                         [n_nodes, 3], m (current configuration)
//! /solid/elements                      [n_elements, nodes_per_element], int64, VTK node order
//! /solid/element_sets/<name>           element indices, int64 (actuators, regions)
//! /solid/node_fields/<name>            [n_nodes] or [n_nodes, 3 | 6]
//! /solid/element_fields/<name>         [n_elements] or [n_elements, 3 | 6]
//! /surfaces/<surface>/vertices         [n_vertices, 3], m
//! /surfaces/<surface>/triangles        [n_triangles, 3], int64
//! /surfaces/<surface>/vertex_fields/<name>, /surfaces/<surface>/face_fields/<name>
//! /particles/positions                 [n, 3], m
//! /particles/velocities                [n, 3], m/s
//! /particles/alive                     [n], uint8 (1 = in the domain)
//! /particles/vertex_ids                [n], int64, 0..n (the Polyvertex topology for XDMF)
//! ```
//!
//! Vectors are $(x, y, z)$; symmetric tensors are 6 components
//! $(xx, yy, zz, xy, yz, xz)$, ParaView's `Tensor6` order. Fluid cell
//! $(i, j, k)$ is element `[k, j, i]` of a fluid dataset ($x$ fastest in memory).
//! Fields are `float32` or `float64` as the solver hands them over; geometry
//! is `float64`.
//!
//! `timeseries.h5` holds `/case_toml`, the same root attributes (format
//! `systole-time-series`) and one 1-D `float64` dataset per column in
//! `/time_series/<column>`, with `units`; the root group's `column_order`
//! attribute lists the columns.
//!
//! ## Why it survives a kill
//!
//! Each snapshot is its own file. It is written in full under a temporary
//! name (`.snap_000012.h5.tmp`), closed, `fsync`ed, and only then renamed to
//! `snap_000012.h5`; the folder is `fsync`ed after the rename. The XDMF files
//! are then rewritten, again to a temporary file that is synced and renamed
//! over the old one. A rename within a folder is atomic on POSIX file systems, so
//! at any moment every XDMF file is either the previous complete version or the
//! new one, and it lists only snapshots whose file was complete before the
//! rename. A kill can leave a `.tmp` file (ignored, removed by the next run
//! with `overwrite`) or a finished snapshot not yet listed; it can never leave
//! a listed file half-written. The time series is rewritten the same way
//! (`OutputWriter::write_time_series`), so at worst the rows since the last
//! call are lost.
//!
//! We chose one file per snapshot over appending to one big HDF5 file because
//! HDF5 gives no such guarantee for a file open for writing: a kill while the
//! library holds modified metadata in its cache can make the *whole* file
//! unreadable, including earlier steps (the single-writer/multi-reader mode
//! reduces this but does not cover structural changes such as new datasets).
//! Separate files also let a user copy or delete snapshots one by one, and
//! each file is self-describing (mesh, fields, units, case text, code
//! version). The price is that the mesh connectivity is repeated in each
//! snapshot; it is small next to the fluid fields.
//!
//! Nothing is written outside the run folder: the writer only creates the
//! plain file names above inside it (`OutputWriter::path_in_run_dir` refuses
//! anything else), names of fields, sets and surfaces are restricted to
//! `A-Z a-z 0-9 _ - .`, and [`resolve_run_dir`] turns a folder named in a case
//! file into a path inside a base folder, refusing absolute paths, `..` and
//! symbolic links that lead out.
//!
//! ## Opening the output
//!
//! - **ParaView**: File > Open `run.xdmf` and pick an XDMF reader. The time
//!   slider steps through the snapshots; the blocks are `fluid` (cell data on a
//!   rectilinear grid), `solid` (with one sub-block per element set),
//!   `surface_<name>` and `particles` (vertices; use the *Point Gaussian*
//!   representation). Symmetric tensors appear with 9 components. This was
//!   checked with VTK's `vtkXdmfReader` (ParaView's "Xdmf Reader") from the
//!   `vtk` wheel, by `tests/python/check_vtk.py` (manual: the wheel is large);
//!   ParaView's newer "Xdmf3 Reader S/T" were not available to test here.
//! - **h5py**:
//!   ```python
//!   import h5py
//!   with h5py.File("run/snap_000010.h5") as f:
//!       u = f["fluid/cell_fields/velocity"]          # shape (nz, ny, nx, 3)
//!       print(u.attrs["units"], f.attrs["time_s"])   # m/s, time in s
//!       print(f["case_toml"][()].decode())           # the case file that made it
//!   with h5py.File("run/timeseries.h5") as f:
//!       t, p = f["time_series/time_s"][:], f["time_series/lv_pressure_pa"][:]
//!   ```
//! - **meshio**: `meshio.xdmf.TimeSeriesReader("run/run_solid.xdmf")` reads the
//!   solid mesh (from the first snapshot) and its fields at every snapshot; the
//!   same for `run_surface_<name>.xdmf` and `run_particles.xdmf`. meshio cannot
//!   read the fluid's rectilinear grid; use h5py for it.
//! - **Command line**: `systole info run/snap_000010.h5` lists groups, datasets,
//!   shapes, units, time and code version ([`summarize`]); `h5dump -H` works too.

mod check;
mod data;
mod error;
mod h5;
mod options;
pub mod restart;
mod summary;
mod writer;
mod xdmf;

pub use data::{
    Column, ElementKind, ElementSet, Field, FieldKind, FieldValues, Particles, Snapshot, SolidMesh,
    Surface, TimeSeries, TimeSeriesRowError, UniformGrid,
};
pub use error::{OutputError, Result};
pub use h5::{FORMAT_VERSION, SNAPSHOT_FORMAT, TIME_SERIES_FORMAT, UNIT_NONE};
pub use options::{Group, OutputOptions, SelectEntry, Selection};
pub use summary::{DatasetSummary, Summary, summarize};
pub use writer::{
    OutputWriter, PendingSnapshot, RUN_XDMF, TIME_SERIES_FILE, WriterState, resolve_run_dir,
    snapshot_file_name,
};
