//! Range and consistency checks of a parsed case, before any work starts.
//!
//! The ranges are physical plausibility bounds, not tuning: each says why.

use super::check::{Checker, key, show};
use super::schema::*;

/// Check the whole case; every problem is collected.
pub fn validate_case(c: &CaseFile, ck: &mut Checker) {
    meta(&c.case, ck);
    let physics = c.case.physics;
    let needs_solid = matches!(physics, Physics::Structure | Physics::Fsi);
    let needs_fluid = matches!(physics, Physics::Fluid | Physics::Fsi);

    let material_names: Vec<&str> = c.materials.iter().map(|m| m.name.as_str()).collect();
    for (i, m) in c.materials.iter().enumerate() {
        material(&format!("materials[{i}]"), m, ck);
        if material_names.iter().filter(|n| **n == m.name).count() > 1 {
            ck.fail(
                format!("materials[{i}].name"),
                format!("{:?}", m.name),
                "material names must be unique",
            );
        }
    }
    let known_material = |ck: &mut Checker, k: &str, name: &str| {
        if !material_names.contains(&name) {
            ck.fail(
                k,
                format!("{name:?}"),
                format!("no such material; defined: {material_names:?}"),
            );
        }
    };

    if needs_solid {
        match &c.geometry {
            None => ck.fail(
                "geometry",
                "",
                "missing section: a structure or fsi case needs [geometry]",
            ),
            Some(g) => {
                geometry(g, ck);
                known_material(ck, "geometry.material", &g.material);
            }
        }
        if c.materials.is_empty() {
            ck.fail(
                "materials",
                "",
                "missing section: define at least one [[materials]]",
            );
        }
        if let (Some(g), Some(m)) = (&c.geometry, &c.mesh) {
            mesh(g.kind, m, ck);
        } else if c.mesh.is_none() {
            ck.fail(
                "mesh",
                "",
                "missing section: a structure or fsi case needs [mesh]",
            );
        }
    } else {
        for (name, present) in [
            ("geometry", c.geometry.is_some()),
            ("mesh", c.mesh.is_some()),
            ("actuators", !c.actuators.is_empty()),
            ("restraint", c.restraint.is_some()),
            ("support", c.support.is_some()),
            ("loads", c.loads.is_some()),
            ("cavity", c.cavity.is_some()),
            ("solver", c.solver.is_some()),
        ] {
            if present {
                ck.fail(name, "", "not used: case.physics = \"fluid\" has no solid");
            }
        }
    }

    let lv = c
        .geometry
        .as_ref()
        .map(|g| {
            matches!(
                g.kind,
                GeometryKind::IdealizedLv | GeometryKind::TruncatedEllipsoid
            )
        })
        .unwrap_or(false);
    for (i, a) in c.actuators.iter().enumerate() {
        let s = format!("actuators[{i}]");
        actuator(&s, a, ck);
        known_material(ck, &key(&s, "material"), &a.material);
        if !lv {
            ck.fail(
                key(&s, "layer"),
                "",
                "actuator layouts by layer and helix angle need geometry.kind = \"idealized_lv\" or \"truncated_ellipsoid\"",
            );
        }
    }
    if let Some(r) = &c.restraint {
        restraint(r, ck);
    }
    if let Some(s) = &c.support {
        support(s, ck);
    }
    if let Some(l) = &c.loads {
        loads(l, ck);
    }
    let kind = c.geometry.as_ref().map(|g| g.kind);
    let capped_tube = c
        .geometry
        .as_ref()
        .is_some_and(|g| g.kind == GeometryKind::Tube && g.capped == Some(true));
    if let Some(d) = c.loads.as_ref().and_then(|l| l.end_displacement_mm)
        && !matches!(kind, Some(GeometryKind::Box | GeometryKind::Dogbone))
    {
        ck.fail(
            "loads.end_displacement_mm",
            format!("{d}"),
            "only a box or dogbone geometry has the x = L end it moves",
        );
    }
    if let (Some(s), Some(k)) = (&c.support, kind) {
        // which supports each geometry has the node sets for
        let allowed: &[SupportKind] = match k {
            GeometryKind::IdealizedLv | GeometryKind::TruncatedEllipsoid => {
                &[SupportKind::FixedBase, SupportKind::FlexibleBand]
            }
            GeometryKind::Tube if capped_tube => &[SupportKind::PinnedAxis],
            GeometryKind::Box | GeometryKind::Dogbone | GeometryKind::Tube => {
                &[SupportKind::ClampedEnd]
            }
        };
        if !allowed.contains(&s.kind) && s.kind != SupportKind::PinnedAxis {
            let names: Vec<String> = allowed
                .iter()
                .map(|a| format!("\"{}\"", support_name(*a)))
                .collect();
            ck.fail(
                "support.kind",
                support_name(s.kind),
                format!(
                    "this geometry allows {} (box, dog-bone: x = 0 end clamped; open tube: z = 0 end clamped; LV: base)",
                    names.join(" or ")
                ),
            );
        }
    }
    if let Some(s) = &c.support
        && s.kind == SupportKind::PinnedAxis
        && !capped_tube
    {
        ck.fail(
            "support.kind",
            "pinned_axis",
            "only a closed vessel (geometry.kind = \"tube\" with capped = true) can be held by its axis alone",
        );
    }
    if let Some(cv) = &c.cavity {
        cavity(cv, ck);
        if !lv {
            ck.fail(
                "cavity",
                "",
                "a fluid cavity needs an LV geometry (idealized_lv or truncated_ellipsoid)",
            );
        }
    }
    if let Some(s) = &c.solver {
        solver(s, ck);
        if s.kind == SolverKind::Explicit && crate::run::myocardium::applies(c) {
            explicit_lv(s, c.time.as_ref(), ck);
        }
    }

    if needs_fluid {
        match &c.fluid {
            None => ck.fail(
                "fluid",
                "",
                "missing section: a fluid or fsi case needs [fluid]",
            ),
            Some(f) => fluid(f, physics, ck),
        }
    } else if c.fluid.is_some() {
        ck.fail(
            "fluid",
            "",
            "not used: case.physics = \"structure\" has no fluid",
        );
    }
    if physics == Physics::Fsi {
        if c.coupling.is_none() {
            ck.fail(
                "coupling",
                "",
                "missing section: an fsi case needs [coupling]",
            );
        }
        if c.outlet.is_none() {
            ck.fail("outlet", "", "missing section: an fsi case needs [outlet]");
        }
        if c.aortic.is_none() {
            ck.fail("aortic", "", "missing section: an fsi case needs [aortic]");
        }
    } else {
        for (name, present) in [
            ("coupling", c.coupling.is_some()),
            ("outlet", c.outlet.is_some()),
            ("aortic", c.aortic.is_some()),
            ("particles", c.particles.is_some()),
        ] {
            if present {
                ck.fail(
                    name,
                    "",
                    format!("not used: only case.physics = \"fsi\" couples fluid and structure (this case is {:?})", physics.as_str()),
                );
            }
        }
    }
    if let Some(cp) = &c.coupling {
        coupling(cp, ck);
    }
    if let Some(o) = &c.outlet {
        outlet(o, c.geometry.as_ref(), ck);
    }
    if let Some(a) = &c.aortic {
        aortic(a, ck);
    }
    if let Some(p) = &c.particles {
        ck.count(
            "particles.count",
            p.count,
            0,
            10_000_000,
            "tracer count; 10^7 would need gigabytes",
        );
        ck.range(
            "particles.low_velocity_threshold_m_s",
            p.low_velocity_threshold_m_s,
            0.0,
            10.0,
            "m/s",
            "seed 001 uses 0.2 m/s",
        );
    }
    match &c.time {
        Some(t) => time(t, ck),
        None if physics != Physics::Structure => ck.fail(
            "time",
            "",
            "missing section: a fluid or fsi case needs [time] with end_time_s",
        ),
        None => {}
    }
    if let Some(o) = &c.output {
        output(o, ck);
    }
    if let Some(m) = &c.metrics {
        ck.range(
            "metrics.tawss_threshold_pa",
            m.tawss_threshold_pa,
            0.0,
            100.0,
            "Pa",
            "seed 001 uses 0.2 Pa",
        );
        ck.range(
            "metrics.marker_plane_fraction",
            m.marker_plane_fraction,
            0.0,
            1.0,
            "",
            "fraction of base-to-apex height, from the apex",
        );
    }
}

