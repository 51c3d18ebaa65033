//! `systole run` on seed 0's LV case files (the 2014 PAMs, linear elastic
//! Ecoflex): the rigid-base case holds its calibration, and the flexible
//! band, which was not calibrated on, is compared with the experiment.

mod run_support;
use run_support::run_shipped_case;

#[test]
fn seed0_rigid_base_holds_its_calibration_and_flexible_band_predicts_the_experiment() {
    let fixed = run_shipped_case("seed0_fixed_base.toml");
    let apex = fixed["rotation_apical_mean_deg"].as_f64().unwrap();
    println!("rigid base: apical rotation {apex:.4} deg (seed 0 FE 7.78 +- 0.55)");
    // s was fitted to 7.78 deg to 7e-4 deg and rounded to 0.0779 (-0.004
    // deg); a change of the model moves it by more than 0.05 deg
    assert!((apex - 7.78).abs() < 0.05, "{apex}");

    let band = run_shipped_case("seed0_flexible_band.toml");
    let apex = band["rotation_apical_mean_deg"].as_f64().unwrap();
    let base = band["rotation_basal_mean_deg"].as_f64().unwrap();
    println!(
        "flexible band: apex {apex:.3} deg, base {base:.3} deg (experiment 6.25 +- 1.73 ccw, 2.78 +- 0.45 cw)"
    );
    // a prediction: the apex inside the experiment's spread (1 SD), less
    // than with the rigid base; the base turns clockwise (negative)
    assert!((apex - 6.25).abs() < 1.73, "{apex}");
    assert!(apex < 7.78);
    assert!(
        base < 0.0,
        "base turns clockwise seen from the apex: {base}"
    );
}
