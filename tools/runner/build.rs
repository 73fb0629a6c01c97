//! Compiles the C callbacks (variadic logger, calloc/free) of the importer.

fn main() {
    println!("cargo:rerun-if-changed=csrc/callbacks.c");
    cc::Build::new()
        .file("csrc/callbacks.c")
        .warnings(true)
        .compile("fmu_runner_callbacks");
}