fn meta(m: &CaseMeta, ck: &mut Checker) {
    let ok = !m.name.is_empty()
        && m.name.len() <= 64
        && m.name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if !ok {
        ck.fail(
            "case.name",
            format!("{:?}", m.name),
            "must be 1-64 characters of [A-Za-z0-9_-]: it names the output folder",
        );
    }
}

const GEOM_KEYS: [&str; 15] = [
    "outer_radius_mm",
    "base_to_apex_mm",
    "wall_thickness_mm",
    "endo_short_radius_mm",
    "endo_long_radius_mm",
    "epi_short_radius_mm",
    "epi_long_radius_mm",
    "base_z_mm",
    "length_mm",
    "width_mm",
    "height_mm",
    "gauge_length_mm",
    "gauge_width_mm",
    "fillet_radius_mm",
    "capped",
];

fn geometry_values(g: &Geometry) -> [Option<f64>; 15] {
    [
        g.outer_radius_mm,
        g.base_to_apex_mm,
        g.wall_thickness_mm,
        g.endo_short_radius_mm,
        g.endo_long_radius_mm,
        g.epi_short_radius_mm,
        g.epi_long_radius_mm,
        g.base_z_mm,
        g.length_mm,
        g.width_mm,
        g.height_mm,
        g.gauge_length_mm,
        g.gauge_width_mm,
        g.fillet_radius_mm,
        g.capped.map(|b| if b { 1.0 } else { 0.0 }),
    ]
}

