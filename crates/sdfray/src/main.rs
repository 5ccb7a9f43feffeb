//! `sdfray`: the command-line tool. The only crate that writes files and
//! touches the terminal and the network (the scene library only reads a scene
//! file and its imports); everything else is in the libraries.
//!
//! Rejected: `fn main() -> Result` (its error prints in `Debug` form with exit code
//! 1; here every error is one lowercase line and exit code 2).

/// `println!` that fails with an error instead of panicking when stdout cannot be
/// written (a full disk, a closed file): `outln!(...)?`.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout(), $($arg)*).map_err(|e| anyhow::Error::new(e).context("cannot write to stdout"))
    }};
}

/// `eprintln!` for diagnostics: a stderr that cannot be written is ignored (there
/// is nowhere left to say so), never a panic.
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

mod bench;
mod cli;
mod counting;
mod figure_cmd;
mod output;
mod render_cmd;
mod scene_cmd;
mod serve;
mod stamp;
mod warnings;

use clap::Parser;
use std::process::ExitCode;

#[global_allocator]
static ALLOC: counting::Counting = counting::Counting;

/// Let a closed stdout end the process quietly (`sdfray check x.rhai | head -0`), as
/// for any Unix tool, instead of `println!` panicking on the broken pipe. Not for
/// `serve`, whose sockets must survive clients that hang up.
#[cfg(unix)]
fn default_sigpipe() {
    const SIGPIPE: i32 = 13;
    const SIG_DFL: usize = 0;
    // SAFETY: restoring the default action of one signal before any thread starts
    unsafe {
        signal(SIGPIPE, SIG_DFL);
    }
}

#[cfg(unix)]
unsafe extern "C" {
    fn signal(signum: i32, handler: usize) -> usize;
}

/// Whether SIGHUP is ignored, as `nohup` leaves it: then a closed terminal must
/// not stop the process, and no handler is put in its place.
#[cfg(unix)]
fn hangup_ignored() -> bool {
    const SIGHUP: i32 = 1;
    const SIG_IGN: usize = 1;
    // SAFETY: the action is read by setting one and putting the old one back,
    // before any thread starts
    unsafe {
        let was = signal(SIGHUP, SIG_IGN);
        signal(SIGHUP, was);
        was == SIG_IGN
    }
}

/// On ctrl-c, SIGTERM or SIGHUP (a closed terminal, a dropped SSH session; not
/// under `nohup`, which ignores it),
/// remove the temporary files of writes under way and exit (130, 143 or 129, as
/// the shell reports a process stopped so), instead of dying
/// with them left beside the outputs. A thread waits for the signals (tokio's
/// handler only writes to a pipe, which is safe in a signal handler); without
/// it, the default action stays. Not for `serve`, which shuts down gracefully.
#[cfg(unix)]
fn remove_temporaries_on_stop() {
    use tokio::signal::unix::{SignalKind, signal};
    let ignore_hangup = hangup_ignored();
    let (ready, set) = std::sync::mpsc::channel();
    let started = std::thread::Builder::new().name("signals".into()).spawn(move || {
        let Ok(rt) = tokio::runtime::Builder::new_current_thread().enable_all().build() else {
            let _ = ready.send(());
            return;
        };
        let code = rt.block_on(async {
            let interrupt = signal(SignalKind::interrupt());
            let terminate = signal(SignalKind::terminate());
            // (not where `nohup` ignores it: the process goes on after a hangup)
            let hangup = (!ignore_hangup).then(|| signal(SignalKind::hangup()));
            let _ = ready.send(());
            let (Ok(mut interrupt), Ok(mut terminate)) = (interrupt, terminate) else { return None };
            let mut hangup = match hangup {
                Some(Ok(h)) => Some(h),
                Some(Err(_)) => return None,
                None => None,
            };
            let hung_up = async {
                match &mut hangup {
                    Some(h) => h.recv().await,
                    None => std::future::pending().await,
                }
            };
            tokio::select! {
                _ = interrupt.recv() => Some(130),
                _ = terminate.recv() => Some(143),
                _ = hung_up => Some(129),
            }
        });
        if let Some(code) = code {
            let _held = output::remove_pending();
            std::process::exit(code);
        }
    });
    // (the handlers are in place before any output is written)
    if started.is_ok() {
        let _ = set.recv();
    }
}

