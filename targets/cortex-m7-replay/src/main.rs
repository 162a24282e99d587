//! Replay of a host closed-loop run through `abs_rt::controller::Controller` on a Cortex-M7
//! (QEMU `mps2-an500`; `scripts/target_replay.sh`).
//!
//! The record `data/wet-to-frozen-gs.bin` (written and checked on the host by
//! `tests/target_replay.rs`; format there) holds, for every tick of `gs` on `wet-to-frozen`,
//! the controller's inputs, the host's `duty`, `mu_hat` and `alpha_hat`, and the host's
//! `Outputs::bits_digest` of every output field. This program steps its own `Controller`
//! (default parameters) over the inputs, compares the three values and the digest bit for
//! bit, and reports over semihosting: ticks, mismatching ticks, largest deviations, the
//! instruction count per step (SysTick under `-icount shift=0`, calibrated against a loop of
//! known length) and the peak stack of the step. Exit code 0 only if nothing differs and, in
//! a build for the double-precision FPU, the core reports one.
#![no_std]
#![no_main]

use abs_rt::controller::{Controller, ControllerParams, Inputs};
use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{ExceptionFrame, entry, exception};
use cortex_m_semihosting::{debug, hprintln};

static DATA: &[u8] = include_bytes!("../data/wet-to-frozen-gs.bin");
const MAGIC: &[u8; 8] = b"ABSRPL02";
const HEADER_BYTES: usize = 16;
const RECORD_BYTES: usize = 52;
/// Stack paint pattern for the high-water mark.
const PAINT: u32 = 0x5a5a_a5a5;
/// Room left under `main`'s frame when painting (the painting loop's own frame).
const PAINT_MARGIN: usize = 1024;

unsafe extern "C" {
    /// First free RAM word after .bss/.uninit (cortex-m-rt's link.x).
    static mut __sheap: u32;
    /// Initial stack pointer (top of RAM).
    static _stack_start: u32;
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from(u32_at(b, at)) | (u64::from(u32_at(b, at + 4)) << 32)
}

fn f64_at(b: &[u8], at: usize) -> f64 {
    let mut x = [0u8; 8];
    x.copy_from_slice(&b[at..at + 8]);
    f64::from_le_bytes(x)
}

fn fail() -> ! {
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}

/// SysTick counts (down, 24 bits) elapsed since `start`.
fn since(start: u32) -> u32 {
    start.wrapping_sub(SYST::get_current()) & 0x00ff_ffff
}

/// Guest instructions per SysTick count: a loop of exactly 2 instructions per iteration.
fn calibrate() -> f64 {
    const N: u32 = 1_000_000;
    let t0 = SYST::get_current();
    // SAFETY: a register-only countdown loop.
    unsafe {
        core::arch::asm!("2:", "subs {0}, #1", "bne 2b", inout(reg) N => _, options(nomem, nostack));
    }
    let counts = since(t0);
    if counts == 0 {
        return f64::NAN;
    }
    f64::from(2 * N) / f64::from(counts)
}

/// Instructions any one `Controller::step` of the replay may take with the double-precision
/// FPU (README "The real-time step": at most 30k per step). The recorded run has nominal
/// ticks only: a degraded tick (a skipped update, lost samples) costs more and is not covered.
/// The software-`f64` build is not a real-time target and has no budget.
const DP_STEP_BUDGET_INSTRUCTIONS: f64 = 30_000.0;