fn geometry(g: &Geometry, ck: &mut Checker) {
    use GeometryKind::*;
    let wanted: &[&str] = match g.kind {
        IdealizedLv => &["outer_radius_mm", "base_to_apex_mm", "wall_thickness_mm"],
        TruncatedEllipsoid => &[
            "endo_short_radius_mm",
            "endo_long_radius_mm",
            "epi_short_radius_mm",
            "epi_long_radius_mm",
            "base_z_mm",
        ],
        Box => &["length_mm", "width_mm", "height_mm"],
        Dogbone => &[
            "length_mm",
            "width_mm",
            "height_mm",
            "gauge_length_mm",
            "gauge_width_mm",
            "fillet_radius_mm",
        ],
        Tube => &[
            "outer_radius_mm",
            "wall_thickness_mm",
            "length_mm",
            "capped",
        ],
    };
    let values = geometry_values(g);
    let kind = format!("{:?}", g.kind);
    for (name, v) in GEOM_KEYS.iter().zip(values) {
        let k = key("geometry", name);
        let used = wanted.contains(name);
        match (used, v) {
            (true, None) => ck.fail(k, "", format!("missing: geometry.kind = {kind} needs it")),
            (false, Some(v)) => ck.fail(
                k,
                format!("{v}"),
                format!("not used by geometry.kind = {kind}"),
            ),
            (true, Some(v)) if *name != "capped" && *name != "base_z_mm" => {
                ck.positive_up_to(&k, v, 1000.0, "mm", "a length of the solid (at most 1 m)")
            }
            _ => {}
        }
    }
    let lv = matches!(g.kind, IdealizedLv | TruncatedEllipsoid);
    for (name, v) in [
        ("fiber_helix_endo_deg", g.fiber_helix_endo_deg),
        ("fiber_helix_epi_deg", g.fiber_helix_epi_deg),
    ] {
        let k = key("geometry", name);
        match (lv, v) {
            (true, Some(a)) => ck.range(
                &k,
                a,
                -90.0,
                90.0,
                "deg",
                "fibre angle from the circumferential direction",
            ),
            (false, v) => ck.unused(&k, &v, "only LV geometries have a fibre helix"),
            _ => {}
        }
    }
    match g.kind {
        IdealizedLv => {
            if let (Some(r), Some(t)) = (g.outer_radius_mm, g.wall_thickness_mm)
                && t >= r
            {
                ck.fail(
                    "geometry.wall_thickness_mm",
                    format!("{t}"),
                    format!(
                        "must be less than geometry.outer_radius_mm = {r}: the cavity would vanish"
                    ),
                );
            }
            if let (Some(h), Some(t)) = (g.base_to_apex_mm, g.wall_thickness_mm)
                && t >= h
            {
                ck.fail(
                    "geometry.wall_thickness_mm",
                    format!("{t}"),
                    format!("must be less than geometry.base_to_apex_mm = {h}"),
                );
            }
        }
        TruncatedEllipsoid => {
            let pairs = [
                (
                    "epi_short_radius_mm",
                    g.epi_short_radius_mm,
                    "endo_short_radius_mm",
                    g.endo_short_radius_mm,
                ),
                (
                    "epi_long_radius_mm",
                    g.epi_long_radius_mm,
                    "endo_long_radius_mm",
                    g.endo_long_radius_mm,
                ),
            ];
            for (ko, o, ki, i) in pairs {
                if let (Some(o), Some(i)) = (o, i)
                    && o <= i
                {
                    ck.fail(
                        key("geometry", ko),
                        format!("{o}"),
                        format!(
                            "must exceed geometry.{ki} = {i}: the wall would have no thickness"
                        ),
                    );
                }
            }
            if let (Some(b), Some(rl)) = (g.base_z_mm, g.endo_long_radius_mm)
                && (b <= -rl || b >= rl)
            {
                ck.fail(
                    "geometry.base_z_mm",
                    format!("{b}"),
                    format!("must be in (-{rl}, {rl}) mm: the base plane must cut the endocardium"),
                );
            }
        }
        Dogbone => {
            if let (Some(gw), Some(w)) = (g.gauge_width_mm, g.width_mm)
                && gw >= w
            {
                ck.fail(
                    "geometry.gauge_width_mm",
                    format!("{gw}"),
                    format!("must be below geometry.width_mm = {w}"),
                );
            }
            if let (Some(gl), Some(l)) = (g.gauge_length_mm, g.length_mm)
                && gl >= l
            {
                ck.fail(
                    "geometry.gauge_length_mm",
                    format!("{gl}"),
                    format!("must be below geometry.length_mm = {l}"),
                );
            }
            if let (Some(r), Some(gw), Some(w)) = (g.fillet_radius_mm, g.gauge_width_mm, g.width_mm)
                && gw < w
                && r < 0.5 * (w - gw)
            {
                ck.fail(
                    "geometry.fillet_radius_mm",
                    format!("{r}"),
                    format!(
                        "must be at least (geometry.width_mm - geometry.gauge_width_mm) / 2 = {}: the arc must reach the grip width",
                        0.5 * (w - gw)
                    ),
                );
            }
        }
        Tube => {
            if let (Some(r), Some(t)) = (g.outer_radius_mm, g.wall_thickness_mm)
                && t >= r
            {
                ck.fail(
                    "geometry.wall_thickness_mm",
                    format!("{t}"),
                    format!("must be less than geometry.outer_radius_mm = {r}"),
                );
            }
        }
        Box => {}
    }
}

fn mesh(kind: GeometryKind, m: &Mesh, ck: &mut Checker) {
    // LVs and tubes are meshed in (circumferential, longitudinal, transmural).
    let lv = matches!(
        kind,
        GeometryKind::IdealizedLv | GeometryKind::TruncatedEllipsoid | GeometryKind::Tube
    );
    let lv_keys = [
        ("circumferential", m.circumferential, 4),
        ("longitudinal", m.longitudinal, 1),
        ("transmural", m.transmural, 1),
    ];
    let box_keys = [
        ("along_length", m.along_length, 1),
        ("along_width", m.along_width, 1),
        ("along_height", m.along_height, 1),
    ];
    let (used, unused, what) = if lv {
        (lv_keys, box_keys, "an LV or tube geometry")
    } else {
        (box_keys, lv_keys, "a box or dogbone geometry")
    };
    for (name, v, lo) in used {
        let k = key("mesh", name);
        match v {
            None => ck.fail(k, "", format!("missing: {what} needs element counts")),
            Some(n) => ck.count(&k, n, lo, 2000, "element count along this direction"),
        }
    }
    for (name, v, _) in unused {
        ck.unused(
            &key("mesh", name),
            &v,
            &format!("not a direction of {what}"),
        );
    }
    if m.apex == ApexKey::Square {
        let k = key("mesh", "apex");
        if !matches!(
            kind,
            GeometryKind::IdealizedLv | GeometryKind::TruncatedEllipsoid
        ) {
            ck.fail(
                k,
                "\"square\"",
                "only an LV (ellipsoid) geometry has an apex to close",
            );
        } else {
            let nc = m.circumferential.unwrap_or(8);
            let nl = m.longitudinal.unwrap_or(2);
            if nc % 8 != 0 || nl < 2 {
                ck.fail(
                    k,
                    format!("\"square\" with mesh.circumferential = {nc}, mesh.longitudinal = {nl}"),
                    "the square core needs mesh.circumferential a multiple of 8 and mesh.longitudinal >= 2",
                );
            }
        }
    }
    if let Some(n) = m.actuator_subpoints {
        ck.count(
            &key("mesh", "actuator_subpoints"),
            n,
            1,
            16,
            "actuator membership sub-points per direction per Gauss-point octant",
        );
    }
}

