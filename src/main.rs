//! The `idim` binary: argument parsing and dispatch only.

use std::io::Write as _;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::Parser as _;

use cli::{Cli, Command, Format, IdentifyArgs, SimulateArgs};
use idim::dataset::Dataset;
use idim::identify::identify;
use idim::report;
use idim::synthetic::{EMPS_TS, Experiment, relative_error_pct};

mod cli;
mod closed_stdout;
mod commands;
mod excite_command;
mod mc_plan;
mod robot_commands;
use robot_commands as robot;

/// The pipeline allocates and frees series of the data's length at every iteration; with the
/// system allocator each one came back as fresh pages (page faults were 15 % of a full
/// recompute's time). mimalloc keeps them.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    // One line instead of Rust's panic report; the interface's own hook restores the
    // terminal before this runs.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("idim: internal error (please report): {info}");
    }));
    if closed_stdout::was_closed_at_start() {
        eprintln!(
            "idim: error: standard output (descriptor 1) is closed, and idim writes its report there: give it a file, or >/dev/null to discard it"
        );
        return ExitCode::FAILURE;
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(e),
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // Quietly, as a process killed by SIGPIPE would end.
        Err(e) if is_broken_pipe(&e) => ExitCode::from(BROKEN_PIPE_STATUS),
        Err(e) => {
            let _ = std::io::stdout().flush();
            eprintln!("idim: error: {}", shortened_quotes(&format!("{e:#}")));
            ExitCode::FAILURE
        }
    }
}

/// A command-line error in one line (help and version are printed as clap prints them).
fn usage_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        e.exit();
    }
    eprintln!(
        "idim: error: {} (idim --help lists the commands and flags)",
        one_line(&e.render().to_string())
    );
    ExitCode::from(2)
}

/// clap's error in one line: what is wrong, the arguments it names (a missing one is on a
/// line of its own) and its tip ("a similar argument exists"), without the usage.
fn one_line(rendered: &str) -> String {
    let parts: Vec<&str> = rendered
        .lines()
        .take_while(|l| !l.starts_with("Usage:"))
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    let text = parts.join(" ");
    let text = text.strip_prefix("error: ").unwrap_or(&text);
    shortened_quotes(&text.replace(" tip:", "; tip:"))
}

/// The longest quoted value an error repeats in full.
const MAX_QUOTED_CHARS: usize = 120;

/// `text` with each quoted value (between `'…'` or `` `…` ``) longer than
/// [`MAX_QUOTED_CHARS`] cut to its start and its length: a 100 KB `--model` was echoed
/// twice, in one 300 KB line.
fn shortened_quotes(text: &str) -> String {
    let mut out = String::with_capacity(text.len().min(4096));
    let mut rest = text;
    while let Some(open) = rest.find(['\'', '`']) {
        let quote = rest[open..].chars().next().expect("found");
        out.push_str(&rest[..=open]);
        // An apostrophe within a word (`joint's`) opens no quote.
        let in_word = out[..out.len() - 1]
            .chars()
            .next_back()
            .is_some_and(char::is_alphanumeric);
        if quote == '\'' && in_word {
            rest = &rest[open + 1..];
            continue;
        }
        let after = &rest[open + 1..];
        let Some(close) = after.find(quote) else {
            rest = after;
            break;
        };
        let quoted = &after[..close];
        let count = quoted.chars().count();
        if count > MAX_QUOTED_CHARS {
            let start: String = quoted.chars().take(60).collect();
            out.push_str(&format!("{start}… ({count} characters)"));
        } else {
            out.push_str(quoted);
        }
        out.push(quote);
        rest = &after[close + 1..];
    }
    out.push_str(rest);
    out
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Some(Command::Identify(args)) => run_identify(&args),
        Some(Command::Simulate(args)) => run_simulate(&args),
        Some(Command::Bench(args)) => match &args.robot {
            Some(robot) => robot::bench(&args, robot),
            None => commands::bench(&args),
        },
        Some(Command::Robot(cli::RobotCommand::Describe(args))) => robot::describe(&args),
        Some(Command::Robot(cli::RobotCommand::Excite(args))) => excite_command::excite(&args),
        Some(Command::Validate(args)) => match &args.robot {
            Some(robot) => robot::validate(&args, robot),
            None => commands::validate(&args),
        },
        Some(Command::Compare(args)) => commands::compare(&args),
        Some(Command::Montecarlo(args)) => match &args.robot {
            Some(robot) => robot::montecarlo(&args, robot),
            None => commands::montecarlo(&args),
        },
        Some(Command::Tui(args)) => commands::tui(&args),
        Some(Command::Completions { shell }) => commands::completions(shell),
        Some(Command::Man) => commands::man(),
        None => commands::tui(&cli.tui),
    }
}

fn run_identify(args: &IdentifyArgs) -> Result<()> {
    if let Some(robot) = &args.robot {
        return robot::identify(args, robot);
    }
    let data = Dataset::load(&args.data)?;
    let (_, settings) = commands::settings_for(&args.flags, &data)?;
    let id = identify(&data, &settings, &cli::methods_of(&args.method))
        .with_context(|| args.data.display().to_string())?;
    match args.format {
        Format::Table => emit(&report::identify::table(&id))?,
        Format::Json => emit(&format!("{}\n", report::identify::json(&id)))?,
    }
    // The others' results are printed; the command still fails.
    commands::fail_on(&args.data, &id.failures)
}

