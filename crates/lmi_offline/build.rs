//! Clarabel's SDP support calls BLAS/LAPACK through the `blas-src`/`lapack-src` shims; link the
//! system OpenBLAS (Debian `libopenblas-dev`, installed by `scripts/test.sh`).
fn main() {
    println!("cargo:rustc-link-lib=openblas");
}
