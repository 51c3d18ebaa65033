//! One Turek-Hron run (`coupling::problems::turek_hron`) with its history:
//! the benchmark set-up of a case at a resolution, changed by `key=value`
//! options, printed every `every` steps and summarised at the end against
//! the reference (FSI1 and CFD1: the values at the end, averaged over the
//! steady window; FSI2 and FSI3: mean, amplitude and frequency over the
//! last 2 s).
//!
//! ```text
//! cargo run --release -p coupling --example turek_hron -- CASE D END_S [key=value ...]
//! cargo run --release -p coupling --example turek_hron -- history FILE.csv [FROM_S] [fsi2]
//! ```
//!
//! The second form summarizes a history written by `csv=` (FSI3's mean,
//! amplitude and frequency, or FSI2's with `fsi2`, over t >= FROM_S,
//! default the last 2 s).
//!
//! `CASE` is `fsi1`, `cfd1` (FSI1's fluid, rigid flag), `fsi2` or `fsi3`; `D` the
//! cylinder diameter in lattice spacings; `END_S` the end time [s]. Keys:
//! `u` (peak lattice speed), `nz` (depth nodes), `tol` (coupling
//! tolerance), `imc` (internal-mass correction, 0/1), `along`, `through`
//! (FE divisions), `substeps` (FE sub-steps by mass scaling, 0: none),
//! `damping` (flag mass damping [1/s]), `retract` (marker retraction
//! into the flag in lattice spacings), `ramp` (ramp time [s]),
//! `steady` (0: run to the end time), `sponge` (absorbing-layer rate
//! [1/s], 0: none), `every` (print interval in steps), `csv` (a path for
//! the history: t, ux, uy, drag, lift, flag drag, flag lift, iterations).

use coupling::problems::turek_hron::{self, FlagSample, Sponge, TurekHronSetup, reference};
use std::process::ExitCode;

/// What the command line asks for.
struct Request {
    setup: TurekHronSetup,
    every: usize,
    csv: Option<String>,
}

fn parse(args: &[String]) -> Result<Request, String> {
    let usage = "usage: turek_hron CASE(fsi1|cfd1|fsi2|fsi3) D END_S [key=value ...]";
    let [case, d, end, options @ ..] = args else {
        return Err(usage.into());
    };
    let d: usize = d
        .parse()
        .map_err(|_| format!("D = {d:?}: a whole number of lattice spacings"))?;
    let mut setup = match case.as_str() {
        "fsi1" => TurekHronSetup::fsi1(d),
        "cfd1" => TurekHronSetup::cfd1(d),
        "fsi2" => TurekHronSetup::fsi2(d),
        "fsi3" => TurekHronSetup::fsi3(d),
        other => return Err(format!("CASE = {other:?}: one of fsi1, cfd1, fsi2, fsi3")),
    };
    setup.end_time_s = end
        .parse()
        .map_err(|_| format!("END_S = {end:?}: a time in seconds"))?;
    let mut request = Request {
        setup,
        every: 200,
        csv: None,
    };
    let s = &mut request.setup;
    for kv in options {
        let (k, v) = kv
            .split_once('=')
            .ok_or_else(|| format!("{kv:?}: expected key=value"))?;
        let num = |v: &str| -> Result<f64, String> {
            v.parse().map_err(|_| format!("{k} = {v:?}: a number"))
        };
        match k {
            "u" => s.peak_lattice_speed = num(v)?,
            "nz" => s.depth_cells = num(v)? as usize,
            "tol" => s.coupling.tolerance = num(v)?,
            "imc" => s.internal_mass_correction = num(v)? != 0.0,
            "along" => s.flag_divisions[0] = num(v)? as usize,
            "through" => s.flag_divisions[1] = num(v)? as usize,
            "substeps" => s.structure_substeps = Some(num(v)? as usize).filter(|&k| k > 0),
            "damping" => s.structure_damping_per_s = num(v)?,
            "retract" => s.marker_retraction_cells = Some(num(v)?),
            "ramp" => s.ramp_time_s = num(v)?,
            "steady" => {
                if num(v)? == 0.0 {
                    s.steady = None;
                }
            }
            "sponge" => {
                let rate = num(v)?;
                s.sponge = (rate > 0.0).then_some(Sponge {
                    start_x_m: 2.0,
                    max_rate_per_s: rate,
                });
            }
            "every" => request.every = (num(v)? as usize).max(1),
            "csv" => request.csv = Some(v.to_string()),
            _ => return Err(format!("unknown key {k:?}")),
        }
    }
    Ok(request)
}

