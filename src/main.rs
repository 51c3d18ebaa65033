//! `systole`: the command line. Exit codes: 0 success, 1 run failure
//! (instability, divergence, a solver not yet available, a failed
//! validation check), 2 bad input (case file, arguments).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use systole::case::{Case, CaseErrors};
use systole::{bench, output, run, validate};

#[derive(Parser)]
#[command(
    name = "systole",
    version,
    about = "Soft robotic heart simulator: LBM-LES fluid, FE myocardium, IB FSI"
)]
struct Cli {
    /// Print nothing but errors (and the JSON document with --json).
    #[arg(long, global = true)]
    quiet: bool,
    /// Print one JSON document on stdout with every reported figure.
    #[arg(long, global = true)]
    json: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case (no CASE: the built-in default, seed 1's optimized design, coarse).
    Run {
        case: Option<PathBuf>,
        /// Continue an interrupted FSI run of this case from the restart file in its output
        /// folder (`restart.bin`, written every `output.restart_interval_min`).
        #[arg(long)]
        resume: bool,
        /// Stop an FSI run after this many wall-clock minutes, writing its restart file
        /// (exit code 75); `--resume` continues it. For job time limits.
        #[arg(long, value_name = "MIN")]
        stop_after_min: Option<f64>,
    },
    /// Validate case files and print derived quantities (lattice tau, Mach, stable steps).
    Check {
        #[arg(required = true)]
        cases: Vec<PathBuf>,
    },
    /// Summarize an output file (groups, datasets, shapes, units).
    Info { file: PathBuf },
    /// Run verification problems: measured value, reference, error, tolerance.
    Validate {
        /// Problem names (none: all). `systole validate --list` lists them.
        names: Vec<String>,
        /// Converged resolutions (slow) instead of the CI-sized ones.
        #[arg(long)]
        full: bool,
        /// List the registered problems and exit.
        #[arg(long)]
        list: bool,
    },
    /// Run a benchmark (`systole bench --list` lists them).
    Bench {
        name: Option<String>,
        #[arg(long)]
        list: bool,
    },
}

/// Exit code 2: bad input.
const BAD_INPUT: u8 = 2;
/// Exit code 1: the work itself failed.
const RUN_FAILED: u8 = 1;
/// A run stopped by `--stop-after-min` or a signal with its restart file written
/// (sysexits' EX_TEMPFAIL: try again, with `--resume`).
const RUN_STOPPED: u8 = 75;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            ref case,
            resume,
            stop_after_min,
        } => cmd_run(&cli, case.as_deref(), resume, stop_after_min),
        Command::Check { ref cases } => cmd_check(&cli, cases),
        Command::Info { ref file } => cmd_info(&cli, file),
        Command::Validate {
            ref names,
            full,
            list,
        } => cmd_validate(&cli, names, full, list),
        Command::Bench { ref name, list } => cmd_bench(&cli, name.as_deref(), list),
    }
}

fn load(path: Option<&std::path::Path>) -> Result<Case, CaseErrors> {
    match path {
        Some(p) => Case::load(p),
        None => Ok(Case::default_case()),
    }
}

fn print_json(value: &serde_json::Value) {
    println!(
        "{}",
        serde_json::to_string_pretty(value).unwrap_or_default()
    );
}

