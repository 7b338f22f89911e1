//! Subcommands that are more than a call into the core: the benchmark and the interface.

/// `println!` that stops quietly when the reader has gone (e.g. `| head`).
macro_rules! outln {
    ($($arg:tt)*) => { crate::emit(&format!("{}\n", format!($($arg)*)))? };
}

use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};

use crate::cli::{
    BenchArgs, Format, IdentifyFlags, McCommand, McSetting, MonteCarloArgs, TuiArgs, ValidateArgs,
};
use idim::dataset::Dataset;
use idim::identify::{Problem, identify};
use idim::method::Method;
use idim::model::{Friction, Model};
use idim::montecarlo::{JsonlLine, McConfig, McSummary, read_jsonl, summarise};
use idim::settings::{Preset, RawSettings, Settings};
use idim::signal::{Decimator, butterworth_lowpass, diffcent, filtfilt, trim};
use idim::smoothing::irw_derivatives;
#[cfg(feature = "tui")]
use idim::tui::Launch;
use idim::validate::cross_validate;

/// The settings the flags give over their `--config` file, validated for `data`: an error
/// names the data set, or the settings file and its key.
pub fn settings_for(flags: &IdentifyFlags, data: &Dataset) -> Result<(RawSettings, Settings)> {
    use idim::settings::file::{FileOrSettingError, validated_with_flags};
    validated_with_flags(
        flags.config.as_deref(),
        &flags.raw,
        data.sample_rate(),
        &data.scalars,
    )
    .map_err(|e| match e {
        FileOrSettingError::File(e) => anyhow::Error::new(e),
        FileOrSettingError::Setting(e) => anyhow::Error::new(e).context(data.source.clone()),
    })
}

/// The raw settings `flags` give over the settings file `config`, if any (validated later).
pub fn raw_settings(flags: &RawSettings, config: Option<&std::path::Path>) -> Result<RawSettings> {
    Ok(idim::settings::file::with_flags(config, flags)?)
}

/// The data set of `path`, or the embedded one.
pub fn load_or_default(path: Option<&std::path::Path>) -> Result<Dataset> {
    Ok(match path {
        Some(p) => Dataset::load(p)?,
        None => idim::embedded::default_dataset()?,
    })
}

pub(crate) fn median_time(repeat: usize, mut f: impl FnMut() -> Result<()>) -> Result<Duration> {
    let mut times = Vec::with_capacity(repeat);
    for _ in 0..repeat.max(1) {
        let start = Instant::now();
        f()?;
        times.push(start.elapsed());
    }
    times.sort();
    Ok(times[times.len() / 2])
}

/// Most repetitions of `idim bench`.
pub(crate) const MAX_REPEAT: usize = 1000;

/// `idim bench`: median wall time of each stage and of whole runs.
pub fn bench(args: &BenchArgs) -> Result<()> {
    if !(1..=MAX_REPEAT).contains(&args.repeat) {
        anyhow::bail!(
            "invalid setting `repeat`: {} repetitions; between 1 and {MAX_REPEAT}",
            args.repeat
        );
    }
    let data = load_or_default(args.data.as_deref())?;
    let (raw, settings) = settings_for(&args.flags, &data)?;
    let r = args.repeat;
    let mut rows = signal_timings(&data, &settings, r)?;
    rows.extend(method_timings(&data, &settings, r)?);
    #[cfg(feature = "tui")]
    rows.extend(interface_timing(&data, &raw, r)?);
    #[cfg(not(feature = "tui"))]
    let _ = raw;
    outln!(
        "{} ({} samples), median of {r} runs",
        data.source,
        data.len()
    );
    for (name, t) in rows {
        outln!("{name:<52} {:>9.2} ms", t.as_secs_f64() * 1e3);
    }
    if cfg!(debug_assertions) {
        eprintln!(
            "note: this is a debug build; run `cargo run --release -- bench` for meaningful figures"
        );
    }
    Ok(())
}

