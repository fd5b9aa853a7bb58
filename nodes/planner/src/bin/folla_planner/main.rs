fn main() {
    eprintln!("folla_planner: not built yet");
    std::process::exit(1);
}