fn print_sample(p: &FlagSample, wall_s: f64) {
    eprintln!(
        "t {:.4} s  ux(A) {:.4e}  uy(A) {:.4e}  drag {:.4}  lift {:.4}  (flag {:.4}, {:.4})  iterations {}  wall {:.1} s",
        p.time_s,
        p.ux_a_m,
        p.uy_a_m,
        p.drag_n_m,
        p.lift_n_m,
        p.flag_drag_n_m,
        p.flag_lift_n_m,
        p.iterations,
        wall_s
    );
}

/// The periodic cases' quantities, in the order of the history file's
/// columns 2-5.
const QUANTITIES: [(&str, turek_hron::SampleQuantity); 4] = [
    ("ux(A)", |s| s.ux_a_m),
    ("uy(A)", |s| s.uy_a_m),
    ("drag", |s| s.drag_n_m),
    ("lift", |s| s.lift_n_m),
];

/// Mean, amplitude and frequency of each quantity's `(t, y)` series after
/// `from`, against the reference of FSI2 (`fsi2`) or FSI3.
fn print_periodic(series: &[Vec<(f64, f64)>], from: f64, fsi2: bool) {
    let refs = if fsi2 {
        [
            reference::FSI2_UX_A,
            reference::FSI2_UY_A,
            reference::FSI2_DRAG,
            reference::FSI2_LIFT,
        ]
    } else {
        [
            reference::FSI3_UX_A,
            reference::FSI3_UY_A,
            reference::FSI3_DRAG,
            reference::FSI3_LIFT,
        ]
    };
    let pct = |x: f64, y: f64| 100.0 * (x - y) / y;
    for (((name, _), refr), s) in QUANTITIES.iter().zip(refs).zip(series) {
        // a mean smaller than the amplitude is compared with the amplitude
        // (as `systole validate turek-hron-fsi3` checks it)
        let (scale, of) = if refr.mean.abs() < refr.amplitude {
            (refr.amplitude, " of the amplitude")
        } else {
            (refr.mean, "")
        };
        match turek_hron::Oscillation::of(s, from) {
            Some(o) => println!(
                "{name}: mean {:.4e} (ref {:.4e}, {:+.1} %{of}), amplitude {:.4e} \
                 (ref {:.4e}, {:+.1} %), frequency {:.3} Hz (ref {:.1}, {:+.1} %)",
                o.mean,
                refr.mean,
                100.0 * (o.mean - refr.mean) / scale,
                o.amplitude,
                refr.amplitude,
                pct(o.amplitude, refr.amplitude),
                o.frequency_hz,
                refr.frequency_hz,
                pct(o.frequency_hz, refr.frequency_hz)
            ),
            None => println!("{name}: fewer than two full periods after t = {from:.2} s"),
        }
    }
}

