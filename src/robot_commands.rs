//! The robot commands of the binary: `robot describe`, `simulate --robot` and
//! `identify --robot`, over the core's `idim::robot`.

use std::path::Path;

use anyhow::{Result, bail};

use crate::cli::{Format, IdentifyArgs, RobotCommand, RobotDescribeArgs, SimulateArgs};
use idim::robot::RobotDescription;
use idim::robot::base_parameters::BaseParameters;
use idim::robot::data::RobotData;
use idim::robot::excitation::{FourierExcitation, fourier_reference};
use idim::robot::identify::{RobotSettings, identify_robot_ls};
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
    let joints: Vec<String> = robot
        .model
        .chain
        .joints
        .iter()
        .map(|j| j.name.clone())
        .collect();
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

/// `idim identify DATA --robot FILE`: IDIM-LS of the base parameters.
pub fn identify(args: &IdentifyArgs, robot_path: &Path) -> Result<()> {
    let methods = crate::cli::methods_of(&args.method);
    if methods != [idim::method::Method::Ls] {
        bail!(
            "--robot: only --method ls runs on robots so far (IV, AIV and DIDIM on robots need the robot simulation's instruments, not built yet)"
        );
    }
    let robot = RobotDescription::load(robot_path)?;
    let data = RobotData::load_csv(&args.data, &robot)?;
    let base = BaseParameters::of_model(&robot.model, BASE_STATES, BASE_SEED);
    let estimate = identify_robot_ls(&robot.model, &base, &data, &RobotSettings::default())?;
    let name = args.data.display().to_string();
    match args.format {
        Format::Json => crate::emit(&format!(
            "{}\n",
            idim::report::robot::estimate_json(&name, &robot, &base, &estimate)
        ))?,
        Format::Table => crate::emit(&idim::report::robot::estimate_table(
            &name, &robot, &base, &estimate,
        ))?,
    }
    Ok(())
}
