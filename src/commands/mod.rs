//! One module per subcommand.

pub mod compare;
pub mod curves;
pub mod estimate;
pub mod open_loop;
pub mod run;
