//! Newton convergence with prescribed displacements: the assembled tangent
//! against finite differences of the residual, and the iteration count of
//! the dog-bone pull.

use fe::assembly::global::{Pattern, assemble};
use fe::verification::dogbone_pull_model;
use fe::{StaticSettings, solve_static};

/// Deterministic pseudo-random numbers in [-1, 1) (an LCG).
fn noise(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

#[test]
fn assembled_dogbone_tangent_is_the_derivative_of_the_residual() {
    // a small dog-bone, pulled half-way and then disturbed: an off-equilibrium
    // state with large, non-uniform strains in the fillets and grips
    let (_, model) = dogbone_pull_model([12, 2, 1], 12e-3).unwrap();
    let pat = Pattern::new(&model);
    let n = pat.n;
    let mut seed = 7u64;
    let x: Vec<[f64; 3]> = model
        .mesh
        .nodes
        .iter()
        .enumerate()
        .map(|(a, p)| {
            let s = p[0] / 0.115;
            std::array::from_fn(|i| {
                let free = !pat.constrained[3 * a + i];
                let pull = if i == 0 { 6e-3 * s } else { 0.0 };
                p[i] + pull + if free { 3e-4 * noise(&mut seed) } else { 0.0 }
            })
        })
        .collect();
    let mut k = vec![0.0; pat.nnz()];
    let mut r = vec![0.0; n];
    assemble::<true>(&model, &pat, &x, 1.0, &mut k, &mut r).unwrap();
    // K v for a random direction on the free dofs (K is stored in full)
    let v: Vec<f64> = (0..n)
        .map(|d| {
            if pat.constrained[d] {
                0.0
            } else {
                noise(&mut seed)
            }
        })
        .collect();
    let mut kv = vec![0.0; n];
    for (col, vc) in v.iter().enumerate() {
        for p in pat.col_ptr[col] as usize..pat.col_ptr[col + 1] as usize {
            kv[pat.row_idx[p] as usize] += k[p] * vc;
        }
    }
    // central difference of R along v, step h [m]
    let h = 1e-7;
    let shifted = |sign: f64| -> Vec<f64> {
        let xs: Vec<[f64; 3]> = x
            .iter()
            .enumerate()
            .map(|(a, p)| std::array::from_fn(|i| p[i] + sign * h * v[3 * a + i]))
            .collect();
        let mut rs = vec![0.0; n];
        assemble::<false>(&model, &pat, &xs, 1.0, &mut [], &mut rs).unwrap();
        rs
    };
    let (rp, rm) = (shifted(1.0), shifted(-1.0));
    let scale = kv.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    let worst = (0..n)
        .filter(|&d| !pat.constrained[d])
        .map(|d| ((rp[d] - rm[d]) / (2.0 * h) - kv[d]).abs())
        .fold(0.0f64, f64::max);
    // central differences: O(h^2) truncation, round-off |R| eps / h
    assert!(
        worst < 1e-6 * scale,
        "max |dR/dx v - K v| = {worst:e}, |K v| = {scale:e}"
    );
}

#[test]
fn dogbone_pull_converges_quadratically_in_every_increment() {
    // 12 mm (19 % gauge strain) in 4 equal increments. The first iteration
    // of an increment moves the clamped end with the tangent at the last
    // equilibrium (the free nodes follow with K_fc du_c), so its residual is
    // second order in the increment; quadratic convergence then reaches the
    // 1e-8 relative tolerance in two more iterations (measured: 3 per
    // increment on 46 x 4 x 1). Moving the end alone first, as the solver
    // did before, took 10-11 iterations per increment here, 21-24 on the
    // 46 x 4 x 1 mesh, with cut-backs.
    let (_, model) = dogbone_pull_model([23, 2, 1], 12e-3).unwrap();
    let settings = StaticSettings {
        initial_increment: 0.25,
        max_increment: 0.25,
        factor_reuse: None,
        ..Default::default()
    };
    let st = solve_static(&model, &settings).unwrap().stats;
    println!("{:?}", st.history);
    assert_eq!(st.cutbacks, 0, "{:?}", st.history);
    assert_eq!(st.load_steps, 4);
    for &(lambda, iterations) in &st.history {
        assert!(
            iterations <= 4,
            "{iterations} Newton iterations at load factor {lambda}"
        );
    }
    // the last increment's residuals fall quadratically: |R_k+1| <= C |R_k|^2
    // once in the basin (C from the first such pair, allowed to grow 10x)
    let r = &st.last_increment_residuals;
    assert!(r.len() >= 3, "{r:?}");
    let c = r[2] / (r[1] * r[1]);
    for w in r[1..].windows(2).skip(1) {
        assert!(
            w[1] <= 10.0 * c * w[0] * w[0] || w[1] < 1e-9 * r[0],
            "{r:?}"
        );
    }
}
