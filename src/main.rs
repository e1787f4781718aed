fn main() {
    std::process::exit(shadercheck::cli::run_with_stack());
}