/// Keep freed memory in glibc's heaps instead of handing it back at once: the
/// render threads allocate and free their scratch (a few hundred KiB) per tile,
/// and pruning builds and drops tapes of up to megabytes per cell. With the
/// defaults each such free calls `madvise` or `munmap`, whose TLB shootdowns and
/// fresh page faults cost a tenth of a shaded render and a quarter of a
/// 10 000-sphere one (measured with `perf`). Setting one threshold turns glibc's
/// adaptive mmap threshold off, so both are set. The price: a long-running
/// `serve` keeps a heavy render's freed scratch (up to the trim threshold per
/// heap) for the next one instead of returning it. Rejected: a replacement
/// allocator (a dependency, and C code to build, for what two settings do).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn keep_freed_memory() {
    unsafe extern "C" {
        fn mallopt(param: i32, value: i32) -> i32;
    }
    const M_TRIM_THRESHOLD: i32 = -1;
    const M_MMAP_THRESHOLD: i32 = -3;
    // SAFETY: glibc tuning calls made before any other thread starts
    unsafe {
        mallopt(M_TRIM_THRESHOLD, 256 << 20);
        // the largest value glibc accepts on 64-bit targets
        mallopt(M_MMAP_THRESHOLD, 32 << 20);
    }
}

/// clap's usage error as one line: its first paragraph (the message and what it
/// names on the lines below, such as the missing arguments), without the usage
/// summary that follows.
fn usage_line(text: &str) -> String {
    let parts: Vec<&str> = text.lines().take_while(|l| !l.trim().is_empty()).map(str::trim).collect();
    let mut line = if parts.is_empty() { "error: invalid arguments".to_string() } else { parts.join(" ") };
    // (clap's tips, such as how to pass `-inf` as a value, are kept)
    for tip in text.lines().map(str::trim).filter(|l| l.starts_with("tip:")) {
        line = format!("{line}; {tip}");
    }
    if line.starts_with("error:") { line } else { format!("error: {line}") }
}

/// For arguments that name no command but that `render` takes (`sdfray
/// --scene sphere`, `sdfray my.rhai`): the command they need.
fn render_hint(args: &[std::ffi::OsString]) -> Option<String> {
    use clap::CommandFactory;
    let first = args.get(1)?.to_str()?;
    // (a flag or a scene file; a bare word is a misspelt command, which clap names)
    let render_like = first.starts_with('-') || first.ends_with(".rhai") || first.contains('/');
    if !render_like || cli::Cli::command().get_subcommands().any(|c| c.get_name() == first) {
        return None;
    }
    let with: Vec<&std::ffi::OsStr> =
        [args[0].as_os_str(), "render".as_ref()].into_iter().chain(args[1..].iter().map(|a| a.as_os_str())).collect();
    cli::Cli::try_parse_from(with).ok()?;
    // (the arguments shown as typed when the shell would take them back so)
    let shown: Vec<&str> = args[1..].iter().map(|a| a.to_str()).collect::<Option<_>>()?;
    let plain = |a: &str| !a.is_empty() && a.chars().all(|c| c.is_ascii_alphanumeric() || "-_./=,:+@%".contains(c));
    Some(if shown.iter().all(|a| plain(a)) {
        format!("did you mean `sdfray render {}`?", shown.join(" "))
    } else {
        "did you mean `sdfray render …`?".into()
    })
}

/// For a point given to `probe` with commas (as the figures' flags take
/// points): how it takes one.
fn probe_hint(args: &[std::ffi::OsString]) -> Option<String> {
    let commas = |a: &std::ffi::OsString| a.to_str().is_some_and(|a| a.contains(',') && !a.ends_with(".rhai"));
    (args.get(1)? == "probe" && args[2..].iter().any(commas))
        .then(|| "give the point as X Y Z, separated by spaces: sdfray probe scene.rhai 0 1.5 0".into())
}

