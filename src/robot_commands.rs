//! The robot commands of the binary: `robot describe`, `simulate --robot` and
//! `identify --robot`, over the core's `idim::robot`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};

use crate::cli::{
    BenchArgs, ExcitationKind, Format, IdentifyArgs, MethodChoice, MonteCarloArgs,
    RobotDescribeArgs, SimulateArgs, ValidateArgs,
};
use idim::method::Method;
use idim::report::robot::RobotMcSetup;
use idim::report::robot::RobotResult;
use idim::robot::RobotDescription;
use idim::robot::automated::{RobotAivRun, identify_robot_aiv};
use idim::robot::base_parameters::BaseParameters;
use idim::robot::consistent::{ConsistentEstimate, consistent_ls};
use idim::robot::data::RobotData;
use idim::robot::excitation::{FourierExcitation, fourier_reference};
use idim::robot::identify::{RobotEstimate, identify_robot_ls};
use idim::robot::instrumental::{
    RobotDidimRun, RobotIvRun, identify_robot_iv_didim_asked, ls_of_runs,
};
use idim::robot::mc_records::{header_of, jsonl_text, read_robot_jsonl};
use idim::robot::montecarlo::{RobotMcConfig, robot_mc_runs, robot_mc_summary};
use idim::robot::options::{RobotOptions, robot_options};
use idim::robot::simulate::{Stepping, simulate_experiment};
use idim::robot::urdf_export::urdf_with_standard;
use idim::robot::validate::validate_robot;

/// Random states the base parameters are found at, and their seed, unless asked.
pub(crate) use idim::robot::base_parameters::{BASE_SEED, BASE_STATES};

/// A robot simulation's length unless asked, s.
const DEFAULT_ROBOT_DURATION: f64 = 20.0;

/// `idim robot describe`.
pub fn describe(args: &RobotDescribeArgs) -> Result<()> {
    if args.states == 0 {
        bail!("--states: expected at least 1 random state, found 0");
    }
    let robot = RobotDescription::load(&args.robot)?;
    let base = BaseParameters::of_model(&robot.model, args.states, args.seed);
    match args.format {
        Format::Json => crate::emit(&format!(
            "{}\n",
            idim::report::robot::describe_json(&robot, &base)
        ))?,
        Format::Table => crate::emit(&idim::report::robot::describe_table(&robot, &base))?,
    }
    Ok(())
}