fn material(s: &str, m: &Material, ck: &mut Checker) {
    use MaterialModel::*;
    ck.positive_up_to(
        &key(s, "density_kg_m3"),
        m.density_kg_m3,
        25_000.0,
        "kg/m3",
        "mass density",
    );
    let model = format!("{:?}", m.model);
    let all: [(&str, Option<f64>); 10] = [
        ("c10_mpa", m.c10_mpa),
        ("d1_per_mpa", m.d1_per_mpa),
        ("youngs_modulus_mpa", m.youngs_modulus_mpa),
        ("poisson_ratio", m.poisson_ratio),
        ("c_kpa", m.c_kpa),
        ("bf", m.bf),
        ("bt", m.bt),
        ("bfs", m.bfs),
        ("k1_mpa", m.k1_mpa),
        ("k2", m.k2),
    ];
    let wanted: &[&str] = match m.model {
        NeoHookean => &["c10_mpa", "d1_per_mpa"],
        LinearElastic => &["youngs_modulus_mpa", "poisson_ratio"],
        Guccione => &["c_kpa", "bf", "bt", "bfs"],
        Hgo => &["c10_mpa", "d1_per_mpa", "k1_mpa", "k2"],
    };
    for (name, v) in all {
        let k = key(s, name);
        match (wanted.contains(&name), v) {
            (true, None) => ck.fail(k, "", format!("missing: model = {model} needs it")),
            (false, Some(v)) => ck.fail(k, format!("{v}"), format!("not used by model = {model}")),
            (true, Some(v)) => match name {
                "c10_mpa" => ck.positive_up_to(&k, v, 1.0e4, "MPa", "shear modulus mu = 2 C10 must be positive"),
                "d1_per_mpa" => ck.positive_up_to(
                    &k,
                    v,
                    1.0e4,
                    "1/MPa",
                    "D1 = 2/K must be positive; a very small D1 is nearly incompressible",
                ),
                "youngs_modulus_mpa" => ck.positive_up_to(&k, v, 1.0e6, "MPa", "Young's modulus"),
                "poisson_ratio" if !(v > -1.0 && v < 0.5) => ck.fail(
                    k,
                    format!("{v}"),
                    "must be in (-1, 0.5): nu = 0.5 is incompressible and has no finite bulk modulus",
                ),
                "c_kpa" => ck.positive_up_to(&k, v, 1.0e6, "kPa", "Guccione scaling constant"),
                "bf" | "bt" | "bfs" => ck.range(&k, v, 0.0, 1000.0, "", "Guccione exponent coefficient"),
                "k1_mpa" => ck.range(&k, v, 0.0, 1.0e5, "MPa", "HGO fibre stiffness"),
                "k2" => ck.range(&k, v, 0.0, 1.0e3, "", "HGO fibre exponent"),
                _ => {}
            },
            (false, None) => {}
        }
    }
    match (m.model, m.bulk_modulus_kpa) {
        (Guccione, Some(k)) => ck.positive_up_to(
            &key(s, "bulk_modulus_kpa"),
            k,
            1.0e9,
            "kPa",
            "penalty bulk modulus",
        ),
        (_, v @ Some(_)) => ck.unused(
            &key(s, "bulk_modulus_kpa"),
            &v,
            "only model = Guccione takes a penalty bulk modulus; others derive K from d1 or nu",
        ),
        _ => {}
    }
    match (m.model, m.fiber_angle_deg) {
        (Hgo, Some(a)) => ck.range(
            &key(s, "fiber_angle_deg"),
            a,
            -90.0,
            90.0,
            "deg",
            "fibre angle to the axis",
        ),
        (Hgo, None) => ck.fail(
            key(s, "fiber_angle_deg"),
            "",
            "missing: model = Hgo needs the fibre angle",
        ),
        (_, v) => ck.unused(
            &key(s, "fiber_angle_deg"),
            &v,
            "only model = Hgo has fibres",
        ),
    }
}

fn actuator(s: &str, a: &Actuator, ck: &mut Checker) {
    ck.range(
        &key(s, "helix_angle_deg"),
        a.helix_angle_deg,
        -90.0,
        90.0,
        "deg",
        "angle from the basal plane; 0 is circumferential",
    );
    ck.count(
        &key(s, "count"),
        a.count,
        1,
        64,
        "actuators equally spaced around the circumference",
    );
    ck.range(
        &key(s, "axial_strain"),
        a.axial_strain,
        -0.9,
        0.9,
        "",
        "free axial active strain (negative = contraction); |strain| >= 0.9 is beyond any PAM",
    );
    ck.range(
        &key(s, "transverse_strain"),
        a.transverse_strain,
        -0.9,
        3.0,
        "",
        "free transverse active strain (positive = expansion)",
    );
    if let Some(sc) = &a.scales {
        if sc.len() as i64 != a.count {
            ck.fail(
                key(s, "scales"),
                format!("{} values", sc.len()),
                format!("must have `count` = {} values", a.count),
            );
        }
        for (i, v) in sc.iter().enumerate() {
            ck.range(
                &format!("{}[{i}]", key(s, "scales")),
                *v,
                0.0,
                2.0,
                "",
                "0 switches that actuator off",
            );
        }
    }
    if let Some(d) = a.depth {
        ck.range(
            &key(s, "depth"),
            d,
            0.0,
            1.0,
            "",
            "transmural fraction, 0 endo to 1 epi",
        );
    }
    let (lo, hi) = (
        a.span_apex_fraction.unwrap_or(0.3),
        a.span_base_fraction.unwrap_or(0.95),
    );
    ck.range(
        &key(s, "span_apex_fraction"),
        lo,
        0.05,
        0.99,
        "",
        "meridian fraction from the apex",
    );
    ck.range(
        &key(s, "span_base_fraction"),
        hi,
        lo + 1e-3,
        1.0,
        "",
        "meridian fraction, above span_apex_fraction",
    );
    if let Some(p) = a.phase_deg {
        ck.range(
            &key(s, "phase_deg"),
            p,
            -360.0,
            360.0,
            "deg",
            "azimuth of the first actuator",
        );
    }
    ck.range(
        &key(s, "activation_scale"),
        a.activation_scale,
        0.0,
        2.0,
        "",
        "0 switches the actuator off",
    );
    match a.kind {
        ActuatorKind::Mckibben => {
            let d = ck.required(
                &key(s, "diameter_mm"),
                &a.diameter_mm,
                "a cylindrical McKibben needs its diameter",
            );
            if let Some(d) = d {
                ck.positive_up_to(&key(s, "diameter_mm"), *d, 100.0, "mm", "actuator diameter");
            }
            ck.unused(
                &key(s, "width_mm"),
                &a.width_mm,
                "a cylindrical McKibben has a diameter",
            );
            ck.unused(
                &key(s, "thickness_mm"),
                &a.thickness_mm,
                "a cylindrical McKibben has a diameter",
            );
            ck.unused(
                &key(s, "transverse_strain_2"),
                &a.transverse_strain_2,
                "a cylindrical McKibben expands equally in both transverse directions",
            );
        }
        ActuatorKind::FlatMckibben | ActuatorKind::Fppam => {
            for (name, v) in [("width_mm", &a.width_mm), ("thickness_mm", &a.thickness_mm)] {
                if let Some(v) = ck.required(
                    &key(s, name),
                    v,
                    "a flat actuator needs width and thickness",
                ) {
                    ck.positive_up_to(&key(s, name), *v, 100.0, "mm", "actuator cross-section");
                }
            }
            ck.unused(
                &key(s, "diameter_mm"),
                &a.diameter_mm,
                "a flat actuator has width and thickness",
            );
            if let Some(v) = ck.required(
                &key(s, "transverse_strain_2"),
                &a.transverse_strain_2,
                "a flat actuator expands unequally: give the thickness-direction strain",
            ) {
                ck.range(
                    &key(s, "transverse_strain_2"),
                    *v,
                    -0.9,
                    3.0,
                    "",
                    "free strain across the thickness",
                );
            }
        }
    }
}