#[entry]
fn main() -> ! {
    // rustc exposes no cfg for the double-precision FPU: build.rs passes the flags on
    let built_for_dp = env!("REPLAY_RUSTFLAGS").contains("target-cpu=cortex-m7");
    let fpu = if built_for_dp {
        "-C target-cpu=cortex-m7: FPv5 double-precision FPU, f64 in hardware"
    } else {
        "plain thumbv7em-none-eabihf: FPv4 single-precision FPU, f64 in software"
    };
    // SAFETY: MVFR0 is a read-only identification register of the FPU.
    let mvfr0 = unsafe { core::ptr::read_volatile(0xe000_ef40 as *const u32) };
    hprintln!(
        "cortex-m7-replay: built for {}\ncore MVFR0 = {:#010x} (double precision: {})",
        fpu,
        mvfr0,
        if (mvfr0 >> 8) & 0xf != 0 { "yes" } else { "no" }
    );
    if built_for_dp && (mvfr0 >> 8) & 0xf == 0 {
        hprintln!("FAIL: built for the double-precision FPU, but the core has none");
        fail();
    }

    if DATA.len() < HEADER_BYTES
        || &DATA[..8] != MAGIC
        || u32_at(DATA, 12) as usize != RECORD_BYTES
        || DATA.len() != HEADER_BYTES + u32_at(DATA, 8) as usize * RECORD_BYTES
    {
        hprintln!("bad record file ({} bytes)", DATA.len());
        fail();
    }
    let n = u32_at(DATA, 8) as usize;

    let mut controller = match Controller::new(ControllerParams::DEFAULT) {
        Ok(c) => c,
        Err(e) => {
            hprintln!("Controller::new failed: {:?}", e);
            fail();
        }
    };

    // SAFETY: stealing the core peripherals once, nothing else uses them.
    let mut syst = unsafe { cortex_m::Peripherals::steal() }.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00ff_ffff);
    syst.clear_current();
    syst.enable_counter();
    let insn_per_count = calibrate();

    // Paint the free stack below main's frame, to find the high-water mark of the steps.
    let sp_main = cortex_m::register::msp::read() as usize;
    let bottom = (&raw mut __sheap) as usize;
    let top = sp_main - PAINT_MARGIN;
    let mut p = bottom;
    while p < top {
        // SAFETY: free RAM between the end of .bss and the stack, not in use.
        unsafe { core::ptr::write_volatile(p as *mut u32, PAINT) };
        p += 4;
    }

    let (mut mismatches, mut first_mismatch) = (0usize, None);
    let (mut max_duty, mut max_mu, mut max_alpha) = (0.0f64, 0.0f64, 0.0f64);
    let (mut counts_sum, mut counts_max) = (0u64, 0u32);
    // tick of the largest count, and a histogram of the counts (bins of 1000 instructions
    // with the double-precision FPU, 16000 with software f64)
    let mut max_tick = 0u64;
    let mut bins = [0u32; 64];
    let bin_width = if built_for_dp { 1000.0 } else { 16000.0 };
    for i in 0..n {
        let r = &DATA[HEADER_BYTES + i * RECORD_BYTES..HEADER_BYTES + (i + 1) * RECORD_BYTES];
        let inputs = Inputs {
            tick: u64::from(u32_at(r, 0)),
            upper_counts: i64::from(u32_at(r, 4) as i32),
            lower_counts: i64::from(u32_at(r, 8) as i32),
            brake_request: true,
            true_mu: f64_at(r, 12),
        };
        let (duty, mu_hat, alpha_hat) = (f64_at(r, 20), f64_at(r, 28), f64_at(r, 36));
        let digest = u64_at(r, 44);
        let t0 = SYST::get_current();
        let out = core::hint::black_box(controller.step(core::hint::black_box(&inputs)));
        let dt = since(t0);
        counts_sum += u64::from(dt);
        if dt > counts_max {
            counts_max = dt;
            max_tick = inputs.tick;
        }
        let bin = (f64::from(dt) * insn_per_count / bin_width) as usize;
        bins[bin.min(bins.len() - 1)] += 1;
        let same = out.duty.to_bits() == duty.to_bits()
            && out.mu_hat.to_bits() == mu_hat.to_bits()
            && out.alpha_hat.to_bits() == alpha_hat.to_bits()
            && out.bits_digest() == digest;
        if !same {
            mismatches += 1;
            first_mismatch.get_or_insert(inputs.tick);
        }
        max_duty = max_duty.max((out.duty - duty).abs());
        max_mu = max_mu.max((out.mu_hat - mu_hat).abs());
        max_alpha = max_alpha.max((out.alpha_hat - alpha_hat).abs());
    }

    let mut low = bottom;
    // SAFETY: the painted region above.
    while low < top && unsafe { core::ptr::read_volatile(low as *const u32) } == PAINT {
        low += 4;
    }
    let stack_top = (&raw const _stack_start) as usize;

    hprintln!("ticks replayed:        {}", n);
    hprintln!(
        "mismatching ticks:    {} (first at tick {:?}; all output fields, by digest)",
        mismatches,
        first_mismatch
    );
    hprintln!("max |duty diff|:       {:e}", max_duty);
    hprintln!("max |mu_hat diff|:     {:e}", max_mu);
    hprintln!("max |alpha_hat diff|:  {:e}", max_alpha);
    let mean = counts_sum as f64 * insn_per_count / n as f64;
    hprintln!(
        "instructions/step:    mean {:.0}, max {:.0} (SysTick at {:.2} insn/count; valid under -icount shift=0)",
        mean,
        f64::from(counts_max) * insn_per_count,
        insn_per_count
    );
    hprintln!("largest step:         at tick {}", max_tick);
    for (k, c) in bins.iter().enumerate() {
        if *c > 0 {
            let (lo, hi) = (
                k as f64 * bin_width / 1000.0,
                (k + 1) as f64 * bin_width / 1000.0,
            );
            hprintln!("  {:>4}k-{:>4}k instructions: {} steps", lo, hi, c);
        }
    }
    hprintln!(
        "stack:                Controller {} B; step peak {} B below main's frame; {} B from the top of RAM",
        core::mem::size_of::<Controller>(),
        sp_main - low,
        stack_top - low
    );
    // the real-time budget of issue 14, for the build that is a real-time target
    let largest = f64::from(counts_max) * insn_per_count;
    let over_budget = built_for_dp && largest > DP_STEP_BUDGET_INSTRUCTIONS;
    if over_budget {
        hprintln!(
            "FAIL: the largest step took {:.0} instructions, over the budget of {:.0}",
            largest,
            DP_STEP_BUDGET_INSTRUCTIONS
        );
    }
    // a NaN deviation (NaN on one side) fails too, through the bit comparison
    if mismatches == 0 && n > 0 && !over_budget {
        if built_for_dp {
            hprintln!("PASS: bit-identical to the host, every step within the budget");
        } else {
            hprintln!("PASS: bit-identical to the host");
        }
        debug::exit(debug::EXIT_SUCCESS);
    } else {
        hprintln!("FAIL");
        debug::exit(debug::EXIT_FAILURE);
    }
    #[allow(clippy::empty_loop)]
    loop {}
}

#[exception]
unsafe fn HardFault(ef: &ExceptionFrame) -> ! {
    hprintln!("HardFault: {:?}", ef);
    fail()
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("panic: {}", info);
    fail()
}
