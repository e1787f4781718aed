fn main() {
    std::process::exit(shadercheck::cli::main());
}