fn restraint(r: &Restraint, ck: &mut Checker) {
    ck.positive_up_to(
        "restraint.thickness_mm",
        r.thickness_mm,
        50.0,
        "mm",
        "restraint layer thickness",
    );
    ck.positive_up_to(
        "restraint.youngs_modulus_mpa",
        r.youngs_modulus_mpa,
        1.0e6,
        "MPa",
        "Young's modulus",
    );
    if !(r.poisson_ratio > -1.0 && r.poisson_ratio < 0.5) {
        ck.fail(
            "restraint.poisson_ratio",
            format!("{}", r.poisson_ratio),
            "must be in (-1, 0.5)",
        );
    }
}

/// The case-file spelling of a support kind.
fn support_name(k: SupportKind) -> &'static str {
    match k {
        SupportKind::FixedBase => "fixed_base",
        SupportKind::FlexibleBand => "flexible_band",
        SupportKind::ClampedEnd => "clamped_end",
        SupportKind::PinnedAxis => "pinned_axis",
    }
}

fn support(s: &Support, ck: &mut Checker) {
    let band = s.kind == SupportKind::FlexibleBand;
    let fields = [
        ("stiffness_kpa_per_mm", s.stiffness_kpa_per_mm),
        ("band_start_mm", s.band_start_mm),
        ("band_end_mm", s.band_end_mm),
    ];
    for (name, v) in fields {
        let k = key("support", name);
        if band {
            if let Some(v) = ck.required(&k, &v, "a flexible band needs stiffness and extent") {
                ck.range(
                    &k,
                    *v,
                    0.0,
                    1.0e6,
                    if name.starts_with("stiff") {
                        "kPa/mm"
                    } else {
                        "mm"
                    },
                    "non-negative",
                );
            }
        } else {
            ck.unused(&k, &v, "only support.kind = \"flexible_band\" uses it");
        }
    }
    if let (Some(a), Some(b)) = (s.band_start_mm, s.band_end_mm)
        && b <= a
    {
        ck.fail(
            "support.band_end_mm",
            format!("{b}"),
            format!("must exceed support.band_start_mm = {a}"),
        );
    }
}

fn loads(l: &Loads, ck: &mut Checker) {
    if let Some(p) = l.pressure_kpa {
        ck.range(
            "loads.pressure_kpa",
            p,
            -1000.0,
            1000.0,
            "kPa",
            "follower pressure; |p| > 1 MPa tears silicone",
        );
    }
    if let Some(t) = l.active_tension_kpa {
        ck.range(
            "loads.active_tension_kpa",
            t,
            0.0,
            1000.0,
            "kPa",
            "active fibre tension",
        );
    }
    if let Some(d) = l.end_displacement_mm {
        ck.range(
            "loads.end_displacement_mm",
            d,
            -1000.0,
            1000.0,
            "mm",
            "end displacement of a box or dog-bone",
        );
    }
    if let Some(b) = l.body_force_n_m3 {
        for (i, v) in b.iter().enumerate() {
            ck.range(
                &format!("loads.body_force_n_m3[{i}]"),
                *v,
                -1.0e7,
                1.0e7,
                "N/m3",
                "body force density",
            );
        }
    }
}

fn cavity(c: &Cavity, ck: &mut Checker) {
    match c.mode {
        CavityMode::NoLoad => {
            ck.unused(
                "cavity.bulk_modulus_mpa",
                &c.bulk_modulus_mpa,
                "no-load mode has p = 0",
            );
            ck.unused(
                "cavity.pressure_mmhg",
                &c.pressure_mmhg,
                "no-load mode has p = 0",
            );
        }
        CavityMode::Blocked | CavityMode::NoLoadAndBlocked => {
            if let Some(k) = c.bulk_modulus_mpa {
                ck.positive_up_to(
                    "cavity.bulk_modulus_mpa",
                    k,
                    1.0e4,
                    "MPa",
                    "fluid bulk modulus (default 2.4 MPa, water-like)",
                );
            }
            ck.unused(
                "cavity.pressure_mmhg",
                &c.pressure_mmhg,
                "blocked mode computes the pressure",
            );
        }
        CavityMode::Prescribed => {
            if let Some(p) = ck.required(
                "cavity.pressure_mmhg",
                &c.pressure_mmhg,
                "prescribed mode needs the pressure",
            ) {
                ck.range(
                    "cavity.pressure_mmhg",
                    *p,
                    -500.0,
                    2000.0,
                    "mmHg",
                    "cavity pressure",
                );
            }
            ck.unused(
                "cavity.bulk_modulus_mpa",
                &c.bulk_modulus_mpa,
                "prescribed mode has no enclosed fluid",
            );
        }
    }
}

