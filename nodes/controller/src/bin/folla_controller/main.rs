fn main() {
    eprintln!("folla_controller: not built yet");
    std::process::exit(1);
}
