//! Microbenchmark of the immersed-boundary forcing stage
//! ([`coupling::ib::ImmersedWall::apply`]) at the size of the paper's
//! systolic case: an 88 x 88 x 119 lattice (h = 0.8 mm, f32 populations),
//! an ellipsoidal wall of about 31,000 markers (Peskin 4-point kernel, 3
//! multi-direct iterations), the lowest planes solid so that some kernels
//! are restricted to fluid nodes.
//!
//! Prints the CPU time (user + system, all threads, from /proc) and wall
//! time per stage, in ms per call, and ns per node visit of the forcing
//! (interpolations and spreadings), and a checksum of the bits of the force
//! field and marker forces to compare versions for bit-identity.
//!
//! `cargo run --release -p coupling --example ib_forcing_speed -- [repeats] [h_mm]`
//! (`h_mm` 0.8 by default; 1.6 for the coarse case's size).

use coupling::Grid;
use coupling::delta::Kernel;
use coupling::ib::{DirectForcing, ImmersedWall, Stencils};
use coupling::surface::ellipsoid;
use lbm::units::LatticeUnits;
use lbm::{Fluid, FluidConfig, Operator};
use std::time::Instant;

/// CPU time of this process, all threads [s]: the sum of the run times
/// of its tasks (/proc/self/task/*/schedstat, nanoseconds).
fn cpu_s() -> f64 {
    let mut ns = 0u64;
    for t in std::fs::read_dir("/proc/self/task").expect("/proc/self/task") {
        let path = t.expect("task").path().join("schedstat");
        if let Ok(s) = std::fs::read_to_string(path) {
            ns += s
                .split_whitespace()
                .next()
                .and_then(|v| v.parse().ok())
                .unwrap_or(0);
        }
    }
    1e-9 * ns as f64
}

/// (cpu ms, wall ms) of `body`: the least over `repeats` calls (on a
/// shared machine, the call least disturbed by the other processes).
fn time(repeats: usize, mut body: impl FnMut()) -> (f64, f64) {
    let mut cpu = Vec::with_capacity(repeats);
    let mut wall = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let (c0, t0) = (cpu_s(), Instant::now());
        body();
        wall.push(1e3 * t0.elapsed().as_secs_f64());
        cpu.push(1e3 * (cpu_s() - c0));
    }
    let least = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    (least(&cpu), least(&wall))
}

/// FNV-1a over the bits of `values`, folded into `h`.
fn hash(h: &mut u64, values: impl Iterator<Item = f64>) {
    for v in values {
        for b in v.to_bits().to_le_bytes() {
            *h ^= b as u64;
            *h = h.wrapping_mul(0x100_0000_01b3);
        }
    }
}

/// [`hash`] of the force field and the marker forces a stage left.
fn hash_forcing(h: &mut u64, fluid: &mut Fluid<f32>, wall: &ImmersedWall) {
    hash(h, fluid.force_field_lattice_mut().unwrap().iter().copied());
    hash(h, wall.forcing.marker_force_n.iter().flatten().copied());
}

