//! Bring your own controller: a sliding-mode slip law ([`law::SlidingMode`], written
//! against the public plug point `abs_rt::controller::SlipLaw`) scored next to the built-in
//! controllers on the five built-in scenarios (the scorecard of `absrig compare`, ranked
//! where it ranks), then compared with them on the draws of a robustness campaign (the
//! default spec, as `absrig campaign`).
//!
//! ```text
//! cargo run --release --example sliding_mode            # scorecard and 200 draws
//! cargo run --release --example sliding_mode -- 20      # fewer draws
//! ```

mod law;
mod report;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let draws: u64 = match std::env::args().nth(1) {
        Some(n) => n.parse().map_err(|e| format!("draws = {n:?}: {e}"))?,
        None => 200,
    };
    report::print(&mut std::io::stdout().lock(), draws)
}