/// `history FILE.csv [FROM_S] [fsi2]`: the FSI3 (with `fsi2`: FSI2)
/// summary of a history written by `csv=` (columns t, ux, uy, drag, lift,
/// ...), over t >= FROM_S (default: the last 2 s).
fn summarize_history(args: &[String]) -> Result<(), String> {
    let path = args
        .first()
        .ok_or("usage: turek_hron history FILE.csv [FROM_S] [fsi2]")?;
    let (mut from, mut fsi2) = (None, false);
    for a in &args[1..] {
        if a == "fsi2" {
            fsi2 = true;
        } else {
            let t: f64 = a
                .parse()
                .map_err(|_| format!("FROM_S = {a:?}: a time in seconds, or fsi2"))?;
            from = Some(t);
        }
    }
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let mut series: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 4];
    for (i, line) in text.lines().enumerate().skip(1) {
        let v: Vec<f64> = line
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{path}:{}: {e}", i + 1))?;
        if v.len() < 5 {
            return Err(format!("{path}:{}: fewer than 5 columns", i + 1));
        }
        for (k, s) in series.iter_mut().enumerate() {
            s.push((v[0], v[k + 1]));
        }
    }
    let end = series[0].last().map_or(0.0, |p| p.0);
    let from = from.unwrap_or(end - 2.0);
    println!(
        "{path}: {} samples to t = {end:.3} s, from t = {from:.3} s",
        series[0].len()
    );
    print_periodic(&series, from, fsi2);
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("history") {
        return match summarize_history(&args[1..]) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("{e}");
                ExitCode::from(2)
            }
        };
    }
    let request = match parse(&args) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    eprintln!("{:?}", request.setup);
    let start = std::time::Instant::now();
    let mut step = 0usize;
    let result = turek_hron::run_with(request.setup, |p| {
        step += 1;
        if step.is_multiple_of(request.every) {
            print_sample(p, start.elapsed().as_secs_f64());
        }
    });
    let r = match result {
        Ok(r) => r,
        Err(e) => {
            eprintln!("run failed: {e}");
            return ExitCode::from(1);
        }
    };
    println!(
        "D {} h, dx {:.3e} m, dt {:.3e} s, tau {:.4}, grid {:?}, {} markers, {} FE elements, \
         {:.1} FE sub-steps per step, {} steps, settled at {:?} s",
        r.setup.diameter_cells,
        r.dx_m,
        r.dt_s,
        r.tau,
        r.dims,
        r.markers,
        r.fe_elements,
        r.fe_substeps_per_step,
        r.steps,
        r.settled_at_s
    );
    println!(
        "coupling iterations mean {:.2}, max {}; wall {:.1} s (fluid passes {:.1}, IB {:.1}, \
         FE {:.1}, coupling {:.1}, checkpoints {:.1})",
        r.mean_iterations,
        r.max_iterations,
        r.wall_s,
        r.fluid_pass_s,
        r.ib_s,
        r.structure_s,
        r.coupling_s,
        r.checkpoint_s
    );
    let pct = |x: f64, y: f64| 100.0 * (x - y) / y;
    let fsi2 = r.setup.case == turek_hron::FlagCase::FSI2;
    if fsi2 || r.setup.case == turek_hron::FlagCase::FSI3 {
        let from = r.samples.last().map_or(0.0, |s| s.time_s) - 2.0;
        let columns: Vec<Vec<(f64, f64)>> = QUANTITIES
            .iter()
            .map(|(_, q)| r.samples.iter().map(|s| (s.time_s, q(s))).collect())
            .collect();
        print_periodic(&columns, from, fsi2);
    } else {
        let window = r.setup.steady.map_or(0.5, |s| s.window_s);
        let m = r.mean_over_last(window);
        let (drag, lift) = if r.setup.rigid_flag {
            (reference::CFD1_DRAG_N_M, reference::CFD1_LIFT_N_M)
        } else {
            (reference::FSI1_DRAG_N_M, reference::FSI1_LIFT_N_M)
        };
        println!(
            "mean over the last {window} s: ux(A) {:.4e} m ({:+.1} %), uy(A) {:.4e} m ({:+.1} %), \
             drag {:.4} N/m ({:+.1} %), lift {:.4} N/m ({:+.1} %); the flag's share: drag {:.4}, lift {:.4}",
            m.ux_a_m,
            pct(m.ux_a_m, reference::FSI1_UX_A_M),
            m.uy_a_m,
            pct(m.uy_a_m, reference::FSI1_UY_A_M),
            m.drag_n_m,
            pct(m.drag_n_m, drag),
            m.lift_n_m,
            pct(m.lift_n_m, lift),
            m.flag_drag_n_m,
            m.flag_lift_n_m
        );
    }
    if let Some(path) = request.csv {
        let mut out = String::from(
            "t_s,ux_a_m,uy_a_m,drag_n_m,lift_n_m,flag_drag_n_m,flag_lift_n_m,iterations\n",
        );
        for s in &r.samples {
            out += &format!(
                "{},{},{},{},{},{},{},{}\n",
                s.time_s,
                s.ux_a_m,
                s.uy_a_m,
                s.drag_n_m,
                s.lift_n_m,
                s.flag_drag_n_m,
                s.flag_lift_n_m,
                s.iterations
            );
        }
        if let Err(e) = std::fs::write(&path, out) {
            eprintln!("csv {path}: {e}");
            return ExitCode::from(1);
        }
    }
    ExitCode::SUCCESS
}
