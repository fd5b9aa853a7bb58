fn main() {
    eprintln!("folla_perception: not built yet");
    std::process::exit(1);
}
