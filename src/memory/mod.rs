//! The memory budget: how much memory a command may use, and fallible allocation of
//! sizes that come from input.

mod fallible;
mod limit;

pub use fallible::{try_vec, try_with_capacity};
pub use limit::{
    check_budget, format_bytes, memory_limit, parse_bytes, set_memory_limit, MemoryLimit,
};
