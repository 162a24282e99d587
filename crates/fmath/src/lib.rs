//! # `exp` and `sqrt` for the real-time path
//!
//! `#![no_std]`, no `alloc`, plain IEEE `f64` operations without fused multiply-add, so
//! results are bit-identical on the host and on a microcontroller.
//!
//! * [`exp()`]: a table-driven `exp` without division, at most 0.511 ulp (module [`mod@exp`]);
//!   the bristle step of `lugre` calls it three times per friction evaluation.
//! * [`Lanes`]: `2 K` numbers as `K` two-lane vectors in lockstep (`+ - * / sqrt exp`,
//!   comparisons, selections), each lane bit-identical to the scalar operation, so that
//!   several independent dependency chains interleave in the instruction stream.
//! * [`sqrt()`]: the correctly rounded square root, bit-identical to IEEE 754 `sqrt` (and to
//!   `libm::sqrt`) everywhere. On x86-64 and aarch64 that is `libm::sqrt`, one instruction;
//!   on 32-bit Arm, where `libm::sqrt` is a software routine even when the FPU has a
//!   hardware square root, it is [`sqrt_fpu`]: Newton iterations and an exact rounding test
//!   in floating point, which the FPU executes (a fraction of the software routine's
//!   instructions on a Cortex-M7 with a double-precision FPU).
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod exp;
mod lanes;
mod sqrt;

pub use exp::exp;
pub use lanes::Lanes;
pub use sqrt::{sqrt, sqrt_fpu};
pub use wide::f64x2;