/// An explicit LV run is the quasi-static procedure of `fe::quasi_static`:
/// the mass is scaled to `time.dt_s`, and the activation is held from
/// `time.ramp_time_s` to `time.end_time_s`.
fn explicit_lv(s: &StructuralSolver, t: Option<&Time>, ck: &mut Checker) {
    if s.mass_scaling != 1.0 {
        ck.fail(
            "solver.mass_scaling",
            show(s.mass_scaling),
            "must be 1 for an explicit LV run: it scales the mass to the step time.dt_s instead",
        );
    }
    let ramp = t
        .and_then(|t| t.ramp_time_s)
        .unwrap_or(fe::quasi_static::QuasiStaticSettings::default().ramp_time_s);
    if ramp <= 0.0 {
        ck.fail(
            "time.ramp_time_s",
            show(ramp),
            "must be > 0 s for an explicit LV run (the activation ramp)",
        );
    }
    // the rest test needs a hold of at least its confirmation window, a tenth of the ramp
    if let Some(t) = t
        && t.end_time_s < 1.1 * ramp
    {
        ck.fail(
            "time.end_time_s",
            show(t.end_time_s),
            format!(
                "must be at least 1.1 x time.ramp_time_s = {ramp} s for an explicit LV run (the activation is held after its ramp until at rest, which takes a hold of at least a tenth of the ramp to confirm)"
            ),
        );
    }
}

fn solver(s: &StructuralSolver, ck: &mut Checker) {
    ck.count(
        "solver.load_steps",
        s.load_steps,
        1,
        100_000,
        "initial load increments",
    );
    if let Some(m) = s.max_load_increment {
        ck.range(
            "solver.max_load_increment",
            m,
            1e-4,
            1.0,
            "",
            "largest load increment, a fraction of the load (at least the solver's smallest increment, 1e-4)",
        );
    }
    ck.count(
        "solver.max_newton_iterations",
        s.max_newton_iterations,
        1,
        1000,
        "Newton iterations per increment",
    );
    ck.range(
        "solver.residual_tolerance",
        s.residual_tolerance,
        1e-14,
        1e-2,
        "",
        "relative residual norm",
    );
    ck.range(
        "solver.stabilization_energy_fraction",
        s.stabilization_energy_fraction,
        0.0,
        0.1,
        "",
        "dissipated over strain energy per increment (0 = no stabilization)",
    );
    if s.self_contact_penalty != 0.0 {
        ck.range(
            "solver.self_contact_penalty",
            s.self_contact_penalty,
            0.1,
            1000.0,
            "",
            "endocardial self-contact penalty factor (or exactly 0 = no contact)",
        );
    }
    if let Some(a) = s.damping_per_s {
        ck.range(
            "solver.damping_per_s",
            a,
            0.0,
            1.0e5,
            "1/s",
            "mass-proportional damping of an explicit (quasi-static) run",
        );
    }
    ck.range(
        "solver.mass_scaling",
        s.mass_scaling,
        1.0,
        1.0e6,
        "",
        "explicit mass-scaling factor (1 = none)",
    );
}