/// `idim simulate --robot FILE --out F.csv`.
pub fn simulate(args: &SimulateArgs, robot_path: &Path) -> Result<()> {
    crate::check_csv_output(&args.out)?;
    let robot = RobotDescription::load(robot_path)?;
    idim::output::check_not_an_input(&args.out, &[robot_path, &robot.urdf])?;
    let stepping = Stepping::default();
    // The settings file is read and the joints' settings are checked against the sample
    // rate before the run (a robot takes only the settings every joint shares).
    let raw = crate::commands::raw_settings(&args.plant.raw, args.plant.config.as_deref())?;
    let joints = robot.model.chain.joint_names();
    let decimators = robot_options(&raw)?
        .settings_for(&robot, stepping.ts)?
        .decimators(joints.len())?;
    let (reference, excitation_text) = excitation_reference(
        &args.excitation,
        args.excitation_seed,
        &robot,
        args.duration,
        stepping,
    )?;
    let samples = reference.first().map_or(0, Vec::len);
    let data = simulate_experiment(
        &robot,
        reference,
        stepping,
        &args.noise,
        args.seed,
        args.out.display().to_string(),
    )?;
    let base = BaseParameters::of_model(&robot.model, BASE_STATES, BASE_SEED);
    let condition = idim::robot::identify::excitation_condition(&robot.model, &base, &data)?;
    let command = std::iter::once("idim".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ");
    let mut header = vec![
        format!("command = {command}"),
        format!(
            "robot = {} (URDF {})",
            robot.path.display(),
            robot.urdf.display()
        ),
        format!(
            "noise = {}, seed {}; {}",
            args.noise.describe(),
            args.seed,
            excitation_text
        ),
        format!("truth = {}", truth_text(&robot)),
        format!("condition number of the base regressor on this excitation = {condition:.1}"),
    ];
    for ((joint, tau), decimator) in joints.iter().zip(&data.tau).zip(&decimators) {
        let share = idim::robot::identify::effort_above_passband(tau, decimator)?;
        if share > idim::robot::identify::RINGING_SHARE {
            eprintln!(
                "idim: warning: joint `{joint}`: {:.0} % of its effort's variance is above the decimate filter's pass band: \
                 the simulated loop rings (its gains are too high for the joint's inertia at 1 kHz)",
                100.0 * share
            );
        }
    }
    let data = match &robot.transmission {
        Some(transmission) => {
            header.push(
                "motor side: the positions, references and efforts are the motors' (the description's [transmission]), as the robot logs them"
                    .to_string(),
            );
            data.on_motor_side(transmission)
        }
        None => data,
    };
    crate::write_atomically(&args.out, data.to_csv(&joints, &header).as_bytes())?;
    eprintln!(
        "wrote {samples} samples of {} joints to {} (base regressor condition number {condition:.1})",
        joints.len(),
        args.out.display()
    );
    Ok(())
}

fn truth_text(robot: &RobotDescription) -> String {
    robot
        .model
        .parameter_names()
        .iter()
        .zip(robot.true_parameters())
        .map(|(n, v)| format!("{n} {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `idim identify DATA --robot FILE`: the base parameters by the methods asked; a method
/// that fails is named after the others are printed, and the command then fails.
pub fn identify(args: &IdentifyArgs, robot_path: &Path) -> Result<()> {
    if !args.more.is_empty() {
        return identify_records(args, robot_path);
    }
    let robot = RobotDescription::load(robot_path)?;
    let data = RobotData::load(&args.data, &robot)?;
    say_notes(&data);
    let runnable = methods_on(&data, &args.method)?;
    let (options, band) = options_of(&args.flags)?.for_record(&robot, &data)?;
    let base = BaseParameters::of_model(&robot.model, BASE_STATES, BASE_SEED);
    let runs = run_robot_methods(&robot, &base, &data, &runnable, &options)?;
    let results = runs.results(&runnable);
    let consistent = (args.consistent || args.export_urdf.is_some())
        .then(|| {
            let settings = options.settings_for(&robot, data.ts())?;
            consistent_ls(&robot.model, &base, &data, &settings, &runs.ls)
        })
        .transpose()?;
    if let (Some(out), Some(c)) = (&args.export_urdf, &consistent) {
        export_urdf(&robot, c, out, &[&args.data, robot_path])?;
    }
    let name = args.data.display().to_string();
    let consistent = consistent.as_ref().map(|c| (&runs.ls, c));
    let report = (name.as_str(), band.as_ref());
    print_estimates(report, &robot, &base, &results, consistent, args.format)?;
    fail_on(&args.data, &runs.failures)
}

/// Writes `robot`'s URDF with the consistent estimate's links and friction to `out`, as
/// every output is written: atomically, and never over one of the run's `inputs` (its
/// URDF among them).
fn export_urdf(
    robot: &RobotDescription,
    consistent: &ConsistentEstimate,
    out: &Path,
    inputs: &[&Path],
) -> Result<()> {
    let text = std::fs::read_to_string(&robot.urdf)
        .with_context(|| format!("{}: cannot read the URDF", robot.urdf.display()))?;
    let written = urdf_with_standard(&text, &robot.model, &consistent.standard)
        .map_err(|e| anyhow!("{}: {e}", robot.urdf.display()))?;
    let inputs: Vec<&Path> = inputs
        .iter()
        .copied()
        .chain([robot.urdf.as_path()])
        .collect();
    idim::output::write_output(out, written.as_bytes(), &inputs)
        .with_context(|| format!("{}: cannot write the URDF", out.display()))
}

/// `idim identify A B … --robot FILE`: LS on the records' rows stacked, each record
/// filtered and decimated on its own (at the first record's filters when they are chosen
/// from the motion).
fn identify_records(args: &IdentifyArgs, robot_path: &Path) -> Result<()> {
    let robot = RobotDescription::load(robot_path)?;
    let paths: Vec<&Path> = std::iter::once(args.data.as_path())
        .chain(args.more.iter().map(PathBuf::as_path))
        .collect();
    let records = paths
        .iter()
        .map(|path| RobotData::load(path, &robot))
        .collect::<Result<Vec<_>, _>>()?;
    records.iter().for_each(say_notes);
    for (path, data) in paths.iter().zip(&records).skip(1) {
        if (data.ts() / records[0].ts() - 1.0).abs() > 1e-9 {
            bail!(
                "{}: sampled at {} Hz, {} at {} Hz: records identified together share one rate (resample one of them)",
                path.display(),
                1.0 / data.ts(),
                paths[0].display(),
                1.0 / records[0].ts()
            );
        }
    }
    if args.consistent || args.export_urdf.is_some() {
        bail!(
            "--consistent and --export-urdf take one record, found {}: identify them on one (the consistent estimate's cost is on its rows)",
            paths.len()
        );
    }
    let methods = crate::cli::methods_of(&args.method);
    if methods.iter().any(|m| *m != Method::Ls) {
        eprintln!(
            "idim: {} records: LS only (IV, AIV and DIDIM simulate one record's loop)",
            records.len()
        );
    }
    let (options, band) = options_of(&args.flags)?.for_record(&robot, &records[0])?;
    let base = BaseParameters::of_model(&robot.model, BASE_STATES, BASE_SEED);
    let settings = options.settings_for(&robot, records[0].ts())?;
    let ls = idim::robot::identify::identify_robot_ls_of_records(
        &robot.model,
        &base,
        &records,
        &settings,
    )?;
    let results = vec![RobotResult {
        method: "ls",
        estimate: &ls,
        iterations: None,
        noise_models: None,
    }];
    let name = paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(" + ");
    print_estimates(
        (name.as_str(), band.as_ref()),
        &robot,
        &base,
        &results,
        None,
        args.format,
    )
}

/// `identify --robot`'s report of `results` on the records `name`, as a table or JSON.
fn print_estimates(
    (name, band): (&str, Option<&idim::robot::band::MotionBand>),
    robot: &RobotDescription,
    base: &BaseParameters,
    results: &[RobotResult<'_>],
    consistent: idim::report::robot::ConsistentOfLs<'_>,
    format: Format,
) -> Result<()> {
    match format {
        Format::Json => crate::emit(&format!(
            "{}\n",
            idim::report::robot::estimate_json(name, band, robot, base, results, consistent)
        )),
        Format::Table => crate::emit(&idim::report::robot::estimate_table(
            name, band, robot, base, results, consistent,
        )),
    }
}

/// The runs of the robot methods asked for.
struct RobotRuns {
    ls: RobotEstimate,
    iv: Option<RobotIvRun>,
    aiv: Option<RobotAivRun>,
    didim: Option<RobotDidimRun>,
    /// The iterative methods asked that failed, and why.
    failures: Vec<(Method, String)>,
}

impl RobotRuns {
    /// The results to report, in the order of `methods`.
    fn results(&self, methods: &[Method]) -> Vec<RobotResult<'_>> {
        methods
            .iter()
            .filter_map(|m| match m {
                Method::Ls => Some(RobotResult {
                    method: "ls",
                    estimate: &self.ls,
                    iterations: None,
                    noise_models: None,
                }),
                Method::Iv => self.iv.as_ref().map(|run| RobotResult {
                    method: "iv",
                    estimate: &run.iv,
                    iterations: Some((run.history.len() - 1, &run.stop)),
                    noise_models: None,
                }),
                Method::Aiv => self.aiv.as_ref().map(|run| RobotResult {
                    method: "aiv",
                    estimate: &run.aiv,
                    iterations: Some((run.history.len() - 1, &run.stop)),
                    noise_models: Some(&run.noise_models),
                }),
                Method::Didim => self.didim.as_ref().map(|run| RobotResult {
                    method: "didim",
                    estimate: &run.didim,
                    iterations: Some((run.history.len() - 1, &run.stop)),
                    noise_models: None,
                }),
            })
            .collect()
    }
}

/// LS, IV, AIV and DIDIM as asked (on the cores there are). LS failing fails all; an
/// iterative method that fails is kept in `failures` and the others are reported.
fn run_robot_methods(
    robot: &RobotDescription,
    base: &BaseParameters,
    data: &RobotData,
    methods: &[Method],
    options: &RobotOptions,
) -> Result<RobotRuns> {
    let (settings, iteration) = (options.settings_for(robot, data.ts())?, options.iteration);
    let asked = |m: Method| methods.contains(&m);
    let iv_and_didim = || {
        let asked = (asked(Method::Iv), asked(Method::Didim));
        identify_robot_iv_didim_asked(robot, base, data, &settings, &iteration, asked)
    };
    let aiv = || {
        asked(Method::Aiv)
            .then(|| identify_robot_aiv(robot, base, data, &settings, &iteration, &options.noise))
    };
    let ((iv, didim), aiv) = rayon::join(iv_and_didim, aiv);
    // IV and DIDIM start from the LS of the same rows: take theirs rather than solve again;
    // without them (or when both failed) LS runs here, and its error fails the command.
    let ls = match ls_of_runs(iv.as_ref(), didim.as_ref()) {
        Some(ls) => ls,
        None => identify_robot_ls(&robot.model, base, data, &settings)?,
    };
    let mut failures = Vec::new();
    let (iv, aiv, didim) = (
        kept(&mut failures, Method::Iv, iv),
        kept(&mut failures, Method::Aiv, aiv),
        kept(&mut failures, Method::Didim, didim),
    );
    Ok(RobotRuns {
        ls,
        iv,
        aiv,
        didim,
        failures,
    })
}

/// The run of a method asked, or None with its error kept in `failures`.
fn kept<T>(
    failures: &mut Vec<(Method, String)>,
    method: Method,
    run: Option<idim::error::Result<T>>,
) -> Option<T> {
    match run? {
        Ok(run) => Some(run),
        Err(e) => {
            failures.push((method, e.to_string()));
            None
        }
    }
}

/// Fails naming each method that gave no result, after the others were reported.
fn fail_on(data: &Path, failures: &[(Method, String)]) -> Result<()> {
    if failures.is_empty() {
        return Ok(());
    }
    let text: Vec<String> = failures
        .iter()
        .map(|(m, why)| format!("{} gave no result: {why}", m.title()))
        .collect();
    bail!("{}: {}", data.display(), text.join("; "))
}

/// The robot options of a command's setting flags and settings file.
pub(crate) fn options_of(flags: &crate::cli::IdentifyFlags) -> Result<RobotOptions> {
    let raw = crate::commands::raw_settings(&flags.raw, flags.config.as_deref())?;
    Ok(robot_options(&raw)?)
}

/// `idim tui DATA --robot FILE`: the robot interface.
#[cfg(feature = "tui")]
pub fn tui(args: &crate::cli::TuiArgs, data: &Path, robot: &Path) -> Result<()> {
    let options = idim::tui::robot::RobotTuiOptions {
        data: data.to_path_buf(),
        robot: robot.to_path_buf(),
        options: options_of(&args.flags)?,
        methods: robot_methods(&args.method)?,
        theme: args.theme.clone(),
        config: args.flags.config.clone(),
        ascii: args.ascii || !crate::cli::utf8_locale(),
        script: args.script.clone(),
        size: args.size.clone(),
        screen_out: args.screen_out.clone(),
    };
    idim::tui::robot::run(&options)?;
    Ok(())
}

/// The methods asked (every method runs on robots).
fn robot_methods(asked: &[MethodChoice]) -> Result<Vec<Method>> {
    Ok(crate::cli::methods_of(asked))
}

/// What was done to read `data` (repeated rows, resampling), on standard error.
fn say_notes(data: &RobotData) {
    for note in &data.notes {
        eprintln!("idim: {}: {note}", data.source);
    }
}

/// The methods asked that can run on `data`: on a record without references, `all` and
/// `every` mean LS (said on standard error), and a method that simulates the loop, named
/// alone, is refused with the reason.
fn methods_on(data: &RobotData, asked: &[MethodChoice]) -> Result<Vec<Method>> {
    let methods = robot_methods(asked)?;
    if data.qg.is_some() {
        return Ok(methods);
    }
    let named = asked.iter().find(|c| {
        matches!(
            c,
            MethodChoice::Iv | MethodChoice::Aiv | MethodChoice::Didim
        )
    });
    if let Some(&choice) = named {
        data.reference(choice.methods()[0].title())?;
    }
    if methods.iter().any(|m| *m != Method::Ls) {
        eprintln!(
            "idim: {} has no references (qg_<joint> columns): LS only (IV, AIV and DIDIM simulate the loop on them)",
            data.source
        );
    }
    Ok(vec![Method::Ls])
}

/// `idim montecarlo --robot FILE`: the robot's experiment simulated with `--runs` noise
/// seeds, each identified by the methods asked.
pub fn montecarlo(args: &MonteCarloArgs, robot_path: &Path) -> Result<()> {
    let (first_seed, runs) = args.seeds()?;
    let methods = robot_methods(&args.method)?;
    let options = options_of(&args.flags)?;
    let robot = RobotDescription::load(robot_path)?;
    if let Some(path) = &args.per_run {
        let config_file = args.flags.config.as_deref();
        let inputs: Vec<&Path> = [robot_path, &robot.urdf]
            .into_iter()
            .chain(config_file)
            .collect();
        idim::output::check_not_an_input(path, &inputs)?;
    }
    let base = BaseParameters::of_model(&robot.model, BASE_STATES, BASE_SEED);
    let stepping = Stepping::default();
    let (reference, excitation_text) = excitation_reference(
        &args.excitation,
        args.excitation_seed,
        &robot,
        args.duration,
        stepping,
    )?;
    let duration = reference.first().map_or(0, Vec::len) as f64 * stepping.ts;
    let config = RobotMcConfig {
        runs,
        first_seed,
        noise: args.noise,
        reference,
        stepping,
        methods,
        settings: options.settings_for(&robot, stepping.ts)?,
        iteration: options.iteration,
        noise_model: options.noise,
    };
    let bar = crate::commands::runs_bar(runs);
    let progress = |done: usize| bar.set_position(done as u64);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()?;
    let records = pool.install(|| robot_mc_runs(&robot, &base, &config, &progress))?;
    bar.finish_and_clear();
    let setup = RobotMcSetup {
        noise: args.noise.describe(),
        duration_s: duration,
        excitation: excitation_text,
        covariance: idim::choice::Choice::name(config.settings.covariance).to_string(),
    };
    if let Some(path) = &args.per_run {
        let header = header_of(
            &robot,
            &config,
            base.rank(),
            (setup.noise.clone(), setup.excitation.clone(), duration),
        );
        crate::write_atomically(path, jsonl_text(&header, &records)?.as_bytes())?;
    }
    let summary = robot_mc_summary(&robot, &base, &config.methods, &records);
    print_robot_mc(&robot, &summary, &setup, args.format)
}

/// `idim montecarlo merge --robot FILE A.jsonl B.jsonl …`: the summary of shards `texts`
/// (path, text) of a robot Monte Carlo, exactly that of one run over their seeds.
pub fn merge(robot_path: &Path, texts: &[(String, String)], format: Format) -> Result<()> {
    let robot = RobotDescription::load(robot_path)?;
    let base = BaseParameters::of_model(&robot.model, BASE_STATES, BASE_SEED);
    let (header, records) = read_robot_jsonl(&robot, texts)?;
    if header.parameters != base.rank() {
        bail!(
            "{}: the shards hold {} base parameters, the description {}",
            robot_path.display(),
            header.parameters,
            base.rank()
        );
    }
    let setup = RobotMcSetup {
        noise: header.noise.clone(),
        duration_s: header.duration_s,
        excitation: header.excitation.clone(),
        covariance: header.covariance.clone(),
    };
    let summary = robot_mc_summary(&robot, &base, &header.methods, &records);
    print_robot_mc(&robot, &summary, &setup, format)
}

/// The robot Monte Carlo's report; an error when no run of any method converged.
fn print_robot_mc(
    robot: &RobotDescription,
    summary: &idim::robot::montecarlo::RobotMcSummary,
    setup: &RobotMcSetup,
    format: Format,
) -> Result<()> {
    match format {
        Format::Json => crate::emit(&format!(
            "{}\n",
            idim::report::robot::montecarlo_json(robot, summary, setup)
        ))?,
        Format::Table => crate::emit(&idim::report::robot::montecarlo_table(
            robot, summary, setup,
        ))?,
    }
    if summary.methods.iter().all(|m| m.used == 0) {
        bail!("no run of any method gave a converged estimate (the reasons are in the table)");
    }
    Ok(())
}

/// Every joint's reference under the excitation asked and its description: one idim makes,
/// `duration` long (20 s unless asked), or a trajectory file's, which sets the length.
fn excitation_reference(
    kind: &ExcitationKind,
    seed: u64,
    robot: &RobotDescription,
    duration: Option<f64>,
    stepping: Stepping,
) -> Result<(Vec<Vec<f64>>, String)> {
    let Some(excitation) = kind.excitation(seed) else {
        let ExcitationKind::File(path) = kind else {
            unreachable!("only a file's excitation is made elsewhere")
        };
        if let Some(asked) = duration {
            bail!(
                "--duration {asked}: the trajectory file {} sets the record's length",
                path.display()
            );
        }
        let joints = robot.model.chain.joint_names();
        let reference = idim::robot::excitation_file::read_reference(path, &joints, stepping.ts)?;
        return Ok((reference, format!("the trajectory of {}", path.display())));
    };
    let samples = (robot_duration(duration, stepping)? / stepping.ts).round() as usize;
    Ok((
        excitation.reference(&robot.model.chain, stepping.ts, samples),
        excitation.describe(),
    ))
}

/// A robot experiment's length: `asked`, or 20 s; checked.
pub(crate) fn robot_duration(asked: Option<f64>, stepping: Stepping) -> Result<f64> {
    let duration = asked.unwrap_or(DEFAULT_ROBOT_DURATION);
    if !(duration > 3.0 * stepping.ts && duration <= 3600.0) {
        bail!("invalid setting `duration`: expected seconds in (0.003, 3600], found {duration}");
    }
    Ok(duration)
}

/// `idim validate TRAIN --with TEST --robot FILE`: each method's base parameters from one
/// experiment, its efforts and a closed-loop simulation of the other, per joint.
pub fn validate(args: &ValidateArgs, robot_path: &Path) -> Result<()> {
    let robot = RobotDescription::load(robot_path)?;
    let train = RobotData::load(&args.data, &robot)?;
    let test = RobotData::load(&args.with, &robot)?;
    say_notes(&train);
    say_notes(&test);
    let methods = methods_on(&train, &args.method)?;
    let (options, band) = options_of(&args.flags)?.for_record(&robot, &train)?;
    let (train_rate, test_rate) = (1.0 / train.ts(), 1.0 / test.ts());
    if ((test_rate - train_rate) / train_rate).abs() > idim::validate::MAX_RATE_MISMATCH {
        bail!(
            "{}: sampled at {test_rate:.6} Hz, {} at {train_rate:.6} Hz: the settings (cut-offs, decimation) are the identification data's and need the same rate",
            args.with.display(),
            args.data.display()
        );
    }
    let base = BaseParameters::of_model(&robot.model, BASE_STATES, BASE_SEED);
    let runs = run_robot_methods(&robot, &base, &train, &methods, &options)?;
    let given = match &args.given {
        Some(path) => {
            let given = idim::robot::given_parameters::given_base_values(&robot, &base, path)?;
            eprintln!("idim: GIVEN is {}: {}", path.display(), given.note);
            Some(RobotEstimate {
                theta: given.theta,
                std: vec![f64::NAN; base.rank()],
                covariance_matrix: Vec::new(),
                ..runs.ls.clone()
            })
        }
        None => None,
    };
    let mut results = runs.results(&methods);
    if let Some(estimate) = &given {
        results.push(RobotResult {
            method: "given",
            estimate,
            iterations: None,
            noise_models: None,
        });
    }
    let settings = options.settings_for(&robot, train.ts())?;
    let validations = results
        .iter()
        .map(|r| validate_robot(&robot, &base, r.estimate, &test, &settings))
        .collect::<idim::error::Result<Vec<_>>>()?;
    let names = (
        args.data.display().to_string(),
        args.with.display().to_string(),
    );
    match args.format {
        Format::Json => crate::emit(&format!(
            "{}\n",
            idim::report::robot::validation_json(
                &names,
                band.as_ref(),
                &robot,
                &results,
                &validations
            )
        ))?,
        Format::Table => crate::emit(&idim::report::robot::validation_table(
            &names,
            band.as_ref(),
            &robot,
            &results,
            &validations,
        ))?,
    }
    fail_on(&args.data, &runs.failures)
}

/// `idim bench --robot FILE`: the median wall time of simulating a 20 s experiment, of each
/// method on it, and of the methods together as `identify --method all` (LS, IV, AIV) and
/// `--method every` run them.
/// The bench's row of the search for the physical robot nearest LS's estimate.
fn nearest_physical_row(
    robot: &RobotDescription,
    base: &BaseParameters,
    data: &RobotData,
    options: &RobotOptions,
    repeat: usize,
) -> Result<(String, std::time::Duration)> {
    let settings = options.settings_for(robot, data.ts())?;
    let ls = identify_robot_ls(&robot.model, base, data, &settings)?;
    let time = crate::commands::median_time(repeat, || {
        std::hint::black_box(idim::robot::nearest_physical::physical_distance(
            &robot.model,
            base,
            &ls,
        ));
        Ok(())
    })?;
    Ok(("the physical robot nearest LS's estimate".into(), time))
}

pub fn bench(args: &BenchArgs, robot_path: &Path) -> Result<()> {
    if !(1..=crate::commands::MAX_REPEAT).contains(&args.repeat) {
        bail!(
            "invalid setting `repeat`: {} repetitions; between 1 and {}",
            args.repeat,
            crate::commands::MAX_REPEAT
        );
    }
    let options = options_of(&args.flags)?;
    let robot = RobotDescription::load(robot_path)?;
    let stepping = Stepping::default();
    let samples = (DEFAULT_ROBOT_DURATION / stepping.ts).round() as usize;
    let reference = fourier_reference(
        &robot.model.chain,
        &FourierExcitation::default(),
        stepping.ts,
        samples,
    );
    let r = args.repeat;
    let simulate = || {
        simulate_experiment(
            &robot,
            reference.clone(),
            stepping,
            &args.noise,
            1,
            "bench".into(),
        )
    };
    let mut rows = vec![(
        format!(
            "simulate {DEFAULT_ROBOT_DURATION} s ({} RK4 steps per sample)",
            stepping.substeps
        ),
        crate::commands::median_time(r, || Ok(simulate().map(drop)?))?,
    )];
    let data = simulate()?;
    rows.push(base_parameters_row(&robot, r)?);
    let base = BaseParameters::of_model(&robot.model, BASE_STATES, BASE_SEED);
    rows.extend(method_rows(&robot, &base, &data, &options, r)?);
    let mut out = format!(
        "robot {} ({} joints, {} base parameters), {samples} samples, median of {r} runs\n",
        robot.model.chain.name,
        robot.model.chain.dof(),
        base.rank()
    );
    for (name, t) in rows {
        out.push_str(&format!("{name:<52} {:>9.2} ms\n", t.as_secs_f64() * 1e3));
    }
    crate::emit(&out)?;
    if cfg!(debug_assertions) {
        eprintln!(
            "note: this is a debug build; run `cargo run --release -- bench --robot …` for meaningful figures"
        );
    }
    Ok(())
}

/// The bench's row for finding the base parameters.
fn base_parameters_row(
    robot: &RobotDescription,
    repeat: usize,
) -> Result<(String, std::time::Duration)> {
    let time = crate::commands::median_time(repeat, || {
        std::hint::black_box(BaseParameters::of_model(
            &robot.model,
            BASE_STATES,
            BASE_SEED,
        ));
        Ok(())
    })?;
    Ok(("base parameters (QR at 60 random states)".into(), time))
}

/// The bench's rows of the methods: each alone (with the LS it starts from), the nearest
/// physical robot, and the methods of `identify --method all` and `every` together.
fn method_rows(
    robot: &RobotDescription,
    base: &BaseParameters,
    data: &RobotData,
    options: &RobotOptions,
    repeat: usize,
) -> Result<Vec<(String, std::time::Duration)>> {
    let time_of = |methods: &[Method]| {
        crate::commands::median_time(repeat, || {
            run_robot_methods(robot, base, data, methods, options).map(drop)
        })
    };
    let mut rows = Vec::new();
    for method in Method::EVERY {
        let name = match method {
            Method::Ls => method.title().to_string(),
            _ => format!("{} (and the LS it starts from)", method.title()),
        };
        rows.push((name, time_of(&[method])?));
    }
    rows.push(nearest_physical_row(robot, base, data, options, repeat)?);
    rows.push((
        "LS, IV and AIV together (identify --method all)".into(),
        time_of(&Method::ALL)?,
    ));
    rows.push((
        "every method together (identify --method every)".into(),
        time_of(&Method::EVERY)?,
    ));
    Ok(rows)
}
