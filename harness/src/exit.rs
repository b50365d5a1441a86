//! Exit statuses of the `meshbench` binary, shared by every command.

use std::process::ExitCode;

/// Everything succeeded.
pub const EXIT_OK: u8 = 0;
/// The command ran, but at least one item failed (each is listed with its error).
pub const EXIT_ITEM_FAILURES: u8 = 1;
/// Invalid invocation: bad flags (clap's own code), unreadable spec, missing files, I/O errors.
pub const EXIT_INVALID: u8 = 2;

/// Exit status from how many items failed.
pub fn exit_for_failures(failed: usize) -> ExitCode {
    ExitCode::from(if failed == 0 { EXIT_OK } else { EXIT_ITEM_FAILURES })
}