fn main() {
    let repeats: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("repeats"))
        .unwrap_or(20);
    // the lattice spacing [mm]: 0.8 (the paper's case, default) or 1.6
    // (the coarse case: a quarter of the markers, an eighth of the nodes)
    let h_mm: f64 = std::env::args()
        .nth(2)
        .map(|a| a.parse().expect("lattice spacing [mm]"))
        .unwrap_or(0.8);
    let h = 1e-3 * h_mm;
    let dims = [88.0, 88.0, 119.0].map(|n: f64| (n * 0.8 / h_mm).round() as usize);
    let dt = 2.0e-5;
    let nu = 3.5e-6;
    let mut cfg = FluidConfig::lattice(dims, nu * dt / (h * h), Operator::Trt);
    cfg.units = LatticeUnits {
        dx_m: h,
        dt_s: dt,
        density_kg_m3: 1060.0,
        kinematic_viscosity_m2_s: nu,
        nu_lattice: nu * dt / (h * h),
        velocity_scale_lattice: 0.05,
    };
    cfg.periodic = [false; 3];
    cfg.force_field = true;
    let mut fluid: Fluid<f32> = Fluid::new(&cfg).unwrap();
    fluid.close_non_periodic_faces();
    for z in 0..(13.0 * 0.8 / h_mm).round() as usize {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                fluid.set_solid([x, y, z], 0).unwrap();
            }
        }
    }
    let centre = [35.2e-3, 35.2e-3, 47.0e-3];
    let axes = [20.0e-3, 20.0e-3, 35.0e-3];
    fluid.initialise(|x| {
        let r = [0, 1, 2].map(|a| (x[a] - centre[a]) / axes[a]);
        (1.0, [-0.05 * r[1], 0.05 * r[0], -0.1 * r[2]])
    });
    fluid.step().unwrap();
    let grid = Grid::of_fluid(&cfg).unwrap();
    let (vertices, triangles) = ellipsoid(centre, axes, 57, 57);
    let velocity: Vec<[f64; 3]> = vertices
        .iter()
        .map(|v| [0, 1, 2].map(|a| -0.02 * (v[a] - centre[a]) / axes[a]))
        .collect();
    let mut wall = ImmersedWall::new(grid, &vertices, &triangles, h, Kernel::Peskin4, 3).unwrap();
    let nm = wall.markers.len();
    println!(
        "{} x {} x {} lattice, {nm} markers, {} threads",
        dims[0],
        dims[1],
        dims[2],
        rayon::current_num_threads()
    );
    // the whole stage, at both parities of the AA pattern
    let mut checksum = 0xcbf2_9ce4_8422_2325u64;
    let mut stage = [(0.0, 0.0); 2];
    for (parity, s) in stage.iter_mut().enumerate() {
        wall.apply(&mut fluid, &vertices, &velocity, None).unwrap();
        *s = time(repeats, || {
            wall.apply(&mut fluid, &vertices, &velocity, None).unwrap();
        });
        hash_forcing(&mut checksum, &mut fluid, &wall);
        if parity == 0 {
            fluid.step().unwrap();
        }
    }
    println!(
        "apply (even, odd parity): cpu {:.2} {:.2} ms, wall {:.2} {:.2} ms",
        stage[0].0, stage[1].0, stage[0].1, stage[1].1
    );
    // a later sub-iteration of a coupling step: same fluid state, the
    // predicted velocity reused; then also as the systolic run forces,
    // without measuring the slip left. Both give the bits of a fresh read.
    let field_bits = |fluid: &mut Fluid<f32>, wall: &ImmersedWall| {
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        hash_forcing(&mut h, fluid, wall);
        h
    };
    wall.apply(&mut fluid, &vertices, &velocity, None).unwrap();
    let fresh = field_bits(&mut fluid, &wall);
    for (final_slip, label) in [
        (true, "apply, fluid unchanged: "),
        (false, "  and no final slip:    "),
    ] {
        wall.forcing.measure_final_slip = final_slip;
        let (cpu, wall_ms) = time(repeats, || {
            wall.fluid_unchanged();
            wall.apply(&mut fluid, &vertices, &velocity, None).unwrap();
        });
        assert_eq!(
            fresh,
            field_bits(&mut fluid, &wall),
            "{label} changed the bits"
        );
        println!("{label} cpu {cpu:.2} ms, wall {wall_ms:.2} ms (same bits as a fresh read)");
    }
    wall.forcing.measure_final_slip = true;
    // the parts, on the same markers
    let positions = wall.markers.position_m.clone();
    let mut st = Stencils::with_capacity(Kernel::Peskin4, nm);
    // every support moves (the wall shifted by +-h/2 in turn), then none
    let shifted: [Vec<[f64; 3]>; 2] = [0.5, -0.5].map(|f| {
        positions
            .iter()
            .map(|p| [p[0] + f * grid.dx_m, p[1], p[2]])
            .collect()
    });
    let mut turn = 0;
    let update = time(repeats, || {
        turn ^= 1;
        st.update(&grid, &shifted[turn]).unwrap()
    });
    st.update(&grid, &positions).unwrap();
    let update_kept = time(repeats, || st.update(&grid, &positions).unwrap());
    let restrict = time(repeats, || {
        st.restrict_to_fluid(&grid, |c| fluid.is_solid(c));
    });
    // the same geometry and supports as the last call: masks kept
    let label = Some(fluid.geometry_label());
    st.restrict_to_fluid_of(&grid, label, |c| fluid.is_solid(c));
    let restrict_kept = time(repeats, || {
        st.restrict_to_fluid_of(&grid, label, |c| fluid.is_solid(c));
    });
    // the read of the predicted velocity at the distinct support nodes
    // (serial; odd parity, the fluid stepped once since the even stage)
    let pl = grid.plane_len();
    let mut sink = 0.0;
    let gather_cell = time(repeats, || {
        for z in 0..dims[2] {
            for &i in st.plane_support(z) {
                let c = z * pl + i as usize;
                if !fluid.is_solid(c) {
                    sink += fluid.density_velocity_lattice(c).1[0];
                }
            }
        }
    });
    let gather_at = time(repeats, || {
        for z in 0..dims[2] {
            for &i in st.plane_support(z) {
                let i = i as usize;
                let c = z * pl + i;
                if !fluid.is_solid(c) {
                    let ijk = [i % dims[0], i / dims[0], z];
                    sink -= fluid.density_velocity_lattice_at(c, ijk).1[0];
                }
            }
        }
    });
    let distinct: usize = (0..dims[2]).map(|z| st.plane_support(z).len()).sum();
    println!("{distinct} distinct support nodes (gather sink {sink:e})");
    let n = grid.nodes();
    let mut blocks = vec![0.0; 3 * n];
    fluid.velocity_field_m_s(&mut blocks);
    let mut u: Vec<[f64; 3]> = (0..n)
        .map(|c| [blocks[c], blocks[n + c], blocks[2 * n + c]])
        .collect();
    let mut f = vec![0.0; 3 * n];
    let mut uk = vec![[0.0; 3]; nm];
    let interpolate = time(repeats, || st.interpolate(&grid, &u, &mut uk));
    let forces: Vec<[f64; 3]> = uk.iter().map(|v| v.map(|x| 1e-9 * x)).collect();
    let spread = time(repeats, || {
        st.spread_add_nodes(&grid, &forces, 1e-3, &mut u)
    });
    let spread_blocks = time(repeats, || st.spread_add(&grid, &forces, 1.0, &mut f));
    let mut df = DirectForcing::new(3, nm).unwrap();
    let area = wall.markers.area_m2.clone();
    let target = vec![[0.01, 0.0, -0.02]; nm];
    let forcing = time(repeats, || {
        df.apply(&grid, &st, &area, &target, 1e-8, 1.0, &mut u, &mut f)
            .unwrap();
    });
    // 4 interpolations, 3 spreadings into the velocity, 1 into the force field
    let visits = (nm * 64 * 8) as f64;
    for (name, (c, w)) in [
        ("stencils update", update),
        ("update, none moved", update_kept),
        ("restrict to fluid", restrict),
        ("restrict, masks kept", restrict_kept),
        ("gather, cell index", gather_cell),
        ("gather, cell position", gather_at),
        ("interpolate (1 of 4)", interpolate),
        ("spread (1 of 3)", spread),
        ("spread, 3 blocks (1)", spread_blocks),
        ("direct forcing (3 it.)", forcing),
    ] {
        println!("{name:24} cpu {c:7.2} ms  wall {w:7.2} ms");
    }
    println!(
        "forcing: {:.2} ns cpu per node visit ({} visits)",
        1e6 * forcing.0 / visits,
        visits
    );
    hash(&mut checksum, f.iter().copied());
    hash(&mut checksum, u.iter().flatten().copied());
    println!("checksum {checksum:016x}");
}
