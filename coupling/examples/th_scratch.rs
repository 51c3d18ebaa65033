use coupling::problems::turek_hron::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let case = args.get(1).map(|s| s.as_str()).unwrap_or("fsi1");
    let d: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(20);
    let end: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1.0);
    let mut s = match case { "fsi1" => TurekHronSetup::fsi1(d), "cfd1" => TurekHronSetup::cfd1(d), _ => TurekHronSetup::fsi3(d) };
    s.end_time_s = end;
    for kv in args.iter().skip(4) {
        let (k, v) = kv.split_once('=').unwrap();
        match k {
            "u" => s.peak_lattice_speed = v.parse().unwrap(),
            "nz" => s.depth_cells = v.parse().unwrap(),
            "tol" => s.coupling.tolerance = v.parse().unwrap(),
            "vs" => s.coupling.velocity_scale_m_s = v.parse().unwrap(),
            "imc" => s.internal_mass_correction = v == "1",
            "fi" => s.forcing_iterations = v.parse().unwrap(),
            "along" => s.flag_divisions[0] = v.parse().unwrap(),
            "through" => s.flag_divisions[1] = v.parse().unwrap(),
            "ms" => s.structure_substeps = if v == "0" { None } else { Some(v.parse().unwrap()) },
            "op" => s.operator = match v { "trt" => lbm::Operator::Trt, "rr" => lbm::Operator::RecursiveRegularized, _ => lbm::Operator::Bgk },
            "damp" => s.structure_damping_per_s = v.parse().unwrap(),
            "ramp" => s.ramp_time_s = v.parse().unwrap(),
            "nosteady" => s.steady = None,
            "sponge" => s.sponge = if v == "0" { None } else { Some(Sponge { start_x_m: 2.0, max_rate_per_s: v.parse().unwrap() }) },
            "spx" => s.sponge.as_mut().unwrap().start_x_m = v.parse().unwrap(),
            _ => panic!("unknown {k}"),
        }
    }
    eprintln!("{s:?}");
    let t0 = std::time::Instant::now();
    let mut every = 0usize;
    let r = run_with(s, |p| {
        every += 1;
        if every % std::env::var("TH_EVERY").ok().and_then(|v| v.parse().ok()).unwrap_or(200usize) == 0 {
            eprintln!("t {:.4} ux {:.4e} uy {:.4e} drag {:.4} lift {:.4} (flag {:.4} {:.4}) it {} wall {:.1}", p.time_s, p.ux_a_m, p.uy_a_m, p.drag_n_m, p.lift_n_m, p.flag_drag_n_m, p.flag_lift_n_m, p.iterations, t0.elapsed().as_secs_f64());
        }
    });
    match r {
        Ok(r) => {
            let m = r.mean_over_last(0.5);
            println!("D {} dx {:.4e} dt {:.4e} tau {:.4} dims {:?} markers {} nodes {} fe {} substeps {:.1} steps {} settled {:?}", d, r.dx_m, r.dt_s, r.tau, r.dims, r.markers, r.surface_nodes, r.fe_elements, r.fe_substeps_per_step, r.steps, r.settled_at_s);
            println!("iters mean {:.2} max {} resid {:.2e}; wall {:.1} s fluid {:.1} ib {:.1} fe {:.1} coupling {:.1} ckpt {:.1}", r.mean_iterations, r.max_iterations, r.max_residual, r.wall_s, r.fluid_pass_s, r.ib_s, r.structure_s, r.coupling_s, r.checkpoint_s);
            println!("last 0.5 s: ux {:.4e} uy {:.4e} drag {:.4} lift {:.4} flag drag {:.4} lift {:.4}", m.ux_a_m, m.uy_a_m, m.drag_n_m, m.lift_n_m, m.flag_drag_n_m, m.flag_lift_n_m);
            if case == "fsi3" {
                let from = r.samples.last().unwrap().time_s - 2.0;
                println!("uy {:?}", r.oscillation(from, |s| s.uy_a_m));
                println!("ux {:?}", r.oscillation(from, |s| s.ux_a_m));
                println!("drag {:?}", r.oscillation(from, |s| s.drag_n_m));
                println!("lift {:?}", r.oscillation(from, |s| s.lift_n_m));
            }
            if let Ok(path) = std::env::var("TH_CSV") {
                let mut out = String::from("t,ux,uy,drag,lift,flag_drag,flag_lift,it\n");
                for s in &r.samples { out += &format!("{},{},{},{},{},{},{},{}\n", s.time_s, s.ux_a_m, s.uy_a_m, s.drag_n_m, s.lift_n_m, s.flag_drag_n_m, s.flag_lift_n_m, s.iterations); }
                std::fs::write(path, out).unwrap();
            }
        }
        Err(e) => println!("error: {e}"),
    }
}
