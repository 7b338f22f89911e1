//! Subcommands that are more than a call into the core: the benchmark and the interface.

use std::time::{Duration, Instant};

use anyhow::Result;

use idim::cli::{BenchArgs, TuiArgs};
use idim::dataset::Dataset;
use idim::identify::{Problem, identify};
use idim::result::Method;
use idim::signal::{Decimator, butterworth_lowpass, diffcent, filtfilt, trim};
use idim::smoothing::irw_derivatives;

/// The data set of `path`, or the embedded one.
pub fn load_or_default(path: Option<&std::path::Path>) -> Result<Dataset> {
    Ok(match path {
        Some(p) => Dataset::load(p)?,
        None => idim::embedded::default_dataset()?,
    })
}

fn median_time(repeat: usize, mut f: impl FnMut() -> Result<()>) -> Result<Duration> {
    let mut times = Vec::with_capacity(repeat);
    for _ in 0..repeat.max(1) {
        let start = Instant::now();
        f()?;
        times.push(start.elapsed());
    }
    times.sort();
    Ok(times[times.len() / 2])
}

/// `idim bench`: median wall time of each stage and of whole runs.
pub fn bench(args: &BenchArgs) -> Result<()> {
    if cfg!(debug_assertions) {
        eprintln!(
            "note: this is a debug build; run `cargo run --release -- bench` for meaningful figures"
        );
    }
    let data = load_or_default(args.data.as_deref())?;
    let settings = args
        .flags
        .raw()
        .validate(data.sample_rate(), &data.scalars)?;
    let r = args.repeat;
    let ts = settings.ts();
    let decimator = Decimator::new(settings.nd)?;
    let problem = Problem::new(&data, &settings, &Method::ALL)?;
    let theta = settings.iteration.theta0.clone();
    let mut rows: Vec<(String, Duration)> = Vec::new();
    rows.push((
        "Butterworth filtfilt + diffcent x2".into(),
        median_time(r, || {
            let f = butterworth_lowpass(
                settings.butterworth_order,
                settings.fq / (settings.fs / 2.0),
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
                &settings.nvr_search,
                settings.alignment,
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
            std::hint::black_box(Problem::new(&data, &settings, &Method::ALL)?);
            Ok(())
        })?,
    ));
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
            let stepper = problem.stepper(Method::Iv);
            let _ = stepper;
            std::hint::black_box(idim::simulation::simulate_closed_loop(
                &data.qg,
                ts,
                &settings.controller,
                &settings.model,
                &theta,
                &settings.integration,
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
            std::hint::black_box(identify(&data, &settings, &Method::ALL)?);
            Ok(())
        })?,
    ));
    println!(
        "{} ({} samples), median of {r} runs",
        data.source,
        data.len()
    );
    for (name, t) in rows {
        println!("{name:<52} {:>9.2} ms", t.as_secs_f64() * 1e3);
    }
    Ok(())
}

/// `idim tui` / `idim [FILE]`.
#[cfg(feature = "tui")]
pub fn tui(args: &TuiArgs) -> Result<()> {
    let data = load_or_default(args.file.as_deref())?;
    idim::tui::run(args, data)?;
    Ok(())
}

/// `idim tui` without the interface compiled in.
#[cfg(not(feature = "tui"))]
pub fn tui(_args: &TuiArgs) -> Result<()> {
    anyhow::bail!(
        "this idim was built without the interface (the `tui` feature); use `idim identify`"
    )
}