/// Rows of the benchmark table: what was timed, and its median.
type Timings = Vec<(String, Duration)>;

/// The derivative and decimation stages.
fn signal_timings(data: &Dataset, settings: &Settings, r: usize) -> Result<Timings> {
    let ts = settings.ts();
    let decimator = Decimator::new(settings.nd())?;
    let mut rows: Timings = Vec::new();
    rows.push((
        "Butterworth filtfilt + diffcent x2".into(),
        median_time(r, || {
            let f = butterworth_lowpass(
                settings.butterworth_order(),
                settings.fq() / (settings.fs() / 2.0),
            )?;
            let qf = filtfilt(&f, &data.qm)?;
            let qd = diffcent(&qf, ts);
            std::hint::black_box(diffcent(&qd, ts));
            Ok(())
        })?,
    ));
    rows.push((
        "IRWSM x2 (ML NVR + smoother)".into(),
        median_time(r, || {
            std::hint::black_box(irw_derivatives(
                &data.qm,
                ts,
                settings.nvr_search(),
                settings.alignment(),
            )?);
            Ok(())
        })?,
    ));
    rows.push((
        "decimate one column".into(),
        median_time(r, || {
            std::hint::black_box(decimator.apply(trim(&data.vir, 50, 50))?);
            Ok(())
        })?,
    ));
    rows.push((
        "build problem (y, W for both derivative sources)".into(),
        median_time(r, || {
            std::hint::black_box(Problem::new(data, settings, &Method::ALL)?);
            Ok(())
        })?,
    ));
    Ok(rows)
}

/// The estimators, one step and whole runs.
fn method_timings(data: &Dataset, settings: &Settings, r: usize) -> Result<Timings> {
    let ts = settings.ts();
    let problem = Problem::new(data, settings, &Method::ALL)?;
    let theta = settings.iteration().theta0.clone();
    let mut rows: Timings = Vec::new();
    rows.push((
        "IDIM-LS".into(),
        median_time(r, || {
            std::hint::black_box(problem.ls()?);
            Ok(())
        })?,
    ));
    rows.push((
        "closed-loop simulation (one run)".into(),
        median_time(r, || {
            std::hint::black_box(idim::simulation::simulate_closed_loop(
                &data.qg,
                ts,
                settings.controller(),
                settings.model(),
                &theta,
                settings.integration(),
                &Default::default(),
            )?);
            Ok(())
        })?,
    ));
    rows.push((
        "one IV iteration (step)".into(),
        median_time(r, || {
            let mut s = problem.stepper(Method::Iv);
            s.step()?;
            Ok(())
        })?,
    ));
    rows.push(("one AIV iteration after the first (step)".into(), {
        let mut base = problem.stepper(Method::Aiv);
        base.step()?;
        base.step()?;
        median_time(r, || {
            let mut s = base.clone();
            s.step()?;
            Ok(())
        })?
    }));
    for m in [Method::Iv, Method::Aiv] {
        rows.push((
            format!("{} to convergence", m.title()),
            median_time(r, || {
                std::hint::black_box(problem.run(m)?);
                Ok(())
            })?,
        ));
    }
    rows.push((
        "identify --method all (full recompute)".into(),
        median_time(r, || {
            std::hint::black_box(identify(data, settings, &Method::ALL)?);
            Ok(())
        })?,
    ));
    Ok(rows)
}