/// The arguments with each negative number that clap would take for a flag
/// made a value: clap's test for a negative number (clap_lex's `is_number`)
/// passes `-1e3` and `-0.5` but not `-1e-3`, `-1e+3` or `-.5`, which it then
/// reports as unknown flags. After a long flag it joins it (`--epsilon=-1e-3`:
/// a message shows the value as typed); elsewhere (probe's point) it is written
/// without an exponent, the digits moved and none changed, so it parses as it
/// would have. Nothing after `--` is touched (a file may be named so).
fn plain_numbers(args: impl Iterator<Item = std::ffi::OsString>) -> Vec<std::ffi::OsString> {
    use clap::CommandFactory;
    let command = cli::Cli::command();
    // (whether the flag `--name` or `-n` of the command named first takes a value)
    let takes_value = |out: &[std::ffi::OsString], flag: &str| {
        let sub = out.get(1).and_then(|s| s.to_str()).and_then(|s| command.find_subcommand(s));
        let named = |a: &&clap::Arg| match flag.strip_prefix("--") {
            Some(long) => a.get_long() == Some(long),
            None => flag
                .strip_prefix('-')
                .is_some_and(|c| c.len() == 1 && a.get_short().map(String::from).as_deref() == Some(c)),
        };
        sub.and_then(|c| c.get_arguments().find(named)).is_some_and(|a| a.get_action().takes_values())
    };
    let mut out: Vec<std::ffi::OsString> = Vec::new();
    let mut escaped = false;
    for a in args {
        escaped |= a == "--";
        let Some(plain) = a.to_str().and_then(|w| w.strip_prefix('-')).filter(|_| !escaped).and_then(plain_decimal)
        else {
            out.push(a);
            continue;
        };
        let flag = out
            .last()
            .and_then(|f| f.to_str())
            .filter(|f| f.starts_with('-') && f != &"--" && !f.contains('=') && takes_value(&out, f))
            .map(str::to_string);
        match flag {
            // (`--epsilon=-1e-3`, `-o-1e-3`: clap's own ways to give a value)
            Some(f) => {
                let joined = if f.starts_with("--") {
                    format!("{f}={}", a.to_string_lossy())
                } else {
                    format!("{f}{}", a.to_string_lossy())
                };
                *out.last_mut().expect("a flag before") = joined.into();
            }
            None => out.push(format!("-{plain}").into()),
        }
    }
    out
}

/// `word`, a decimal number with a signed exponent or a leading dot (`1e-3`,
/// `2.5E+2`, `.5`), as digits and a point alone (`0.001`, `250`, `0.5`); `None`
/// for any other word, and for an exponent past ±400 (an f32 or f64 reads it as
/// 0 or ∞ either way: left as typed).
fn plain_decimal(word: &str) -> Option<String> {
    let (mantissa, exp) = match word.find(['e', 'E']) {
        Some(i) => (&word[..i], Some(&word[i + 1..])),
        None => (word, None),
    };
    let signed = exp.is_some_and(|e| e.starts_with(['+', '-']));
    if !(signed || mantissa.starts_with('.')) {
        return None;
    }
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let digits_only = |d: &str| d.bytes().all(|b| b.is_ascii_digit());
    if int.len() + frac.len() == 0 || !digits_only(int) || !digits_only(frac) {
        return None;
    }
    let shift: i32 = match exp {
        Some(e) => {
            let body = e.strip_prefix(['+', '-']).unwrap_or(e);
            if body.is_empty() || body.len() > 3 || !digits_only(body) {
                return None;
            }
            let v: i32 = body.parse().ok()?;
            if v > 400 {
                return None;
            }
            if e.starts_with('-') { -v } else { v }
        }
        None => 0,
    };
    // move the point `shift` places through the digits, padding with zeros
    let digits = format!("{int}{frac}");
    let point = int.len() as i32 + shift;
    let plain = if point <= 0 {
        format!("0.{}{digits}", "0".repeat(point.unsigned_abs() as usize))
    } else if point as usize >= digits.len() {
        format!("{digits}{}", "0".repeat(point as usize - digits.len()))
    } else {
        format!("{}.{}", &digits[..point as usize], &digits[point as usize..])
    };
    Some(plain)
}

/// For a point given to `probe` with a coordinate of −inf or −NaN, which clap
/// takes for a flag: what probe says of a point that is not finite.
fn probe_infinite(args: &[std::ffi::OsString]) -> Option<String> {
    let words: Vec<&str> = args.get(2..)?.iter().map(|a| a.to_str()).collect::<Option<_>>()?;
    let not_finite = |w: &str| matches!(w.to_ascii_lowercase().as_str(), "-inf" | "-infinity" | "-nan");
    (args.get(1)? == "probe" && words.iter().any(|w| not_finite(w))).then(|| {
        let point: Vec<&str> = words.iter().copied().filter(|w| w.parse::<f32>().is_ok() || not_finite(w)).collect();
        let most = scene_cmd::FARTHEST;
        format!("the point must be finite and within ±{most:e} on every axis, got {}", point.join(" "))
    })
}

