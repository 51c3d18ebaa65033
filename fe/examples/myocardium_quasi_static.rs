//! Seed 1's optimized or endo + mid design (s = 0.3116) solved by
//! quasi-static explicit dynamics (`fe::quasi_static`), no-load or blocked,
//! and with `STATIC=1` by the static Newton solver too, for comparison.
//! Prints dLVV or dLVP, the sub-apical rotation and the run's report.
//! Usage: myocardium_quasi_static optimized|endo_mid NC NL NT no_load|blocked
//! [ACTIVATION] [RAMP_S] [DAMPING_PER_S] [TARGET_DT_S] [HOLD_S]
//! (env `EQ_TOL`: the out-of-balance tolerance over R0, default 1e-3;
//! `HISTORY=1` prints the energies)
use fe::StaticSettings;
use fe::myocardium::{CavityMode, LvMesh, MyocardiumResult, presets};
use fe::quasi_static::QuasiStaticSettings;

fn show(label: &str, r: &MyocardiumResult) {
    let rot = &r.rotations[0];
    println!(
        "{label}: dLVV {:.3} %, dLVP {:.2} mmHg, rotation {:.3} +- {:.3} deg, penetration {} pairs",
        r.dlvv_percent, r.dlvp_mmhg, rot.mean_deg, rot.sd_deg, r.endocardial_penetration.pairs
    );
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let n = |i: usize, d: usize| a.get(i).map_or(d, |v| v.parse().expect("integer"));
    let f = |i: usize, d: f64| a.get(i).map_or(d, |v| v.parse().expect("number"));
    let mesh = LvMesh {
        circumferential: n(1, 24),
        longitudinal: n(2, 10),
        transmural: n(3, 3),
        apex: if std::env::var("APEX").as_deref() == Ok("square") {
            fe::mesh::ApexCap::Square
        } else {
            fe::mesh::ApexCap::Pole
        },
    };
    let cavity = match a.get(4).map(String::as_str) {
        Some("blocked") => CavityMode::Blocked {
            bulk_modulus_pa: 2.4e6,
        },
        _ => CavityMode::NoLoad,
    };
    let s = 0.3116;
    let mut design = match a.first().map(String::as_str) {
        Some("endo_mid") => presets::seed1_endo_mid(mesh, s, cavity),
        _ => presets::seed1_optimized(mesh, s, cavity),
    };
    design.activation = f(5, 1.0);
    let d = QuasiStaticSettings::default();
    let settings = QuasiStaticSettings {
        ramp_time_s: f(6, d.ramp_time_s),
        damping_per_s: f(7, d.damping_per_s),
        target_time_step_s: match f(8, d.target_time_step_s.unwrap_or(0.0)) {
            t if t > 0.0 => Some(t),
            _ => None,
        },
        hold_time_s: f(9, d.hold_time_s),
        equilibrium_tolerance: std::env::var("EQ_TOL")
            .ok()
            .map_or(d.equilibrium_tolerance, |v| {
                v.parse().expect("EQ_TOL: a number")
            }),
        ..d
    };
    let built = design.build().expect("design builds");
    if std::env::var_os("STATIC").is_some() {
        let t = std::time::Instant::now();
        match built.solve(&StaticSettings::default()) {
            Ok(r) => show(&format!("static ({:.1} s)", t.elapsed().as_secs_f64()), &r),
            Err(e) => println!("static: no solution: {e}"),
        }
    }
    match built.solve_quasi_static(&settings) {
        Ok((r, rep)) => {
            show("quasi-static", &r);
            println!(
                "  {} steps, dt {:.3e} s, t {:.3} s, added mass {:.3}, R0 {:.4e} N, out-of-balance {:.2e}, \
                 KE/IE ramp {:.2e} end {:.2e}, at rest {}, contact pairs {}, wall {:.1} s",
                rep.steps,
                rep.time_step_s,
                rep.time_s,
                rep.added_mass_fraction,
                rep.reference_force_n,
                rep.out_of_balance_ratio,
                rep.ramp_kinetic_fraction,
                rep.final_kinetic_fraction,
                rep.at_rest,
                rep.contact_pairs,
                rep.wall_s
            );
            if let Some((lambda, p)) = r.blocked_pressure_peak() {
                println!("  blocked pressure peak {p:.2} mmHg at load factor {lambda:.4}");
            }
            if std::env::var_os("HISTORY").is_some() {
                for e in &rep.history {
                    println!(
                        "  t {:.4} KE {:.4e} IE {:.4e} W {:.4e} D {:.4e}",
                        e.time_s, e.kinetic_j, e.internal_j, e.external_work_j, e.damping_j
                    );
                }
            }
        }
        Err(e) => {
            eprintln!("quasi-static: {e}");
            std::process::exit(1);
        }
    }
}