/// The interface: a knob turn to the redrawn screen.
#[cfg(feature = "tui")]
fn interface_timing(data: &Dataset, raw: &RawSettings, r: usize) -> Result<Timings> {
    let options = idim::tui::Options {
        settings: raw.clone(),
        ..Default::default()
    };
    let Launch { data: shared, app } = idim::tui::launch(&options, data.clone())?;
    let mut session = idim::tui::script::Headless::new(shared, app, 100, 30);
    let mut rows = Timings::new();
    for (what, a, b) in [
        ("max AR turn (AIV alone)", "set max_ar 9", "set max_ar 10"),
        ("fq turn (LS and IV)", "set fq 65", "set fq 60"),
        ("fp turn (everything)", "set fp 50", "set fp 40"),
    ] {
        let mut up = true;
        let t = median_time(r, || {
            session
                .line(if up { a } else { b })
                .map_err(anyhow::Error::msg)?;
            up = !up;
            std::hint::black_box(session.screen());
            Ok(())
        })?;
        rows.push((format!("interface: {what} to redrawn screen"), t));
    }
    Ok(rows)
}

/// `idim tui` / `idim [FILE]`.
#[cfg(feature = "tui")]
pub fn tui(args: &TuiArgs) -> Result<()> {
    if let (Some(robot), Some(data)) = (&args.robot, &args.file) {
        return crate::robot_commands::tui(args, data, robot);
    }
    let data = load_or_default(args.file.as_deref())?;
    idim::tui::run(&args.options(), data)?;
    Ok(())
}

/// `idim tui` without the interface compiled in.
#[cfg(not(feature = "tui"))]
pub fn tui(_args: &TuiArgs) -> Result<()> {
    anyhow::bail!(
        "this idim was built without the interface (the `tui` feature); use `idim identify`"
    )
}

/// `idim validate`.
pub fn validate(args: &ValidateArgs) -> Result<()> {
    let train = Dataset::load(&args.data)?;
    let test = Dataset::load(&args.with)?;
    let (_, settings) = settings_for(&args.flags, &train)?;
    let v = cross_validate(
        &train,
        &test,
        &settings,
        &crate::cli::methods_of(&args.method),
    )
    .with_context(|| {
        format!(
            "{} validated on {}",
            args.data.display(),
            args.with.display()
        )
    })?;
    match args.format {
        Format::Json => outln!("{}", idim::report::validate::json(&v)),
        Format::Table => crate::emit(&idim::report::validate::table(&v))?,
    }
    // The others are validated; the command still fails.
    fail_on(&args.data, &v.failures)
}

/// `idim compare`.
pub fn compare(args: &crate::cli::CompareArgs) -> Result<()> {
    let data = Dataset::load(&args.data)?;
    let other = args.with.as_deref().map(Dataset::load).transpose()?;
    let settings = args
        .models
        .iter()
        .map(|text| {
            let terms = idim::model::parse_terms(text)
                .map_err(|e| anyhow::anyhow!("invalid setting `model`: {e}"))?;
            let flags = RawSettings {
                model: Some(idim::model::Terms(terms)),
                ..args.flags.raw.clone()
            };
            let with = crate::cli::IdentifyFlags {
                raw: flags,
                config: args.flags.config.clone(),
            };
            Ok(settings_for(&with, &data)?.1)
        })
        .collect::<Result<Vec<_>>>()?;
    let models = idim::compare::compare_models(&data, other.as_ref(), &settings)?;
    let (name, with) = (
        data.source.as_str(),
        other.as_ref().map(|o| o.source.as_str()),
    );
    match args.format {
        Format::Json => outln!("{}", idim::report::compare::json(name, with, &models)),
        Format::Table => crate::emit(&idim::report::compare::table(name, with, &models))?,
    }
    Ok(())
}

/// The error of methods that gave no result on `data` (their errors, one line), if any.
pub fn fail_on(data: &std::path::Path, failures: &[idim::identify::MethodFailure]) -> Result<()> {
    if failures.is_empty() {
        return Ok(());
    }
    let said: Vec<String> = failures
        .iter()
        .map(|f| format!("{} gave no result ({})", f.method.title(), f.error))
        .collect();
    anyhow::bail!("{}: {}", data.display(), said.join("; "))
}

