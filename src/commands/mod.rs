//! One module per subcommand.

pub mod campaign;
pub mod compare;
pub mod curves;
pub mod estimate;
pub mod log_info;
pub mod open_loop;
pub mod replay;
pub mod run;
