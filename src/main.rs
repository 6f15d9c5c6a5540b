//! The `sweep` binary: the command line over the library's public API.

// `!(x > 0.0)` is how this code rejects NaN along with the out-of-range values: keep it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