/// An error and its causes on one line (`cannot write a.png: permission denied`).
pub(crate) fn with_causes(e: &anyhow::Error) -> String {
    let mut msg = e.to_string();
    for cause in e.chain().skip(1) {
        msg.push_str(&format!(": {}", sdfray_scene::tidy(&cause.to_string())));
    }
    msg
}

fn main() -> ExitCode {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    keep_freed_memory();
    // (before parsing: `--help` may be piped too; the top level takes no flags
    // but help and version, so the first argument is the command)
    #[cfg(unix)]
    if std::env::args_os().nth(1).is_none_or(|a| a != "serve") {
        default_sigpipe();
        remove_temporaries_on_stop();
    }
    let args = plain_numbers(std::env::args_os());
    let cli = match cli::Cli::try_parse_from(&args) {
        Ok(c) => c,
        // --help and --version print as clap formats them
        Err(e) if matches!(e.kind(), clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion) => {
            // (a help that cannot be printed is a failure, as any other output)
            return if e.print().is_ok() { ExitCode::SUCCESS } else { ExitCode::from(2) };
        }
        // usage errors: one line, like every other error (and what `render`,
        // the command that runs with none named, would take: said so)
        Err(e) => {
            // (a point of −inf reads as a flag to clap: it is told as probe tells an
            // inf, the point as typed)
            let typed: Vec<std::ffi::OsString> = std::env::args_os().collect();
            if let Some(line) = probe_infinite(&typed) {
                errln!("error: {line}");
                return ExitCode::from(2);
            }
            let line = usage_line(&e.to_string());
            let line = match render_hint(&args) {
                // (clap's tip, a command spelt like a file name, gives way)
                Some(hint) => format!("{} ({hint})", line.split("; tip:").next().unwrap_or(&line)),
                None => format!("{line} ({})", probe_hint(&args).unwrap_or_else(|| "see --help".into())),
            };
            errln!("{line}");
            return ExitCode::from(2);
        }
    };
    // no subcommand: render the showcase with every default
    let command =
        cli.command.unwrap_or_else(|| cli::Cli::parse_from(["sdfray", "render"]).command.expect("render parses"));
    // (on a thread with room for the deepest field a scene may build: every pass
    // over a field recurses once per level, which a debug build's frames make
    // several times deeper than the main thread's 8 MiB allow)
    let worker = std::thread::Builder::new().name("sdfray".into()).stack_size(STACK).spawn(move || run(command));
    let result = match worker.map(|w| w.join()) {
        Ok(Ok(r)) => r,
        Ok(Err(panic)) => std::panic::resume_unwind(panic),
        Err(e) => Err(anyhow::Error::new(e).context("cannot start the command's thread")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // one line: the error and its causes, lowercase, no backtrace
            errln!("error: {}", with_causes(&e));
            ExitCode::from(2)
        }
    }
}

/// The stack of the thread a command runs on, and of the explorer's threads
/// (reserved, not committed where memory is overcommitted, as by default on
/// Linux: pages are touched only as deep as a pass goes).
pub(crate) const STACK: usize = 64 << 20;

/// Run one command.
fn run(command: cli::Command) -> anyhow::Result<()> {
    match command {
        cli::Command::Render(args) => render_cmd::run(&args),
        cli::Command::Scenes => {
            let blobs = format!("blobs-1000 with N spheres, N from 1 to {}", sdfray_render::scenes::MAX_BLOBS);
            sdfray_render::scenes::SCENES
                .iter()
                .map(|&(name, about)| (name, about.to_string()))
                .chain([("blobs-N", blobs)])
                .try_for_each(|(name, about)| outln!("{name:<12} {about}"))
        }
        cli::Command::Bench(args) => bench::run(&args),
        cli::Command::Figure(args) => figure_cmd::run(&args),
        cli::Command::Check(args) => scene_cmd::check(&args),
        cli::Command::Probe(args) => scene_cmd::probe(&args),
        cli::Command::Serve(args) => serve::run(&args),
    }
}