/// The Monte Carlo configuration the flags describe.
fn mc_config(args: &MonteCarloArgs) -> Result<McConfig> {
    let flags = raw_settings(&args.flags.raw, args.flags.config.as_deref())?;
    let custom = flags.fq.is_some() || flags.fp.is_some() || flags.nd.is_some();
    let with_preset = |p: Preset| RawSettings {
        preset: Some(p),
        ..flags.clone()
    };
    let settings = if custom {
        vec![("custom".to_string(), flags.clone())]
    } else {
        match args.setting {
            McSetting::Good => vec![("good".into(), with_preset(Preset::Good))],
            McSetting::Poor => vec![("poor".into(), with_preset(Preset::Poor))],
            McSetting::Both => vec![
                ("good".into(), with_preset(Preset::Good)),
                ("poor".into(), with_preset(Preset::Poor)),
            ],
        }
    };
    // The truth's offset is the declared model's or the count of --params; --offset and
    // --no-offset are the identification's (a mismatch is refused below).
    let truth_flags = RawSettings {
        offset: None,
        ..flags.clone()
    };
    let (model, truth) = truth_of(&truth_flags, args.params.as_deref())?;
    // The identification must use the model of the truth (offset or not).
    let settings = settings
        .into_iter()
        .map(|(n, mut r)| {
            r.offset = r.offset.or(Some(model.has_offset()));
            (n, r)
        })
        .collect();
    let controller =
        idim::settings::controller(&flags, &Default::default(), idim::synthetic::EMPS_TS)?;
    Ok(McConfig {
        noise: args.noise,
        plant: args.plant_law.integration()?,
        model,
        truth,
        controller,
        trajectory: args.trajectory.shape(),
        laps: args.trajectory.shape().default_laps(),
        settings,
        methods: crate::cli::methods_of(&args.method),
    })
}

/// The model of a simulated truth and its parameters: the declared model (`--model`, with
/// `--friction` and `--offset` applied), else the shorthands' model, where four values of
/// `--params` mean M, Fv, Fc and the offset. Without `--params` the benchmark's published
/// values, which exist for the shorthands' terms only.
pub fn truth_of(raw: &RawSettings, params: Option<&[f64]>) -> Result<(Model, Vec<f64>)> {
    let model = idim::settings::model_with_offset_default(raw, |m| {
        m.friction() == Friction::Symmetric && params.is_some_and(|p| p.len() == 4)
    })?;
    let theta = match params {
        Some(p) => model.parameters(p)?,
        None if model.is_classic() => model.published_parameters(),
        None => bail!(
            "invalid setting `params`: the model `{}` has terms the benchmark publishes no value for; \
             give --params with {} values ({})",
            model.text(),
            model.len(),
            model.names().join(",")
        ),
    };
    Ok((model, theta))
}

/// `idim montecarlo` and `idim montecarlo merge`.
pub fn montecarlo(args: &MonteCarloArgs) -> Result<()> {
    if let Some(McCommand::Plan {
        shards,
        scheduler,
        cpus,
        prefix,
        idim,
        args,
    }) = &args.merge
    {
        let request = crate::mc_plan::PlanRequest {
            shards: *shards,
            scheduler: *scheduler,
            cpus: *cpus,
            prefix,
            idim,
            args,
        };
        return crate::emit(&crate::mc_plan::plan_script(&request)?);
    }
    if let Some(McCommand::Merge {
        files,
        robot,
        format,
    }) = &args.merge
    {
        let texts = files
            .iter()
            .map(|f| {
                Ok((
                    f.display().to_string(),
                    idim::input::read_regular_text(f, idim::input::MAX_TEXT_BYTES)
                        .map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", f.display()))?,
                ))
            })
            .collect::<Result<Vec<_>>>()?;
        if let Some(robot) = robot {
            return crate::robot_commands::merge(robot, &texts, *format);
        }
        let (config, records) = read_jsonl(&texts)?;
        return print_mc(&summarise(&config, &records)?, *format);
    }
    let (first_seed, runs) = args.seeds()?;
    if let (Some(path), Some(config_file)) = (&args.per_run, &args.flags.config) {
        idim::output::check_not_an_input(path, &[config_file])?;
    }
    let config = mc_config(args)?;
    if args.regimes {
        return regimes(&config, args);
    }
    let bar = runs_bar(runs);
    let progress = |done: usize| bar.set_position(done as u64);
    let records = config.run(first_seed, runs, args.threads, &progress)?;
    bar.finish_and_clear();
    if let Some(path) = &args.per_run {
        let mut text = serde_json::to_string(&JsonlLine::Header {
            config: Box::new(config.clone()),
        })?;
        text.push('\n');
        for r in &records {
            text.push_str(&serde_json::to_string(&JsonlLine::Run {
                record: r.clone(),
            })?);
            text.push('\n');
        }
        crate::write_atomically(path, text.as_bytes())?;
    }
    print_mc(&summarise(&config, &records)?, args.format)
}

