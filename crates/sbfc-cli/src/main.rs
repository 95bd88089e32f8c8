mod plot;

fn main() {
    println!("sbfc {}", env!("CARGO_PKG_VERSION"));
}
