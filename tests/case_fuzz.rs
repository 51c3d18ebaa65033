//! Property test: the case parser never panics, whatever it is fed.

use proptest::prelude::*;
use systole::case::Case;

const KEYS: &[&str] = &[
    "name",
    "physics",
    "kind",
    "material",
    "outer_radius_mm",
    "wall_thickness_mm",
    "dx_mm",
    "dt_s",
    "helix_angle_deg",
    "count",
    "c10_mpa",
    "d1_per_mpa",
    "poisson_ratio",
    "cells",
    "interval_s",
    "directory",
    "end_time_s",
    "axial_strain",
    "transverse_strain",
    "mode",
    "bogus",
];
const SECTIONS: &[&str] = &[
    "[case]",
    "[geometry]",
    "[mesh]",
    "[[materials]]",
    "[[actuators]]",
    "[fluid]",
    "[coupling]",
    "[outlet]",
    "[aortic]",
    "[time]",
    "[output]",
    "[metrics]",
    "[cavity]",
    "[support]",
    "[nonsense]",
];

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| format!("{v:?}")),
        any::<i64>().prop_map(|v| v.to_string()),
        "[a-z_ ]{0,12}".prop_map(|s| format!("{s:?}")),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("[1, 2, 3]".to_string()),
        Just("[1.0, \"x\"]".to_string()),
        Just("true".to_string()),
        Just("{ a = 1 }".to_string()),
        Just("\"fsi\"".to_string()),
        Just("\"idealized_lv\"".to_string()),
    ]
}

fn toml_like() -> impl Strategy<Value = String> {
    let line = prop_oneof![
        prop::sample::select(SECTIONS).prop_map(str::to_string),
        (prop::sample::select(KEYS), value()).prop_map(|(k, v)| format!("{k} = {v}")),
    ];
    prop::collection::vec(line, 0..40).prop_map(|l| l.join("\n"))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = Case::from_toml(&text, "fuzz");
    }

    #[test]
    fn random_toml_never_panics(text in toml_like()) {
        let _ = Case::from_toml(&text, "fuzz");
    }

    #[test]
    fn mutated_default_case_never_panics(pos in 0usize..4000, junk in "[\\[\\]=\"a-z0-9._ \n-]{0,8}") {
        let base = systole::case::DEFAULT_CASE;
        let cut = base.char_indices().map(|(i, _)| i).nth(pos % base.len()).unwrap_or(0);
        let text = format!("{}{}{}", &base[..cut], junk, &base[cut..]);
        let _ = Case::from_toml(&text, "fuzz");
    }
}