fn fluid(f: &Fluid, physics: Physics, ck: &mut Checker) {
    ck.positive_up_to(
        "fluid.density_kg_m3",
        f.density_kg_m3,
        25_000.0,
        "kg/m3",
        "fluid density (blood 1050)",
    );
    ck.positive_up_to(
        "fluid.viscosity_pa_s",
        f.viscosity_pa_s,
        1.0e3,
        "Pa s",
        "dynamic viscosity (blood 0.0035)",
    );
    ck.positive_up_to("fluid.dx_mm", f.dx_mm, 100.0, "mm", "lattice spacing");
    ck.positive_up_to("fluid.dt_s", f.dt_s, 1.0, "s", "lattice time step");
    ck.range(
        "fluid.velocity_scale_m_s",
        f.velocity_scale_m_s,
        0.0,
        100.0,
        "m/s",
        "peak flow speed, for the Mach check",
    );
    ck.range(
        "fluid.wale_cw",
        f.wale_cw,
        0.0,
        2.0,
        "",
        "WALE constant (0.325 OpenFOAM, 0.25 code_saturne; 0 = no LES)",
    );
    if f.arithmetic == Arithmetic::F32 && f.precision != Precision::F32 {
        ck.fail(
            "fluid.arithmetic",
            "\"f32\"",
            "f32 arithmetic needs f32 storage: set fluid.precision = \"f32\", or arithmetic = \"f64\" (allowed: \"f64\", \"f32\")",
        );
    }
    ck.count(
        "fluid.margin_cells",
        f.margin_cells,
        0,
        1000,
        "cells between the solid and the box",
    );
    match (physics, f.cells) {
        (Physics::Fluid, None) => ck.fail(
            "fluid.cells",
            "",
            "missing: a fluid-only case needs the domain size in cells",
        ),
        (_, Some(c)) => {
            for (i, n) in c.iter().enumerate() {
                ck.count(
                    &format!("fluid.cells[{i}]"),
                    *n,
                    1,
                    4096,
                    "cells along this axis",
                );
            }
        }
        _ => {}
    }
    if let Some(b) = f.body_force_n_m3 {
        for (i, v) in b.iter().enumerate() {
            ck.range(
                &format!("fluid.body_force_n_m3[{i}]"),
                *v,
                -1.0e7,
                1.0e7,
                "N/m3",
                "body force density",
            );
        }
    }
    ck.count(
        "fluid.fault_check_interval",
        f.fault_check_interval,
        1,
        1_000_000,
        "steps between NaN / runaway checks",
    );
    let fluid_only = physics == Physics::Fluid;
    if !fluid_only {
        ck.unused(
            "fluid.periodic",
            &f.periodic,
            "an fsi case sizes and closes the box around the solid",
        );
        ck.unused(
            "fluid.origin_mm",
            &f.origin_mm,
            "an fsi case places the box around the solid",
        );
        if !f.boundaries.is_empty() {
            ck.fail(
                "fluid.boundaries",
                "",
                "not used: the fsi outlet is set in [outlet]",
            );
        }
        if !f.obstacles.is_empty() {
            ck.fail(
                "fluid.obstacles",
                "",
                "not used: the fsi wall is the immersed boundary",
            );
        }
    }
    let periodic = f.periodic.unwrap_or([false; 3]);
    if f.initial == InitialFlow::TaylorGreen && periodic != [true; 3] {
        ck.fail(
            "fluid.initial",
            "\"taylor_green\"",
            "a Taylor-Green vortex needs fluid.periodic = [true, true, true]",
        );
    }
    let mut seen = Vec::new();
    for (i, b) in f.boundaries.iter().enumerate() {
        let s = format!("fluid.boundaries[{i}]");
        let axis = match b.face {
            BoxFace::XMin | BoxFace::XMax => 0,
            BoxFace::YMin | BoxFace::YMax => 1,
            BoxFace::ZMin | BoxFace::ZMax => 2,
        };
        if periodic[axis] {
            ck.fail(
                key(&s, "face"),
                format!("{:?}", b.face),
                "this face's axis is periodic: it has no boundary",
            );
        }
        if seen.contains(&b.face) {
            ck.fail(
                key(&s, "face"),
                format!("{:?}", b.face),
                "a face takes one boundary",
            );
        }
        seen.push(b.face);
        let speed_ok = |ck: &mut Checker, v: &[f64; 3]| {
            for (j, x) in v.iter().enumerate() {
                ck.range(
                    &format!("{s}.velocity_m_s[{j}]"),
                    *x,
                    -100.0,
                    100.0,
                    "m/s",
                    "boundary velocity",
                );
            }
        };
        match b.kind {
            FluidBoundaryKind::VelocityInlet | FluidBoundaryKind::MovingWall => {
                let inlet = b.kind == FluidBoundaryKind::VelocityInlet;
                let what = if inlet { "an inlet" } else { "a moving wall" };
                if let Some(v) = ck.required(
                    &key(&s, "velocity_m_s"),
                    &b.velocity_m_s,
                    &format!("{what} needs its velocity"),
                ) {
                    speed_ok(ck, v);
                }
                ck.unused(
                    &key(&s, "pressure_pa"),
                    &b.pressure_pa,
                    &format!("{what} prescribes velocity"),
                );
                if !inlet {
                    ck.unused(&key(&s, "profile"), &b.profile, "a wall moves rigidly");
                }
            }
            FluidBoundaryKind::PressureOutlet => {
                if let Some(p) = ck.required(
                    &key(&s, "pressure_pa"),
                    &b.pressure_pa,
                    "an outlet needs its pressure",
                ) {
                    ck.range(
                        &key(&s, "pressure_pa"),
                        *p,
                        -1.0e6,
                        1.0e6,
                        "Pa",
                        "pressure relative to the reference",
                    );
                }
                ck.unused(
                    &key(&s, "velocity_m_s"),
                    &b.velocity_m_s,
                    "an outlet prescribes pressure",
                );
                ck.unused(
                    &key(&s, "profile"),
                    &b.profile,
                    "an outlet prescribes pressure",
                );
            }
        }
    }
    let mut names: Vec<&str> = Vec::new();
    for (i, o) in f.obstacles.iter().enumerate() {
        let s = format!("fluid.obstacles[{i}]");
        if names.contains(&o.name.as_str()) {
            ck.fail(
                key(&s, "name"),
                format!("{:?}", o.name),
                "obstacle names must be unique",
            );
        }
        names.push(&o.name);
        let needs: &[&str] = match o.shape {
            ObstacleShape::Sphere => &["centre_mm", "radius_mm"],
            ObstacleShape::Cylinder => &["centre_mm", "radius_mm", "axis"],
            ObstacleShape::Box => &["min_mm", "max_mm"],
            ObstacleShape::Stl => &["stl_file"],
        };
        let optional: &[&str] = match o.shape {
            ObstacleShape::Cylinder => &["length_mm"],
            _ => &[],
        };
        let present = [
            ("centre_mm", o.centre_mm.is_some()),
            ("radius_mm", o.radius_mm.is_some()),
            ("axis", o.axis.is_some()),
            ("length_mm", o.length_mm.is_some()),
            ("min_mm", o.min_mm.is_some()),
            ("max_mm", o.max_mm.is_some()),
            ("stl_file", o.stl_file.is_some()),
        ];
        for (name, here) in present {
            let k = key(&s, name);
            if needs.contains(&name) && !here {
                ck.fail(k, "", format!("missing: shape = {:?} needs it", o.shape));
            } else if here && !needs.contains(&name) && !optional.contains(&name) {
                ck.fail(k, "", format!("not used by shape = {:?}", o.shape));
            }
        }
        if let Some(r) = o.radius_mm {
            ck.positive_up_to(&key(&s, "radius_mm"), r, 1.0e4, "mm", "obstacle radius");
        }
        if let Some(l) = o.length_mm {
            ck.positive_up_to(&key(&s, "length_mm"), l, 1.0e5, "mm", "cylinder length");
        }
        if let Some(a) = o.axis
            && !(a.iter().all(|x| x.is_finite()) && a.iter().map(|x| x * x).sum::<f64>() > 0.0)
        {
            ck.fail(
                key(&s, "axis"),
                format!("{a:?}"),
                "must be a finite, non-zero direction",
            );
        }
        if let (Some(lo), Some(hi)) = (o.min_mm, o.max_mm)
            && (0..3).any(|j| hi[j].partial_cmp(&lo[j]) != Some(std::cmp::Ordering::Greater))
        {
            ck.fail(
                key(&s, "max_mm"),
                format!("{hi:?}"),
                format!("must exceed min_mm = {lo:?} on every axis"),
            );
        }
        if let Some(v) = o.velocity_m_s {
            for (j, x) in v.iter().enumerate() {
                ck.range(
                    &format!("{s}.velocity_m_s[{j}]"),
                    *x,
                    -100.0,
                    100.0,
                    "m/s",
                    "wall velocity",
                );
            }
        }
    }
}

