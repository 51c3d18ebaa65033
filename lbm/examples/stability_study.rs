//! Stability study: the highest Reynolds number each operator survives on a
//! 64^3 Taylor-Green vortex (u0 = 0.05, 10 turnover times, f64), with and
//! without WALE. Survival: no NaN or runaway (fault check every 50 steps)
//! and finite energy at every sample. Prints a Markdown table.
//!
//! `cargo run --release -p lbm --example stability_study [n] [turnovers]`

use lbm::Operator;
use lbm::problems::taylor_green::vortex_3d;
use lbm::wale::DEFAULT_CW;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|v| v.parse().ok()).unwrap_or(64);
    let turnovers: f64 = args.get(2).and_then(|v| v.parse().ok()).unwrap_or(10.0);
    let ladder = [1e2, 3e2, 1e3, 3e3, 1e4, 3e4, 1e5, 3e5, 1e6];
    println!(
        "| operator | WALE | Re survived (of {ladder:?}) | first failure | energy monotone at highest |"
    );
    println!("|---|---|---|---|---|");
    for op in Operator::ALL {
        for wale in [None, Some(DEFAULT_CW)] {
            let mut best = None;
            let mut failure = String::from("none");
            let mut monotone = false;
            for &re in &ladder {
                let r = match vortex_3d::<f64>(n, re, 0.05, op, wale, turnovers, 20) {
                    Ok(r) => r,
                    Err(e) => {
                        failure = format!("Re {re:.0e}: refused ({e})");
                        break;
                    }
                };
                if r.survived {
                    best = Some(re);
                    monotone = r.monotone;
                } else {
                    failure = format!("Re {re:.0e}: {}", r.failure.unwrap_or_default());
                    break;
                }
            }
            println!(
                "| {} | {} | {} | {} | {} |",
                op.name(),
                if wale.is_some() { "Cw 0.325" } else { "off" },
                best.map(|r| format!("{r:.0e}"))
                    .unwrap_or_else(|| "none".into()),
                failure,
                monotone
            );
        }
    }
}
