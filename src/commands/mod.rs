//! One module per subcommand.

pub mod curves;
pub mod open_loop;
