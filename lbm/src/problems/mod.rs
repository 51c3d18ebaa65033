//! Verification problems with known answers. Each function sets a problem
//! up at a given resolution, runs it, and returns what it measured next to
//! the reference. Tests call them on coarse grids; `systole validate`
//! registers them (quick and `--full` sizes).

pub mod cavity;
pub mod couette;
pub mod poiseuille;
pub mod schaefer_turek;
pub mod taylor_green;
pub mod womersley;

/// $\sqrt{\sum (a-b)^2 / \sum b^2}$.
pub fn relative_l2(measured: &[f64], exact: &[f64]) -> f64 {
    let num: f64 = measured
        .iter()
        .zip(exact)
        .map(|(a, b)| (a - b) * (a - b))
        .sum();
    let den: f64 = exact.iter().map(|b| b * b).sum();
    (num / den).sqrt()
}

/// Observed order of convergence between successive grids (ratio 2).
pub fn ratios(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| w[0] / w[1]).collect()
}
