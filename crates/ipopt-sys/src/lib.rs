//! Raw bindings to the C interface of Ipopt (`IpStdCInterface.h`), generated
//! by bindgen from the system headers found through pkg-config.
//!
//! This crate only declares the C functions and types; it has no safe
//! wrapper. The safe layer is `mott_program::solvers::ipopt`.
//!
//! Facts about the Debian 12 build (Ipopt 3.11.9) that a wrapper must know:
//! it links MUMPS only (asking for an HSL solver such as `ma97` makes the
//! library exit the process); two solves at once in one process crash
//! inside MUMPS, so solves must be serialized; it reads `./ipopt.opt` unless
//! the option `option_file_name` is set to an empty string; and `jac_g` and
//! `h` are first called with null `values` to ask for the sparsity structure.

#![allow(non_upper_case_globals, non_camel_case_types, non_snake_case)]
#![allow(missing_docs, clippy::all)]

include!(concat!(env!("OUT_DIR"), "/bindings.rs"));

#[cfg(test)]
mod tests {
    use super::*;

    /// The bindings link: create and free a one-variable problem.
    #[test]
    fn create_and_free_problem() {
        unsafe extern "C" fn f(
            _: Index,
            _: *mut Number,
            _: Bool,
            _: *mut Number,
            _: UserDataPtr,
        ) -> Bool {
            1
        }
        unsafe extern "C" fn gf(
            _: Index,
            _: *mut Number,
            _: Bool,
            _: *mut Number,
            _: UserDataPtr,
        ) -> Bool {
            1
        }
        unsafe extern "C" fn g(
            _: Index,
            _: *mut Number,
            _: Bool,
            _: Index,
            _: *mut Number,
            _: UserDataPtr,
        ) -> Bool {
            1
        }
        unsafe extern "C" fn jac(
            _: Index,
            _: *mut Number,
            _: Bool,
            _: Index,
            _: Index,
            _: *mut Index,
            _: *mut Index,
            _: *mut Number,
            _: UserDataPtr,
        ) -> Bool {
            1
        }
        let mut xl = [0.0];
        let mut xu = [1.0];
        // SAFETY: the bound arrays live across the call (Ipopt copies them),
        // there are no constraints, and the callbacks are never invoked
        // because the problem is freed without being solved.
        unsafe {
            let p = CreateIpoptProblem(
                1,
                xl.as_mut_ptr(),
                xu.as_mut_ptr(),
                0,
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                0,
                0,
                0,
                Some(f),
                Some(g),
                Some(gf),
                Some(jac),
                None,
            );
            assert!(!p.is_null());
            FreeIpoptProblem(p);
        }
    }
}
