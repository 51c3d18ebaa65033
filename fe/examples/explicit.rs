fn main() {
    let t = std::time::Instant::now();
    let r = fe::verification::explicit_vs_implicit(0.4, 0.2).unwrap();
    println!("{r:?} {:?}", t.elapsed());
}
