//! The example's report: the scorecard with the sliding-mode law next to the built-ins, the
//! ranking, and the campaign summary with it as a column.

use std::io::Write;

use rig_loop::{Contender, LawFactory};

/// Scorecard of the five built-in scenarios and a campaign of `draws` draws (default spec,
/// seed 1), printed to `out`.
pub fn print(out: &mut impl Write, draws: u64) -> Result<(), Box<dyn std::error::Error>> {
    let sliding = Contender::Law(LawFactory::new(
        "sliding-mode",
        crate::law::SlidingMode::default,
    ));
    let mut contenders = Contender::builtins();
    contenders.push(sliding.clone());
    let card = studies::compare::run(&studies::compare::builtin_scenarios(), &contenders)?;
    writeln!(out, "## Scorecard: the five built-in scenarios\n")?;
    absrig::commands::compare::print_text(out, &card)?;
    writeln!(out, "\n| scenario | rank of the ABS laws by slip RMSE |")?;
    writeln!(out, "|---|---|")?;
    for s in &card.scenarios {
        let mut ranked: Vec<_> = s.ranking.iter().filter(|r| r.rank.is_some()).collect();
        ranked.sort_by_key(|r| r.rank);
        let order: Vec<String> = ranked
            .iter()
            .map(|r| format!("{} {}", r.rank.unwrap_or(0), r.controller))
            .collect();
        let text = if order.is_empty() {
            "not ranked (the target slip is out of the brake's reach)".to_string()
        } else {
            order.join(", ")
        };
        writeln!(out, "| {} | {text} |", s.scenario)?;
    }
    let spec = campaign::Spec::default_spec()?;
    let indices: Vec<u64> = (0..draws).collect();
    let jobs = std::thread::available_parallelism().map_or(1, usize::from);
    let rows = campaign::run_indices_with(&spec, 1, &indices, jobs, &[sliding], &|_| {})?;
    let report = studies::campaign::report(&spec, 1, rows);
    writeln!(
        out,
        "\n## Campaign: {draws} draws of the default spec, seed 1\n"
    )?;
    absrig::commands::campaign::print_text(out, &report)?;
    Ok(())
}
