//! The robot commands of the binary: `robot describe`, `simulate --robot` and
//! `identify --robot`, over the core's `idim::robot`.

use std::path::Path;

use anyhow::{Result, bail};

use crate::cli::{Format, IdentifyArgs, RobotCommand, RobotDescribeArgs, SimulateArgs};
use idim::report::robot::RobotResult;
use idim::robot::RobotDescription;
use idim::robot::base_parameters::BaseParameters;
use idim::robot::data::RobotData;
use idim::robot::excitation::{FourierExcitation, fourier_reference};
use idim::robot::automated::{RobotAivRun, RobotNoiseSettings, identify_robot_aiv};
use idim::robot::identify::{RobotEstimate, RobotSettings, identify_robot_ls};
use idim::robot::instrumental::{RobotIteration, RobotIvRun, identify_robot_iv};
use idim::robot::plant::{DEFAULT_SMOOTH_SIGN, RobotPlant};
use idim::robot::simulate::{Stepping, simulate_robot};

/// Random states the base parameters are found at, and their seed, unless asked.
const BASE_STATES: usize = 60;
const BASE_SEED: u64 = 1;

/// A robot simulation's length unless asked, s.
const DEFAULT_ROBOT_DURATION: f64 = 20.0;

/// `idim robot …`.
pub fn robot(command: &RobotCommand) -> Result<()> {
    match command {
        RobotCommand::Describe(args) => describe(args),
    }
}

