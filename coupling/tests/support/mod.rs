//! The CI-size systolic set-up shared by the systolic integration tests:
//! seed 1's endo + mid design on the CI mesh, a 3.2 mm lattice at dt 4e-5 s
//! (the 1.6 mm cases' dx/dt), RR + WALE.

use coupling::aortic::AorticLoad;
use coupling::delta::Kernel;
use coupling::fsi::CouplingSettings;
use coupling::systole::{FluidParameters, SystoleSetup};
use coupling::valve::OutletShape;
use fe::myocardium::CavityMode;
use fe::myocardium::presets::{CI_MESH, seed1_endo_mid, seed1_shape};
use lbm::Operator;

/// The set-up with the cap (base) plane at `z_cap_m`.
pub fn setup(z_cap_m: f64) -> SystoleSetup {
    let built = seed1_endo_mid(CI_MESH, 0.3, CavityMode::NoLoad)
        .build()
        .unwrap();
    let shape = seed1_shape();
    SystoleSetup {
        structure: built.model,
        markers: built.markers,
        endocardium: "endo".into(),
        z_cap_m,
        cavity_radius_m: shape.outer_radius_m - shape.wall_thickness_m,
        cavity_depth_m: shape.base_to_apex_m - shape.wall_thickness_m,
        fluid: FluidParameters {
            dx_m: 3.2e-3,
            dt_s: 4e-5,
            density_kg_m3: 1050.0,
            viscosity_pa_s: 0.0035,
            velocity_scale_m_s: 1.5,
            operator: Operator::RecursiveRegularized,
            arithmetic: lbm::Arithmetic::F64,
            wale_cw: Some(0.325),
        },
        kernel: Kernel::Peskin4,
        marker_retraction_m: Kernel::Peskin4.effective_wall_offset_cells() * 3.2e-3,
        forcing_iterations: 1,
        forcing_warm_start: true,
        coupling: CouplingSettings::default(),
        structural_damping_per_s: 0.0,
        wall_mass_rescaling: false,
        outlet: OutletShape::WholeCap,
        aortic: AorticLoad::default(),
        particles: 500,
        low_velocity_threshold_m_s: 0.2,
        end_time_s: 0.01,
        ramp_time_s: 0.3,
        activation: 1.0,
        tawss_threshold_pa: 0.2,
        wss_model: coupling::wss::WssModel::BoundaryLayer,
        sample_interval_steps: 10,
        valve_dwell_s: 2e-3,
        valve_opening_time_s: coupling::valve::DEFAULT_OPENING_TIME_S,
        exterior_follows_lv: true,
        margin_cells: coupling::systole::layout::MARGIN_CELLS,
    }
}
