//! `vnm`: bake, inspect and render heterogeneous translucent objects with a Voxel Number Map.
//! Everything lives in the library; see [`vnm::cli`].

fn main() -> std::process::ExitCode {
    vnm::cli::main()
}
