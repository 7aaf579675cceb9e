//! `plateau`: the command-line interface of the plateau library.

use std::io::Write;
use std::process::ExitCode;

mod args;
mod cmd;

// The system allocator. On the benchmark machine (a VM) a 4 KiB page touched for the first time
// costs about 3.3 µs, and a 2 MiB page about 3.6 ms once the guest kernel has reported it free to
// the host (free page reporting: memory left free for 2 s). In that state, the one a single run
// starts in, mimalloc with large OS pages made the 10k-vertex solve 75% slower and the 50k one
// 22% (`benches/results/2026-12-24-allocator-cold.md`).

fn main() -> ExitCode {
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
