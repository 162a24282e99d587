//! One module per subcommand.

pub mod curves;
