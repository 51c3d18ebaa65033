//! `systole run` on fluid-only cases: the case maps onto the lbm crate in SI
//! and the run's figures and files come out.

mod run_support;
use run_support::run_shipped_case_in;

#[test]
fn poiseuille_channel_reaches_the_analytic_centreline_speed() {
    let tmp = tempfile::tempdir().unwrap();
    let v = run_shipped_case_in("fluid_poiseuille_channel.toml", tmp.path());
    // u_max = f H^2 / (8 mu) at the centre; the nearest nodes are dx/2 off
    // it: u = u_max (1 - (dx / H)^2). TRT with the magic parameter 3/16 is
    // exact for this flow with half-way walls, and after 30 s the transient
    // is exp(-30 / 3.04) = 5e-5 of it, so 0.1 % is a real bound.
    let (f, h, mu, dx) = (0.84, 0.01, 0.0035, 0.0005);
    let expect = f * h * h / (8.0 * mu) * (1.0 - (dx / h) * (dx / h));
    let got = v["max_speed_m_s"].as_f64().unwrap();
    assert!(((got - expect) / expect).abs() < 1e-3, "{got} vs {expect}");
    let dir = tmp.path().join("runs/fluid_poiseuille_channel");
    assert!(dir.join("snap_000006.h5").is_file());
    assert!(dir.join("timeseries.h5").is_file());
}

#[test]
fn taylor_green_decays_at_the_input_viscosity() {
    let tmp = tempfile::tempdir().unwrap();
    let v = run_shipped_case_in("fluid_taylor_green.toml", tmp.path());
    let k = 2.0 * std::f64::consts::PI / 0.016;
    let nu = 0.0035 / 1050.0;
    let expect = 0.005 * (-2.0 * nu * k * k * 2.0).exp();
    let got = v["max_speed_m_s"].as_f64().unwrap();
    // 32 cells per wavelength: the decay-rate error of the lattice is about
    // 1 %, which over 2.06 e-folds gives about 2 % in speed.
    assert!(((got - expect) / expect).abs() < 0.02, "{got} vs {expect}");
}
