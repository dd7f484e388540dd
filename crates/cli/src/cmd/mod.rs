//! One module per subcommand; each has its `Args`, its `EXAMPLES` (the help's last
//! section) and `run`.

pub mod batch;
pub mod check;
pub mod exhaustive;
pub mod generate;
pub mod inspect;
pub mod inspect_hand;
pub mod plan;