fn coupling(c: &Coupling, ck: &mut Checker) {
    if let Some(r) = c.marker_retraction_cells {
        ck.range(
            "coupling.marker_retraction_cells",
            r,
            0.0,
            1.0,
            "lattice spacings",
            "marker retraction into the wall",
        );
    }
    ck.count(
        "coupling.multi_direct_iterations",
        c.multi_direct_iterations,
        1,
        50,
        "velocity corrections per step",
    );
    ck.range(
        "coupling.interface_tolerance",
        c.interface_tolerance,
        1e-12,
        1e-1,
        "",
        "relative interface residual",
    );
    ck.count(
        "coupling.max_sub_iterations",
        c.max_sub_iterations,
        1,
        1000,
        "strong-coupling sub-iterations per step",
    );
}

fn outlet(o: &Outlet, g: Option<&Geometry>, ck: &mut Checker) {
    if let Some(t) = o.valve_opening_time_ms {
        ck.range(
            "outlet.valve_opening_time_ms",
            t,
            0.0,
            100.0,
            "ms",
            "the time the valve takes to open",
        );
    }
    match o.kind {
        OutletKind::WholeCap => {
            ck.unused(
                "outlet.orifice_diameter_mm",
                &o.orifice_diameter_mm,
                "the whole cap is open",
            );
            ck.unused(
                "outlet.orifice_offset_mm",
                &o.orifice_offset_mm,
                "the whole cap is open",
            );
        }
        OutletKind::Orifice => {
            if let Some(d) = ck.required(
                "outlet.orifice_diameter_mm",
                &o.orifice_diameter_mm,
                "an orifice needs its diameter",
            ) {
                let max = g
                    .and_then(|g| {
                        g.outer_radius_mm
                            .zip(g.wall_thickness_mm)
                            .map(|(r, t)| 2.0 * (r - t))
                    })
                    .or_else(|| g.and_then(|g| g.endo_short_radius_mm.map(|r| 2.0 * r)))
                    .unwrap_or(200.0);
                ck.positive_up_to(
                    "outlet.orifice_diameter_mm",
                    *d,
                    max,
                    "mm",
                    "must fit inside the basal cap",
                );
            }
        }
    }
}

fn aortic(a: &Aortic, ck: &mut Checker) {
    let wk = [
        (
            "proximal_resistance_mmhg_s_per_ml",
            a.proximal_resistance_mmhg_s_per_ml,
        ),
        ("compliance_ml_per_mmhg", a.compliance_ml_per_mmhg),
        (
            "distal_resistance_mmhg_s_per_ml",
            a.distal_resistance_mmhg_s_per_ml,
        ),
    ];
    match a.kind {
        AorticKind::Windkessel => {
            for (name, v) in wk {
                let k = key("aortic", name);
                if let Some(v) = ck.required(&k, &v, "a 3-element Windkessel needs Rp, C and Rd") {
                    ck.positive_up_to(
                        &k,
                        *v,
                        1.0e3,
                        "",
                        "Windkessel parameter (REFERENCE.md: 0.058, 1.54, 0.889)",
                    );
                }
            }
            ck.unused(
                "aortic.waveform_csv",
                &a.waveform_csv,
                "a Windkessel computes the pressure",
            );
        }
        AorticKind::Waveform => {
            ck.required(
                "aortic.waveform_csv",
                &a.waveform_csv,
                "a waveform needs its CSV file (time_s,pressure_mmhg)",
            );
            for (name, v) in wk {
                ck.unused(
                    &key("aortic", name),
                    &v,
                    "only kind = \"windkessel\" uses it",
                );
            }
        }
        AorticKind::Builtin => {
            ck.unused(
                "aortic.waveform_csv",
                &a.waveform_csv,
                "kind = \"builtin\" uses the built-in waveform",
            );
            for (name, v) in wk {
                ck.unused(
                    &key("aortic", name),
                    &v,
                    "only kind = \"windkessel\" uses it",
                );
            }
        }
    }
    if let Some(p) = a.initial_pressure_mmhg {
        ck.range(
            "aortic.initial_pressure_mmhg",
            p,
            0.0,
            300.0,
            "mmHg",
            "aortic pressure at the start",
        );
    }
}

fn time(t: &Time, ck: &mut Checker) {
    ck.positive_up_to(
        "time.end_time_s",
        t.end_time_s,
        1.0e4,
        "s",
        "simulated duration",
    );
    if let Some(r) = t.ramp_time_s {
        ck.range(
            "time.ramp_time_s",
            r,
            0.0,
            1.0e4,
            "s",
            "actuation ramp duration",
        );
    }
    if let Some(dt) = t.dt_s {
        ck.positive_up_to(
            "time.dt_s",
            dt,
            t.end_time_s.max(0.0),
            "s",
            "structural step; at most the duration",
        );
    }
}

fn output(o: &Output, ck: &mut Checker) {
    if !o.fields.is_empty()
        && let Err(e) = crate::output::Selection::parse(&o.fields)
    {
        ck.fail("output.fields", format!("{:?}", o.fields), e.to_string());
    }
    ck.positive_up_to(
        "output.interval_s",
        o.interval_s,
        1.0e4,
        "s",
        "snapshot interval in simulated time",
    );
    ck.range(
        "output.restart_interval_min",
        o.restart_interval_min,
        0.0,
        1.0e4,
        "min",
        "wall-clock minutes between restart files; 0 writes none",
    );
    if let Some(d) = &o.directory {
        let p = std::path::Path::new(d);
        let escapes = p.is_absolute()
            || p.components().any(|c| {
                matches!(
                    c,
                    std::path::Component::ParentDir | std::path::Component::Prefix(_)
                )
            });
        if d.is_empty() || escapes {
            ck.fail(
                "output.directory",
                format!("{d:?}"),
                "must be a relative path without `..`: output never goes outside the run folder",
            );
        }
    }
}
