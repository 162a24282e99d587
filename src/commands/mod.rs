//! One module per subcommand.

pub mod curves;
pub mod estimate;
pub mod open_loop;
