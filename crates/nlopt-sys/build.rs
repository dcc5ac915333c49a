//! Finds the system NLopt through pkg-config and generates bindings to
//! `nlopt.h` with bindgen. Debian's `nlopt.pc` carries no `-I` flag (the
//! header is `/usr/include/nlopt.h`), so the default include path is used.
//!
//! Every failure stops the build with one message that names the Debian
//! packages to install.

use std::env;
use std::path::PathBuf;

const HELP: &str = "install the Debian packages `libnlopt-dev pkg-config libclang-dev` \
     (for example with `make deps` from the top of the mott workspace, \
     or `sudo apt-get install libnlopt-dev pkg-config libclang-dev`)";

fn fail(what: &str) -> ! {
    eprintln!("\nerror: nlopt-sys: {what}\n  To fix it, {HELP}.\n");
    panic!("nlopt-sys: {what}; {HELP}");
}

fn main() {
    println!("cargo:rerun-if-changed=wrapper.h");
    println!("cargo:rerun-if-env-changed=PKG_CONFIG_PATH");

    let lib = match pkg_config::Config::new()
        .atleast_version("2.4")
        .probe("nlopt")
    {
        Ok(lib) => lib,
        Err(e) => fail(&format!(
            "pkg-config could not find NLopt (`nlopt.pc`): {e}"
        )),
    };

    let mut builder = bindgen::Builder::default()
        .header("wrapper.h")
        .allowlist_function("nlopt_.*")
        .allowlist_type("nlopt_.*")
        .newtype_enum("nlopt_result")
        .newtype_enum("nlopt_algorithm")
        .layout_tests(false)
        .parse_callbacks(Box::new(bindgen::CargoCallbacks::new()));
    for dir in &lib.include_paths {
        builder = builder.clang_arg(format!("-I{}", dir.display()));
    }

    let generated =
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || builder.generate()));
    let bindings = match generated {
        Ok(Ok(b)) => b,
        Ok(Err(e)) => fail(&format!("bindgen could not parse nlopt.h: {e}")),
        Err(_) => fail("bindgen could not load libclang"),
    };
    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    if let Err(e) = bindings.write_to_file(out.join("bindings.rs")) {
        fail(&format!("could not write the bindings: {e}"));
    }
}
