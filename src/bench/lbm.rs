//! Benchmarks of the `lbm` crate: MLUPS per operator, precision and thread
//! count at 256^3 (out of the 480 MiB L3), against the in-place
//! read-modify-write bandwidth measured in the same run. The precisions are
//! `f64`, `f32` (storage; `f64` arithmetic) and `f32_f32a` (`f32` storage
//! with `lbm::Arithmetic::F32`, the bulk cells computed in `f32`).

use super::{Bench, Figure};
use lbm::bench::{bytes_per_update, cavity_mlups, stream_bandwidth, sweep_mlups, sweep_mlups_with};
use lbm::wale::DEFAULT_CW;
use lbm::{Arithmetic, Operator};

pub fn benches() -> Vec<Bench> {
    vec![Bench {
        name: "lbm",
        description: "LBM sweep MLUPS (256^3 periodic box) per operator / precision (f64, f32, f32 storage with f32 arithmetic) / threads, fraction of the a=c*a+b bandwidth",
        run: lbm_bench,
    }]
}

fn pool(threads: usize) -> anyhow::Result<rayon::ThreadPool> {
    Ok(rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?)
}

fn lbm_bench() -> anyhow::Result<Vec<Figure>> {
    let n = std::env::var("SYSTOLE_BENCH_LBM_N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256usize);
    let steps = 10;
    let mut out = Vec::new();
    let mut bandwidth = [0.0; 3];
    for threads in [1usize, 2] {
        // two arrays of 2^26 f64 (512 MiB each)
        let bw = pool(threads)?.install(|| stream_bandwidth(1 << 26, 5));
        bandwidth[threads] = bw;
        out.push(
            Figure::new(
                format!("rmw_bandwidth_{threads}threads_gb_s"),
                bw / 1e9,
                "GB/s",
            )
            .with_note("a[i] = c a[i] + b[i], 3 streams x 8 B, 2 x 512 MiB"),
        );
    }
    let configs: [(Operator, Option<f64>); 4] = [
        (Operator::Bgk, None),
        (Operator::Trt, None),
        (Operator::RecursiveRegularized, None),
        (Operator::RecursiveRegularized, Some(DEFAULT_CW)),
    ];
    // best of bgk/trt per precision, per threads
    let mut reference = [[0.0f64; 3]; 3];
    // storage and arithmetic: f64, f32 (f64 arithmetic), f32 with f32 arithmetic
    for (p, prec) in ["f64", "f32", "f32_f32a"].into_iter().enumerate() {
        for threads in [1usize, 2] {
            for (op, wale) in configs {
                let rate = pool(threads)?.install(|| match p {
                    0 => sweep_mlups::<f64>(n, op, wale, steps),
                    1 => sweep_mlups::<f32>(n, op, wale, steps),
                    _ => sweep_mlups_with::<f32>(n, op, wale, Arithmetic::F32, steps),
                })?;
                let bytes = bytes_per_update(if p == 0 { 8 } else { 4 }, wale.is_some());
                let label = format!(
                    "{}{}_{prec}_{threads}threads",
                    op.name(),
                    if wale.is_some() { "_wale" } else { "" }
                );
                let fraction = rate.mlups * 1e6 * bytes as f64 / bandwidth[threads];
                out.push(
                    Figure::new(format!("{label}_mlups"), rate.mlups, "MLUPS").with_note(format!(
                        "{n}^3, best of {} blocks of {} steps: {:.2} s, {bytes} B/update",
                        lbm::bench::REPEATS,
                        rate.steps,
                        rate.seconds
                    )),
                );
                out.push(Figure::new(
                    format!("{label}_bandwidth_fraction"),
                    fraction,
                    "-",
                ));
                if wale.is_none() && op != Operator::RecursiveRegularized {
                    reference[p][threads] = reference[p][threads].max(rate.mlups);
                }
                if wale.is_some() {
                    out.push(
                        Figure::new(
                            format!("{label}_slowdown_vs_bgk_trt"),
                            reference[p][threads] / rate.mlups,
                            "x",
                        )
                        .with_note("best of BGK/TRT MLUPS over rr + WALE MLUPS; target < 2"),
                    );
                }
            }
        }
    }
    // the systolic cavity fills about a quarter of its box: price of skipping solid nodes
    let m = (n * 5 / 8).max(16);
    let (rate, frac) = pool(2)?.install(|| {
        cavity_mlups::<f64>(m, Operator::RecursiveRegularized, Some(DEFAULT_CW), steps)
    })?;
    let full = pool(2)?.install(|| {
        sweep_mlups::<f64>(m, Operator::RecursiveRegularized, Some(DEFAULT_CW), steps)
    })?;
    out.push(
        Figure::new(
            "cavity_rr_wale_f64_2threads_fluid_mlups",
            rate.mlups,
            "MLUPS",
        )
        .with_note(format!(
            "ellipsoid in a {m}^3 box, {:.1} % fluid; fluid-node updates per second",
            100.0 * frac
        )),
    );
    out.push(
        Figure::new("cavity_vs_full_box_time_per_fluid_node", full.mlups / rate.mlups, "x")
            .with_note("time per fluid update in the cavity over that in a full box (1 = skipping solids is free)"),
    );
    out.extend(layout_figures(m, steps)?);
    Ok(out)
}

/// Dense against sparse layout (rr + WALE, f64, 2 threads) on the 15 %
/// ellipsoid of the figures above and on one of the systolic cavity's
/// fluid fraction: fluid MLUPS of each, and which wins by how much.
pub fn layout_figures(m: usize, steps: u64) -> anyhow::Result<Vec<Figure>> {
    use lbm::bench::{CAVITY_SEMI_AXES, Layout, SYSTOLIC_FRACTION_SEMI_AXES, ellipsoid_mlups};
    let mut out = Vec::new();
    for (tag, axes) in [
        ("cavity", CAVITY_SEMI_AXES),
        ("cavity25", SYSTOLIC_FRACTION_SEMI_AXES),
    ] {
        let mut mlups = [0.0; 2];
        let mut fraction = 0.0;
        for (l, layout) in [Layout::Dense, Layout::Sparse].into_iter().enumerate() {
            let (rate, frac) = pool(2)?.install(|| {
                ellipsoid_mlups::<f64>(
                    m,
                    axes,
                    layout,
                    Operator::RecursiveRegularized,
                    Some(DEFAULT_CW),
                    steps,
                )
            })?;
            mlups[l] = rate.mlups;
            fraction = frac;
            let name = if l == 0 { "dense" } else { "sparse" };
            out.push(
                Figure::new(
                    format!("{tag}_{name}_rr_wale_f64_2threads_fluid_mlups"),
                    rate.mlups,
                    "MLUPS",
                )
                .with_note(format!(
                    "{name} layout, ellipsoid in a {m}^3 box, {:.1} % fluid, best of 3 blocks of {} steps: {:.2} s",
                    100.0 * frac,
                    rate.steps,
                    rate.seconds
                )),
            );
        }
        let ratio = mlups[1] / mlups[0];
        let verdict = if ratio >= 1.0 {
            format!("sparse wins by {ratio:.2}x")
        } else {
            format!("dense wins by {:.2}x", 1.0 / ratio)
        };
        out.push(
            Figure::new(format!("{tag}_sparse_over_dense_speed"), ratio, "x").with_note(format!(
                "{:.1} % fluid: {verdict} (fluid MLUPS sparse / dense)",
                100.0 * fraction
            )),
        );
    }
    Ok(out)
}
