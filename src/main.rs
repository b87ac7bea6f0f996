fn main() {
    println!("regpipe {}", env!("CARGO_PKG_VERSION"));
}
