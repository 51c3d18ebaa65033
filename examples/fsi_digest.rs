//! Run the first steps of a systolic FSI case on a rayon pool of a given
//! size and print the per-stage times and a digest of the final state
//! (fluid moments, structure positions, marker forces), to compare two
//! builds or two thread counts bit for bit.
//!
//! `cargo run --release --example fsi_digest -- cases/systolic_optimized.toml 20 2`

use coupling::systole::Systole;
use systole::case::Case;

/// FNV-1a over the bit patterns of `values`.
fn digest(values: impl Iterator<Item = f64>) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for v in values {
        h ^= v.to_bits();
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let file = args
        .get(1)
        .map_or("cases/systolic_optimized.toml", |s| s.as_str());
    let steps: u64 = args.get(2).map_or(Ok(20), |s| s.parse())?;
    let threads: usize = args.get(3).map_or(Ok(2), |s| s.parse())?;
    let case = Case::load(std::path::Path::new(file)).map_err(|e| anyhow::anyhow!("{e}"))?;
    let setup = systole::run::fsi::setup(&case).map_err(|e| anyhow::anyhow!("{e}"))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| -> anyhow::Result<()> {
        let mut sys: Systole<f32> = Systole::new(setup)?;
        let cpu0 = systole::bench::cpu_seconds().unwrap_or(0.0);
        let t0 = std::time::Instant::now();
        for _ in 0..steps {
            let r = sys.step()?;
            println!(
                "step {} iterations {} residual {:e} p_lv {:e} q {:e} v {:e}",
                r.step,
                r.coupling.iterations,
                r.coupling.residual,
                r.lv_pressure_pa,
                r.outflow_m3_s,
                r.lv_volume_m3
            );
        }
        let wall = t0.elapsed().as_secs_f64();
        let cpu = systole::bench::cpu_seconds().unwrap_or(0.0) - cpu0;
        let n = sys.fluid.cells();
        let fluid = digest((0..n).flat_map(|c| {
            let (r, u) = sys.fluid.density_velocity_lattice(c);
            [r, u[0], u[1], u[2]]
        }));
        let structure = digest(sys.structure.positions().iter().flatten().copied());
        let forces = digest(sys.wall.forcing.marker_force_n.iter().flatten().copied());
        println!("digest fluid {fluid:016x} structure {structure:016x} forces {forces:016x}");
        let t = sys.times;
        let ms = |x: f64| 1e3 * x / steps as f64;
        println!(
            "threads {threads} steps {steps}: {:.1} ms/step wall, {:.1} ms/step cpu; iterations/step {:.2}",
            ms(wall),
            ms(cpu),
            sys.iterations_total as f64 / steps as f64
        );
        println!(
            "ms/step: fluid pass {:.1} (ib {:.1}, lbm+restore {:.1}), fe {:.1}, coupling {:.1}, checkpoint {:.1}, post {:.1}",
            ms(t.fluid_pass_s),
            ms(t.ib_s),
            ms(t.fluid_pass_s - t.ib_s),
            ms(t.structure_s),
            ms(t.coupling_s),
            ms(t.checkpoint_s),
            ms(t.post_s)
        );
        Ok(())
    })
}
