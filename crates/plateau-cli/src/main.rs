//! `plateau`: the command-line interface of the plateau library.

use std::io::Write;
use std::process::ExitCode;

mod args;
mod cmd;

/// mimalloc, with large OS pages allowed ([`main`]). On the benchmark machine a page touched for
/// the first time costs some 4 µs, eight times the stores into it, and a Newton solve allocates
/// and frees tens of megabytes of patterns, index arrays and buffers: with glibc's allocator the
/// 10k-vertex catenoid took 13.8k page faults, with mimalloc about 400, and its solve
/// 118.4 → 106.9 ms (medians of 40 alternating runs), the same at 50k and 200k
/// (`benches/results/2026-12-24-allocator.md`).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    // With mimalloc's defaults the 200k-vertex solve was 7–15% slower than with glibc in three
    // alternating comparisons; with large OS pages allowed, as fast.
    // SAFETY: sets one of mimalloc's options to a valid value.
    unsafe { libmimalloc_sys::mi_option_set(libmimalloc_sys::mi_option_large_os_pages, 1) };
    match run() {
        Ok(code) => code,
        Err(err) => {
            if is_broken_pipe(&err) {
                return ExitCode::SUCCESS;
            }
            let _ = writeln!(std::io::stderr().lock(), "error: {}", one_line(&err));
            ExitCode::from(2)
        }
    }
}

fn run() -> anyhow::Result<ExitCode> {
    let cli = args::parse();
    cmd::dispatch(cli)
}

fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// The error and its causes on one line, leaving out a cause whose text a message before it
/// already includes (library errors often print their source themselves).
fn one_line(err: &anyhow::Error) -> String {
    let mut line = err.to_string();
    for cause in err.chain().skip(1) {
        let text = cause.to_string();
        if !line.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
    }
    line
}
