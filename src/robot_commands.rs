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
use idim::robot::identify::{RobotSettings, identify_robot_ls};
use idim::robot::instrumental::{RobotIteration, identify_robot_iv};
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

/// `idim identify DATA --robot FILE`: IDIM-LS and IDIM-IV of the base parameters (AIV and
/// DIDIM on robots are not built yet: asked for, they are named on stderr and not run).
pub fn identify(args: &IdentifyArgs, robot_path: &Path) -> Result<()> {
    use idim::method::Method;
    let asked = crate::cli::methods_of(&args.method);
    let (runnable, missing): (Vec<Method>, Vec<Method>) = asked
        .iter()
        .partition(|m| matches!(m, Method::Ls | Method::Iv));
    if runnable.is_empty() {
        bail!(
            "--robot: only ls and iv run on robots so far (AIV and DIDIM on robots are not built yet); give --method ls,iv"
        );
    }
    if !missing.is_empty() {
        let names: Vec<&str> = missing.iter().map(|m| m.title()).collect();
        let running: Vec<&str> = runnable.iter().map(|m| m.title()).collect();
        eprintln!(
            "idim: not built for robots yet: {}; running {}",
            names.join(", "),
            running.join(" and ")
        );
    }
    let robot = RobotDescription::load(robot_path)?;
    let data = RobotData::load_csv(&args.data, &robot)?;
    let base = BaseParameters::of_model(&robot.model, BASE_STATES, BASE_SEED);
    let settings = RobotSettings::default();
    let (ls, iv) = if runnable.contains(&Method::Iv) {
        let run = identify_robot_iv(&robot, &base, &data, &settings, &RobotIteration::default())?;
        let stop = (run.history.len() - 1, run.converged);
        (run.ls, Some((run.iv, stop)))
    } else {
        (
            identify_robot_ls(&robot.model, &base, &data, &settings)?,
            None,
        )
    };
    let mut results = Vec::new();
    if runnable.contains(&Method::Ls) {
        results.push(RobotResult {
            method: "ls",
            estimate: &ls,
            iterations: None,
        });
    }
    if let Some((iv, stop)) = &iv {
        results.push(RobotResult {
            method: "iv",
            estimate: iv,
            iterations: Some(*stop),
        });
    }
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
