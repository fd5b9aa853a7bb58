fn main() {
    eprintln!("folla_sim: not built yet");
    std::process::exit(1);
}