/// `idim montecarlo --regimes`: the same Monte Carlo in every regime of the matrix.
fn regimes(config: &McConfig, args: &MonteCarloArgs) -> Result<()> {
    let matrix = idim::regimes::regime_matrix();
    let bar = runs_bar(args.runs * matrix.len());
    let runs = args.runs;
    let progress = |regime: usize, done: usize| bar.set_position((regime * runs + done) as u64);
    let results = idim::regimes::run_regimes(
        config,
        &matrix,
        args.seed,
        args.runs,
        args.threads,
        &progress,
    )?;
    bar.finish_and_clear();
    match args.format {
        Format::Json => outln!("{}", idim::report::regimes::json(&results)),
        Format::Table => crate::emit(&idim::report::regimes::table(&results))?,
    }
    Ok(())
}

/// The progress bar of `runs` Monte Carlo runs. It draws only on a terminal (indicatif hides
/// it when stderr is not one).
pub(crate) fn runs_bar(runs: usize) -> indicatif::ProgressBar {
    indicatif::ProgressBar::new(runs as u64).with_style(
        indicatif::ProgressStyle::with_template(
            "[{bar:30}] {pos}/{len} runs  {per_sec}  ETA {eta}  {elapsed}",
        )
        .expect("a valid template")
        .progress_chars("#>."),
    )
}

/// Prints the summary; a Monte Carlo in which no run of any method converged still prints
/// it (with the failure reasons) but fails, so that a script does not take it for a result.
fn print_mc(summary: &McSummary, format: Format) -> Result<()> {
    match format {
        Format::Json => outln!("{}", idim::report::montecarlo::json(summary)),
        Format::Table => crate::emit(&idim::report::montecarlo::table(summary))?,
    }
    if !summary.results.is_empty() && summary.results.iter().all(|r| r.runs_used == 0) {
        let mut reasons: std::collections::BTreeMap<&str, usize> = Default::default();
        for r in &summary.results {
            for (reason, n) in &r.failed.reasons {
                *reasons.entry(reason.as_str()).or_default() += n;
            }
        }
        let reasons: Vec<String> = reasons.iter().map(|(r, n)| format!("{r} ×{n}")).collect();
        anyhow::bail!(
            "no run of any method gave an estimate ({}): the statistics above are empty",
            reasons.join(", ")
        );
    }
    Ok(())
}

/// `idim completions SHELL`.
pub fn completions(shell: clap_complete::Shell) -> Result<()> {
    let mut cmd = <crate::cli::Cli as clap::CommandFactory>::command();
    let mut out = Vec::new();
    clap_complete::generate(shell, &mut cmd, "idim", &mut out);
    crate::emit(&String::from_utf8_lossy(&out))
}

/// `idim man`.
pub fn man() -> Result<()> {
    let cmd = <crate::cli::Cli as clap::CommandFactory>::command();
    let mut out = Vec::new();
    clap_mangen::Man::new(cmd).render(&mut out)?;
    crate::emit(&String::from_utf8_lossy(&out))
}
