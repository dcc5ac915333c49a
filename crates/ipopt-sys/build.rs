//! Finds the system Ipopt through pkg-config and generates bindings to its C
//! interface (`IpStdCInterface.h`) with bindgen.
//!
//! Every failure stops the build with one message that names the Debian
//! packages to install, instead of a linker or libclang backtrace.

use std::env;
use std::path::PathBuf;

const HELP: &str = "install the Debian packages `coinor-libipopt-dev pkg-config libclang-dev` \
     (for example with `make deps` from the top of the mott workspace, \
     or `sudo apt-get install coinor-libipopt-dev pkg-config libclang-dev`)";

fn fail(what: &str) -> ! {
    eprintln!("\nerror: ipopt-sys: {what}\n  To fix it, {HELP}.\n");
    panic!("ipopt-sys: {what}; {HELP}");
}

fn main() {
    println!("cargo:rerun-if-changed=wrapper.h");
    println!("cargo:rerun-if-env-changed=PKG_CONFIG_PATH");

    // Debian's `ipopt.pc` lists Ipopt's own dependencies (`-llapack -lblas
    // -ldmumps_seq ...`) in `Libs`, but only the runtime `.so.N` files of
    // LAPACK and BLAS are installed. `libipopt.so` records them itself, so
    // linking `-lipopt` alone is both sufficient and what works.
    let lib = match pkg_config::Config::new()
        .atleast_version("3.11")
        .cargo_metadata(false)
        .probe("ipopt")
    {
        Ok(lib) => lib,
        Err(e) => fail(&format!(
            "pkg-config could not find Ipopt (`ipopt.pc`): {e}"
        )),
    };
    for dir in &lib.link_paths {
        println!("cargo:rustc-link-search=native={}", dir.display());
    }
    println!("cargo:rustc-link-lib=dylib=ipopt");

    let mut builder = bindgen::Builder::default()
        .header("wrapper.h")
        .allowlist_function("CreateIpoptProblem")
        .allowlist_function("FreeIpoptProblem")
        .allowlist_function("AddIpopt(Str|Num|Int)Option")
        .allowlist_function("OpenIpoptOutputFile")
        .allowlist_function("SetIpoptProblemScaling")
        .allowlist_function("SetIntermediateCallback")
        .allowlist_function("IpoptSolve")
        .allowlist_type("ApplicationReturnStatus")
        .allowlist_type("AlgorithmMode")
        .newtype_enum("ApplicationReturnStatus")
        .newtype_enum("AlgorithmMode")
        .layout_tests(false)
        .parse_callbacks(Box::new(bindgen::CargoCallbacks::new()));
    for dir in &lib.include_paths {
        builder = builder.clang_arg(format!("-I{}", dir.display()));
    }
    for (name, value) in &lib.defines {
        builder = builder.clang_arg(match value {
            Some(v) => format!("-D{name}={v}"),
            None => format!("-D{name}"),
        });
    }

    // bindgen panics (instead of returning an error) when libclang is
    // missing; turn that into the same one-line advice.
    let generated =
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || builder.generate()));
    let bindings = match generated {
        Ok(Ok(b)) => b,
        Ok(Err(e)) => fail(&format!("bindgen could not parse IpStdCInterface.h: {e}")),
        Err(_) => fail("bindgen could not load libclang"),
    };
    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    if let Err(e) = bindings.write_to_file(out.join("bindings.rs")) {
        fail(&format!("could not write the bindings: {e}"));
    }
}