fn describe(args: &RobotDescribeArgs) -> Result<()> {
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
    let robot = RobotDescription::load(robot_path)?;
    let stepping = Stepping::default();
    let duration = args.duration.unwrap_or(DEFAULT_ROBOT_DURATION);
    if !(duration > 3.0 * stepping.ts && duration <= 3600.0) {
        bail!("invalid setting `duration`: expected seconds in (0.003, 3600], found {duration}");
    }
    let samples = (duration / stepping.ts).round() as usize;
    let excitation = FourierExcitation {
        seed: args.excitation_seed,
        ..FourierExcitation::default()
    };
    let reference = fourier_reference(&robot.model.chain, &excitation, stepping.ts, samples);
    let plant = RobotPlant::new(&robot.model, &robot.true_parameters(), DEFAULT_SMOOTH_SIGN)?;
    let run = simulate_robot(
        &plant,
        &robot.controllers()?,
        &reference,
        stepping,
        &args.noise,
        args.seed,
    )?;
    let data = RobotData {
        source: args.out.display().to_string(),
        t: (0..samples).map(|k| k as f64 * stepping.ts).collect(),
        q: run.q,
        qg: reference,
        tau: run.tau,
    };
    let base = BaseParameters::of_model(&robot.model, BASE_STATES, BASE_SEED);
    let condition = idim::robot::identify::excitation_condition(&robot.model, &base, &data)?;
    let command = std::iter::once("idim".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ");
    let header = vec![
        format!("command = {command}"),
        format!(
            "robot = {} (URDF {})",
            robot.path.display(),
            robot.urdf.display()
        ),
        format!(
            "noise = {}, seed {}; Fourier excitation {} Hz, {} harmonics, seed {}",
            args.noise.describe(),
            args.seed,
            excitation.frequency,
            excitation.harmonics,
            excitation.seed
        ),
        format!("truth = {}", truth_text(&robot)),
        format!("condition number of the base regressor on this excitation = {condition:.1}"),
    ];
    let joints = robot.model.chain.joint_names();
    let decimator = idim::signal::Decimator::new(RobotSettings::default().nd)?;
    for (joint, tau) in joints.iter().zip(&data.tau) {
        let share = idim::robot::identify::effort_above_passband(tau, &decimator)?;
        if share > idim::robot::identify::RINGING_SHARE {
            eprintln!(
                "idim: warning: joint `{joint}`: {:.0} % of its effort's variance is above the decimate filter's pass band: \
                 the simulated loop rings (its gains are too high for the joint's inertia at 1 kHz)",
                100.0 * share
            );
        }
    }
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

/// `idim identify DATA --robot FILE`: IDIM-LS, IDIM-IV and IDIM-AIV of the base parameters
/// (DIDIM on robots is not built yet: asked for, it is named on stderr and not run).
pub fn identify(args: &IdentifyArgs, robot_path: &Path) -> Result<()> {
    use idim::method::Method;
    let asked = crate::cli::methods_of(&args.method);
    let (runnable, missing): (Vec<Method>, Vec<Method>) = asked
        .iter()
        .partition(|m| matches!(m, Method::Ls | Method::Iv | Method::Aiv));
    if runnable.is_empty() {
        bail!(
            "--robot: only ls, iv and aiv run on robots so far (DIDIM on robots is not built yet); give --method ls,iv,aiv"
        );
    }
    if !missing.is_empty() {
        let names: Vec<&str> = missing.iter().map(|m| m.title()).collect();
        let running: Vec<&str> = runnable.iter().map(|m| m.title()).collect();
        eprintln!(
            "idim: not built for robots yet: {}; running {}",
            names.join(", "),
            running.join(", ")
        );
    }
    let robot = RobotDescription::load(robot_path)?;
    let data = RobotData::load_csv(&args.data, &robot)?;
    let base = BaseParameters::of_model(&robot.model, BASE_STATES, BASE_SEED);
    let runs = run_robot_methods(&robot, &base, &data, &runnable)?;
    let results = runs.results(&runnable);
    let name = args.data.display().to_string();
    match args.format {
        Format::Json => crate::emit(&format!(
            "{}\n",
            idim::report::robot::estimate_json(&name, &robot, &base, &results)
        ))?,
        Format::Table => crate::emit(&idim::report::robot::estimate_table(
            &name, &robot, &base, &results,
        ))?,
    }
    Ok(())
}

/// The runs of the robot methods asked for.
struct RobotRuns {
    ls: RobotEstimate,
    iv: Option<RobotIvRun>,
    aiv: Option<RobotAivRun>,
}

impl RobotRuns {
    /// The results to report, in the order of `methods`.
    fn results(&self, methods: &[idim::method::Method]) -> Vec<RobotResult<'_>> {
        use idim::method::Method;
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
                    iterations: Some((run.history.len() - 1, run.converged)),
                    noise_models: None,
                }),
                Method::Aiv => self.aiv.as_ref().map(|run| RobotResult {
                    method: "aiv",
                    estimate: &run.aiv,
                    iterations: Some((run.history.len() - 1, run.converged)),
                    noise_models: Some(&run.noise_models),
                }),
                _ => None,
            })
            .collect()
    }
}

/// LS, and IV and AIV when asked (the two on two threads).
fn run_robot_methods(
    robot: &RobotDescription,
    base: &BaseParameters,
    data: &RobotData,
    methods: &[idim::method::Method],
) -> Result<RobotRuns> {
    use idim::method::Method;
    let settings = RobotSettings::default();
    let iteration = RobotIteration::default();
    let (iv, aiv) = rayon::join(
        || {
            methods
                .contains(&Method::Iv)
                .then(|| identify_robot_iv(robot, base, data, &settings, &iteration))
                .transpose()
        },
        || {
            methods
                .contains(&Method::Aiv)
                .then(|| {
                    identify_robot_aiv(
                        robot,
                        base,
                        data,
                        &settings,
                        &iteration,
                        &RobotNoiseSettings::default(),
                    )
                })
                .transpose()
        },
    );
    let (iv, aiv) = (iv?, aiv?);
    let ls = match &iv {
        Some(run) => run.ls.clone(),
        None => identify_robot_ls(&robot.model, base, data, &settings)?,
    };
    Ok(RobotRuns { ls, iv, aiv })
}
