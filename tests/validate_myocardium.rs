//! The quick level of `systole validate myocardium-convergence` (27, 64 and
//! 125 membership sub-points on the CI mesh, both designs): the successive
//! differences of dLVV, dLVP and the rotation shrink and the captured
//! actuator volume approaches the nominal one. The checks and their bounds
//! are the problem's own (src/validate/myocardium.rs); this test fails if
//! any of them fails.

use systole::validate::{Level, registry};

#[test]
fn myocardium_convergence_quick_level_passes() {
    let problems = registry();
    let p = problems
        .iter()
        .find(|p| p.name == "myocardium-convergence")
        .expect("registered");
    let checks = (p.run)(Level::Quick).expect("the study runs");
    assert!(checks.len() >= 8, "{} checks", checks.len());
    let mut failed = Vec::new();
    for c in &checks {
        println!(
            "{:<48} {:>12.5} {:?} {}",
            c.quantity,
            c.measured,
            c.tolerance,
            if c.passed() { "pass" } else { "FAIL" }
        );
        if !c.passed() {
            failed.push(format!(
                "{}: {} ({:?}); {}",
                c.quantity, c.measured, c.tolerance, c.note
            ));
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}