fn run_simulate(args: &SimulateArgs) -> Result<()> {
    if let Some(robot) = &args.robot {
        return robot::simulate(args, robot);
    }
    let plant = &commands::raw_settings(&args.plant.raw, args.plant.config.as_deref())?;
    check_csv_output(&args.out)?;
    if let Some(reference) = &args.reference {
        idim::output::check_not_an_input(&args.out, &[reference])?;
    }
    let (model, theta) = commands::truth_of(plant, args.params.as_deref())?;
    let (reference, ts, scalars, extra, replay) = match &args.reference {
        Some(path) => {
            let data = Dataset::load(path)?;
            (
                data.qg.clone(),
                data.ts,
                data.scalars,
                data.pulses.clone(),
                Some(data),
            )
        }
        None => {
            let ts = EMPS_TS;
            let shape = args
                .trajectory
                .unwrap_or(cli::Trajectory::Trapezoid)
                .shape();
            let generate = |ts: f64, laps: usize| shape.reference(ts, laps);
            let default_laps = shape.default_laps();
            let lap_samples = generate(ts, 1).len();
            let mut r = generate(ts, default_laps);
            if let Some(d) = args.duration {
                let longest = idim::dataset::MAX_SAMPLES as f64 * ts;
                if !(d > 0.0 && d <= longest) {
                    bail!(
                        "invalid setting `duration`: expected a positive number of seconds up to {longest} (10⁷ samples), found {d}"
                    );
                }
                let n = (d / ts).round() as usize;
                let laps = n.div_ceil(lap_samples).max(1);
                r = generate(ts, laps);
                r.truncate(n.max(2));
            }
            (r, ts, Default::default(), None, None)
        }
    };
    let experiment = Experiment {
        reference,
        ts,
        controller: idim::settings::controller(plant, &scalars, ts)?,
        model,
        theta,
        noise: args.noise,
        seed: args.seed,
        integration: args.plant_law.integration()?,
        extra_volts: extra,
        // A replay starts where the record starts (DATA_EMPS is already moving at t = 0).
        start: replay
            .as_ref()
            .and_then(|d| idim::simulation::measured_start(&d.qm, d.ts)),
    };
    let run = experiment.run()?;
    let command = std::iter::once("idim".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ");
    let csv = experiment.to_csv(&run, &command, args.states);
    write_atomically(&args.out, csv.as_bytes())?;
    if let Some(data) = replay {
        eprintln!(
            "replay of {}: position relative error ||qm - q||/||qm|| = {:.6} % (measured qm against the simulated true position)",
            data.source,
            relative_error_pct(&data.qm, &run.q)
        );
    }
    eprintln!("wrote {} samples to {}", run.q.len(), args.out.display());
    Ok(())
}

/// Writes to standard output. A reader that has gone away (`idim … | head`) is an error
/// like any other failed write: `main` ends such a run quietly with status 141, not 0,
/// since the report was cut short.
pub(crate) fn emit(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|_| out.flush())
        .context("cannot write to standard output")
}

/// Exit status of a command whose reader went away (`| head`): the shell's for a process
/// ended by SIGPIPE, 128 + 13, so that `set -o pipefail` sees the report was cut short.
const BROKEN_PIPE_STATUS: u8 = 141;

/// Whether `e` is, at its root, a write to a pipe whose reader has gone.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Writes `bytes` to `path` through a temporary file; the error names `path`.
/// Refuses an output name that is not CSV's (`simulate` writes CSV only).
pub(crate) fn check_csv_output(out: &std::path::Path) -> Result<()> {
    let extension = out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !matches!(extension.as_deref(), Some("csv") | Some("txt")) {
        bail!("{}: the output is CSV; give it a .csv name", out.display());
    }
    Ok(())
}

pub(crate) fn write_atomically(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    idim::output::write_atomically(path, bytes)
        .with_context(|| format!("{}: cannot write", path.display()))
}

#[cfg(test)]
mod tests {
    use super::shortened_quotes;

    #[test]
    fn long_quoted_values_are_cut_and_short_ones_kept() {
        let long = "x".repeat(1000);
        let text =
            format!("invalid value 'inertia + {long}': term 2 (`{long}`): unknown; it's fine");
        let short = shortened_quotes(&text);
        assert!(short.len() < 400, "{short}");
        assert!(short.contains("'inertia + xxx"), "{short}");
        assert!(short.contains("… (1010 characters)'"), "{short}");
        assert!(short.contains("… (1000 characters)`"), "{short}");
        assert!(short.ends_with("unknown; it's fine"), "{short}");
        let plain = "unknown term `foo`; expected 'a' or 'b', it's `x";
        let prose = format!("the joint's {long} value 'a'");
        assert_eq!(shortened_quotes(&prose), prose);
        assert_eq!(shortened_quotes(plain), plain);
    }
}
