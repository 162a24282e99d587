//! OpenBLAS's thread count, set by the program instead of the environment.
//!
//! Clarabel's PSD cones call BLAS/LAPACK (system OpenBLAS). On two or more cores OpenBLAS
//! threads the dense kernels of this problem, which changes the order of floating-point
//! sums; with [`crate::SolveMethod::Direct`] that moved gamma by 6.5 % (crate README
//! "Solver"), and with any method it moves the last digits of the gain table. OpenBLAS
//! reads `OPENBLAS_NUM_THREADS` once, when the library loads, so a program that must not
//! depend on a variable its user may forget sets the count through OpenBLAS's own API:
//! [`crate::synthesize`] calls `openblas_set_num_threads` with [`blas_threads`] (1 unless
//! [`set_blas_threads`] said otherwise) before every solve.

use core::ffi::{CStr, c_char, c_int};

/// The OpenBLAS kernel set every synthesis runs with (`OPENBLAS_CORETYPE`): the SSE3 kernels
/// every x86-64 CPU runs. OpenBLAS chooses its kernels by CPU when it loads, and the table's
/// last digits (with the direct solve, gamma itself: 0.0872 with the Zen kernels, 0.0869 with
/// these) depend on them, so a table made on one machine is reproduced on another only with
/// the same kernels. OpenBLAS reads the variable once, at load, and has no call to change
/// the kernels later: `.cargo/config.toml` sets it for every process cargo starts, and the
/// `lmi_offline` binary re-executes itself with it ([`blas_coretype_pinned`]). Not available
/// on other architectures, where OpenBLAS ignores it and the digits are the CPU's.
pub const BLAS_CORETYPE: &str = "Prescott";

/// Whether this process runs with [`BLAS_CORETYPE`] (read at OpenBLAS's load, so only the
/// environment the process started with counts).
pub fn blas_coretype_pinned() -> bool {
    std::env::var("OPENBLAS_CORETYPE").is_ok_and(|v| v == BLAS_CORETYPE)
}

/// The name of the kernel set OpenBLAS picked when it loaded into this process
/// (`openblas_get_corename`, for example `Zen`, `Haswell`, `SkylakeX`).
#[allow(unsafe_code)]
pub fn blas_core_name() -> String {
    // SAFETY: `openblas_get_corename` (OpenBLAS's cblas.h) takes no argument and returns a
    // pointer to a static NUL-terminated string owned by the library, valid for the life of
    // the process; it is only read here, and null is handled.
    let name = unsafe { openblas_get_corename() };
    if name.is_null() {
        return String::new();
    }
    // SAFETY: non-null, NUL-terminated, static (above)
    unsafe { CStr::from_ptr(name) }
        .to_string_lossy()
        .trim()
        .to_string()
}

/// Whether OpenBLAS runs the kernels the checked-in table was made with ([`BLAS_CORETYPE`],
/// which every process cargo starts and the `lmi_offline` binary run with): only then does a
/// regeneration reproduce it byte for byte. OpenBLAS reports them wherever
/// `OPENBLAS_CORETYPE` is honoured (every x86-64 CPU); the tests that compare a regeneration
/// with the table say why they do not elsewhere (crate README, "Solver").
pub fn table_kernels_here() -> bool {
    blas_core_name().eq_ignore_ascii_case(BLAS_CORETYPE)
}

/// Why a regeneration here cannot be compared with the checked-in table, if it cannot: the
/// kernels OpenBLAS runs are not [`BLAS_CORETYPE`].
pub fn table_kernels_mismatch() -> Option<String> {
    (!table_kernels_here()).then(|| {
        format!(
            "OpenBLAS runs its {} kernels here; the checked-in table was made with {} \
             (lmi_offline::BLAS_CORETYPE), and the direct solve's answer depends on the \
             kernels (crate README, \"Solver\")",
            blas_core_name(),
            BLAS_CORETYPE
        )
    })
}
use std::sync::atomic::{AtomicUsize, Ordering};

/// The thread count [`crate::synthesize`] gives OpenBLAS.
static THREADS: AtomicUsize = AtomicUsize::new(1);

/// Set the OpenBLAS thread count for the following syntheses (at least 1). The default, 1,
/// makes the gain table reproducible bit for bit; more threads are for checking that the
/// answer does not depend on them (`lmi_offline --blas-threads N`).
pub fn set_blas_threads(threads: usize) {
    THREADS.store(threads.max(1), Ordering::Relaxed);
}

/// The thread count [`crate::synthesize`] gives OpenBLAS.
pub fn blas_threads() -> usize {
    THREADS.load(Ordering::Relaxed)
}

/// Give OpenBLAS [`blas_threads`] threads (a process-wide setting). `unsafe_code` is denied
/// in the workspace; it is allowed for this one foreign call.
#[allow(unsafe_code)]
pub(crate) fn apply_threads() {
    let threads = c_int::try_from(blas_threads()).unwrap_or(c_int::MAX);
    // SAFETY: `openblas_set_num_threads` (OpenBLAS's cblas.h, in the libopenblas the build
    // script links) takes one integer by value and touches no memory of ours. OpenBLAS
    // clamps the count to what it was built for, takes its own lock to start threads, and
    // a call while another thread is inside BLAS only affects the calls that start later.
    unsafe { openblas_set_num_threads(threads) }
}

#[allow(unsafe_code)]
unsafe extern "C" {
    /// `void openblas_set_num_threads(int num_threads)`.
    fn openblas_set_num_threads(num_threads: c_int);
    /// `char* openblas_get_corename(void)`.
    fn openblas_get_corename() -> *const c_char;
}