fn cmd_run(
    cli: &Cli,
    path: Option<&std::path::Path>,
    resume: bool,
    stop_after_min: Option<f64>,
) -> ExitCode {
    if let Some(m) = stop_after_min
        && !(m.is_finite() && m >= 0.0)
    {
        eprintln!(
            "error: --stop-after-min = {m}: must be a finite number of minutes >= 0 (0 stops \
             after the first step)"
        );
        return ExitCode::from(BAD_INPUT);
    }
    let case = match load(path) {
        Ok(c) => c,
        Err(e) => {
            eprint!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    let refused = systole::report::refusals(&case);
    if !refused.is_empty() {
        for r in &refused {
            eprintln!("error: {}: {r}", case.source);
        }
        return ExitCode::from(BAD_INPUT);
    }
    if !cli.quiet && !cli.json {
        eprintln!(
            "case {} ({}): {}",
            case.file.case.name, case.source, case.file.case.description
        );
    }
    let opts = run::RunOptions {
        quiet: cli.quiet,
        json: cli.json,
        resume,
        stop_after_s: stop_after_min.map(|m| 60.0 * m),
    };
    match run::run_case(&case, &opts) {
        Ok(report) => {
            if cli.json {
                let mut m = serde_json::Map::new();
                m.insert("case".into(), report.case.clone().into());
                m.insert("output_dir".into(), report.output_dir.clone().into());
                for (k, v) in &report.figures {
                    m.insert(k.clone(), serde_json::json!(v));
                }
                print_json(&serde_json::Value::Object(m));
            } else if !cli.quiet {
                for (k, v) in &report.figures {
                    println!("{k:>40} {v:.6e}");
                }
                println!("output: {}", report.output_dir);
            }
            ExitCode::SUCCESS
        }
        Err(run::RunError::Stopped {
            time_s,
            steps,
            restart,
        }) => {
            if cli.json {
                print_json(&serde_json::json!({
                    "case": case.file.case.name,
                    "stopped": true,
                    "time_s": time_s,
                    "steps": steps,
                    "restart": restart,
                }));
            } else if !cli.quiet {
                eprintln!(
                    "stopped at step {steps} (t = {time_s:.5} s) by --stop-after-min or a signal; \
                     restart file {restart}; continue with `systole run {} --resume`",
                    case.source
                );
            }
            ExitCode::from(RUN_STOPPED)
        }
        Err(e) => {
            eprintln!("error: {e}");
            if cli.json {
                print_json(
                    &serde_json::json!({"case": case.file.case.name, "error": e.to_string()}),
                );
            }
            ExitCode::from(RUN_FAILED)
        }
    }
}

fn cmd_check(cli: &Cli, paths: &[PathBuf]) -> ExitCode {
    let mut worst = 0u8;
    let mut docs = Vec::new();
    for p in paths {
        match Case::load(p) {
            Ok(case) => {
                let derived = systole::report::derived_quantities(&case);
                if cli.json {
                    let mut m = serde_json::Map::new();
                    m.insert("case".into(), p.display().to_string().into());
                    m.insert("valid".into(), true.into());
                    for d in &derived {
                        m.insert(d.key.clone(), serde_json::json!(d.value));
                    }
                    docs.push(serde_json::Value::Object(m));
                } else if !cli.quiet {
                    println!(
                        "{}: valid ({} case)",
                        p.display(),
                        case.file.case.physics.as_str()
                    );
                    for d in &derived {
                        println!("  {:<44} {:>14.6e}  {}", d.key, d.value, d.note);
                    }
                }
                for w in systole::report::refusals(&case) {
                    eprintln!("error: {}: {w}", p.display());
                    worst = worst.max(BAD_INPUT);
                }
            }
            Err(e) => {
                eprint!("error: {e}");
                if cli.json {
                    docs.push(serde_json::json!({
                        "case": p.display().to_string(),
                        "valid": false,
                        "errors": e.errors.iter().map(|x| x.to_string()).collect::<Vec<_>>(),
                    }));
                }
                worst = worst.max(BAD_INPUT);
            }
        }
    }
    if cli.json {
        print_json(&serde_json::Value::Array(docs));
    }
    ExitCode::from(worst)
}

fn cmd_info(cli: &Cli, file: &std::path::Path) -> ExitCode {
    match output::summarize(file) {
        Ok(summary) => {
            if cli.json {
                print_json(&serde_json::to_value(&summary).unwrap_or_default());
            } else {
                print!("{summary}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(BAD_INPUT)
        }
    }
}

fn cmd_validate(cli: &Cli, names: &[String], full: bool, list: bool) -> ExitCode {
    let problems = validate::registry();
    if list {
        for p in &problems {
            println!("{:<28} {}", p.name, p.description);
        }
        return ExitCode::SUCCESS;
    }
    for n in names {
        if !problems.iter().any(|p| p.name == n) {
            let known: Vec<&str> = problems.iter().map(|p| p.name).collect();
            eprintln!("error: no verification problem named {n:?}; registered: {known:?}");
            return ExitCode::from(BAD_INPUT);
        }
    }
    let level = if full {
        validate::Level::Full
    } else {
        validate::Level::Quick
    };
    let selected: Vec<_> = problems
        .iter()
        .filter(|p| names.is_empty() || names.iter().any(|n| n == p.name))
        .collect();
    if selected.is_empty() {
        eprintln!("error: no verification problems are registered in this build");
        return ExitCode::from(RUN_FAILED);
    }
    let outcome = validate::run_problems(&selected, level, !cli.quiet && !cli.json);
    if cli.json {
        print_json(&outcome.to_json());
    }
    if outcome.all_passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(RUN_FAILED)
    }
}

fn cmd_bench(cli: &Cli, name: Option<&str>, list: bool) -> ExitCode {
    let benches = bench::registry();
    if list || name.is_none() {
        for b in &benches {
            println!("{:<16} {}", b.name, b.description);
        }
        if benches.is_empty() {
            println!("(no benchmarks registered in this build)");
        }
        return if list {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(BAD_INPUT)
        };
    }
    let name = name.unwrap_or_default();
    let Some(b) = benches.iter().find(|b| b.name == name) else {
        let known: Vec<&str> = benches.iter().map(|b| b.name).collect();
        eprintln!("error: no benchmark named {name:?}; registered: {known:?}");
        return ExitCode::from(BAD_INPUT);
    };
    match (b.run)() {
        Ok(figures) => {
            if cli.json {
                let mut m = serde_json::Map::new();
                m.insert("bench".into(), b.name.into());
                for f in &figures {
                    m.insert(f.name.clone(), serde_json::json!(f.value));
                }
                print_json(&serde_json::Value::Object(m));
            } else if !cli.quiet {
                for f in &figures {
                    println!("{:<48} {:>14.4} {:<8} {}", f.name, f.value, f.unit, f.note);
                }
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: benchmark {name} failed: {e:#}");
            ExitCode::from(RUN_FAILED)
        }
    }
}
