//! Lets `cargo test` run the crate's test binary: it embeds libpython, so it needs libpython's
//! folder on its run-time search path. The maturin build (feature `extension-module`) links no
//! libpython and needs nothing.

fn main() {
    if std::env::var_os("CARGO_FEATURE_EXTENSION_MODULE").is_none() {
        pyo3_build_config::add_libpython_rpath_link_args();
    }
}
