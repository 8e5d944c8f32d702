//! Generates the LR parser from `src/trp.lalrpop` into `OUT_DIR`.

fn main() {
    println!("cargo:rerun-if-changed=src/trp.lalrpop");
    lalrpop::Configuration::new()
        .use_cargo_dir_conventions()
        .process_file("src/trp.lalrpop")
        .expect("lalrpop failed to generate the parser from src/trp.lalrpop");
}
