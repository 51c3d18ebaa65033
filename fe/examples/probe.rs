fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let d: Vec<usize> = args[1..4].iter().map(|a| a.parse().unwrap()).collect();
    let k: f64 = args[4].parse().unwrap();
    let al = args.get(5).map(|t| fe::AugmentedLagrangian {
        volume_tolerance: t.parse().unwrap(),
        max_updates: 20,
    });
    let t = std::time::Instant::now();
    match args[0].as_str() {
        "p1" => {
            let (z, st) = fe::verification::land_p1([d[0], d[1], d[2]], k, al).unwrap();
            println!("P1 tip z {:.4} mm  {:?}", z * 1e3, st);
        }
        "p2" | "p3" => {
            let (a, b, st) =
                fe::verification::land_lv(args[0] == "p3", [d[0], d[1], d[2]], k, al).unwrap();
            println!(
                "{} apex endo {:.4} epi {:.4} mm {:?}",
                args[0],
                a * 1e3,
                b * 1e3,
                st
            );
        }
        _ => {
            let r = fe::verification::sphere_inflation([d[0], d[1], d[2]], 1.3, k).unwrap();
            println!("{r:?}");
        }
    }
    println!("{:?}", t.elapsed());
}
