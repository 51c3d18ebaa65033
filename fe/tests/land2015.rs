//! Land et al. 2015 benchmark at CI resolution (the mesh-convergence table
//! is `systole validate land2015 --full`). Incompressibility by augmented
//! Lagrangian: K = 50 C, multipliers updated until max |Jbar - 1| <= 1e-4.

use fe::AugmentedLagrangian;
use fe::verification::{land_lv, land_p1};

const AL: Option<AugmentedLagrangian> = Some(AugmentedLagrangian {
    volume_tolerance: 1e-4,
    max_updates: 30,
});

#[test]
fn p1_beam_tip_inside_published_spread() {
    let (z, st) = land_p1([40, 4, 4], 50.0, AL).unwrap();
    println!("P1 tip z = {:.4} mm, {st:?}", z * 1e3);
    assert!((4.14e-3..=4.20e-3).contains(&z), "tip z {} mm", z * 1e3);
    assert!(st.max_volume_change <= 1e-4);
}

#[test]
fn p2_passive_inflation_apex_inside_published_spread() {
    let (endo, epi, st) = land_lv(false, [24, 12, 3], 50.0, AL).unwrap();
    println!(
        "P2 apex endo {:.3} epi {:.3} mm, {} Newton iterations",
        endo * 1e3,
        epi * 1e3,
        st.newton_iterations
    );
    assert!(
        (-26.9e-3..=-26.4e-3).contains(&endo),
        "endo {} mm",
        endo * 1e3
    );
    assert!((-28.5e-3..=-28.1e-3).contains(&epi), "epi {} mm", epi * 1e3);
}

#[test]
fn p3_active_contraction_apex_inside_published_spread() {
    let (endo, epi, st) = land_lv(true, [32, 16, 4], 50.0, AL).unwrap();
    println!(
        "P3 apex endo {:.3} epi {:.3} mm, {} Newton iterations",
        endo * 1e3,
        epi * 1e3,
        st.newton_iterations
    );
    assert!(
        (-12.5e-3..=-12.0e-3).contains(&endo),
        "endo {} mm",
        endo * 1e3
    );
    assert!((-15.5e-3..=-15.2e-3).contains(&epi), "epi {} mm", epi * 1e3);
}
