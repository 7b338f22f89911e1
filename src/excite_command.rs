//! `idim robot excite`: design the excitation of a described robot, predict its σ, write
//! the trajectory — over the core's `idim::robot::excitation_design` and
//! `excitation_prediction`.

use anyhow::{Result, bail};

use crate::cli::{Format, RobotExciteArgs};
use crate::robot_commands::{BASE_SEED, BASE_STATES, options_of, robot_duration};
use idim::report::excitation::{DesignOutcome, design_json, design_table, filters_text};
use idim::robot::RobotDescription;
use idim::robot::base_parameters::BaseParameters;
use idim::robot::data::RobotData;
use idim::robot::excitation_design::DesignSpec;
use idim::robot::excitation_file::trajectory_csv;
use idim::robot::excitation_prediction::RowNoise;
use idim::robot::excitation_study::{StudyAsk, study_excitation, whole_period_samples};
use idim::robot::identify::RobotSettings;
use idim::robot::simulate::Stepping;

pub fn excite(args: &RobotExciteArgs) -> Result<()> {
    if let Some(out) = &args.out {
        crate::check_csv_output(out)?;
    }
    if !(args.target > 0.0 && args.target < 1.0) {
        bail!(
            "--target: expected a share of the value in (0, 1), found {}",
            args.target
        );
    }
    let robot = RobotDescription::load(&args.robot)?;
    if let Some(out) = &args.out {
        let inputs: Vec<&std::path::Path> = [args.robot.as_path(), robot.urdf.as_path()]
            .into_iter()
            .chain(args.noise_of.as_deref())
            .collect();
        idim::output::check_not_an_input(out, &inputs)?;
    }
    let base = BaseParameters::of_model(&robot.model, BASE_STATES, BASE_SEED);
    let stepping = Stepping::default();
    let settings = options_of(&args.flags)?.settings_for(&robot, stepping.ts)?;
    let samples = whole_periods(args, stepping)?;
    let noise = row_noise(args, &robot, &base, &settings)?;
    let spec = DesignSpec {
        frequency: args.frequency,
        harmonics: args.harmonics,
        criterion: args.criterion.criterion(),
        starts: args.starts,
        seed: args.seed,
        iterations: args.iterations,
        noise_sd: noise.sd(),
        margin: 0.95,
    };
    if args.tui {
        return screen(args, robot, base, settings, noise, spec);
    }
    let ask = StudyAsk {
        spec,
        samples,
        stepping,
    };
    let study = study_excitation(&robot, &base, &settings, &noise, &ask, &|| false)?;
    let outcome = DesignOutcome {
        robot: &robot,
        design: &study.design,
        prediction: &study.prediction,
        condition: study.condition,
        default_condition: study.default_condition,
        target: args.target,
        starts: args.starts,
        iterations: args.iterations,
        seed: args.seed,
        filters: filters_text(&settings),
        noise: noise.source.clone(),
    };
    if let Some(out) = &args.out {
        write_trajectory(out, &outcome, stepping, samples)?;
    }
    match args.format {
        Format::Json => crate::emit(&format!("{}\n", design_json(&outcome))),
        Format::Table => crate::emit(&design_table(&outcome)),
    }
}

/// `--tui`: the excitation screen, its knobs at the flags' values.
#[cfg(feature = "tui")]
fn screen(
    args: &RobotExciteArgs,
    robot: RobotDescription,
    base: BaseParameters,
    settings: RobotSettings,
    noise: RowNoise,
    spec: DesignSpec,
) -> Result<()> {
    use idim::tui::excite::{ExciteInputs, app::ExciteKnobs, app_for, run};
    let theme = idim::tui::theme::Theme::asked(args.theme.as_deref())?;
    let knobs = ExciteKnobs {
        harmonics: spec.harmonics,
        frequency: spec.frequency,
        duration: robot_duration(args.duration, Stepping::default())?,
        criterion: spec.criterion,
    };
    let protected: Vec<std::path::PathBuf> = [
        Some(args.robot.clone()),
        Some(robot.urdf.clone()),
        args.noise_of.clone(),
    ]
    .into_iter()
    .flatten()
    .collect();
    let inputs = ExciteInputs {
        robot: std::sync::Arc::new(robot),
        base: std::sync::Arc::new(base),
        filters: filters_text(&settings),
        settings,
        noise,
        spec,
        stepping: Stepping::default(),
    };
    let mut app = app_for(&inputs, knobs, theme);
    app.ascii = args.ascii || !crate::cli::utf8_locale();
    if let Some(out) = &args.out {
        app.out = out.display().to_string();
    }
    Ok(run(app, inputs, protected)?)
}

#[cfg(not(feature = "tui"))]
fn screen(
    _: &RobotExciteArgs,
    _: RobotDescription,
    _: BaseParameters,
    _: RobotSettings,
    _: RowNoise,
    _: DesignSpec,
) -> Result<()> {
    bail!("this idim was built without the interface (the `tui` feature)")
}

/// The record's samples: `--duration` (20 s) rounded to whole periods, at least one.
fn whole_periods(args: &RobotExciteArgs, stepping: Stepping) -> Result<usize> {
    if !(args.frequency > 0.0 && args.frequency <= 10.0) {
        bail!(
            "--frequency: expected Hz in (0, 10], found {}",
            args.frequency
        );
    }
    let duration = robot_duration(args.duration, stepping)?;
    Ok(whole_period_samples(duration, args.frequency, stepping.ts))
}

/// The rows' noise as the user stated it.
fn row_noise(
    args: &RobotExciteArgs,
    robot: &RobotDescription,
    base: &BaseParameters,
    settings: &RobotSettings,
) -> Result<RowNoise> {
    let joints = robot.model.chain.dof();
    if let Some(sd) = &args.noise_sd {
        let sd = match sd.len() {
            1 => vec![sd[0]; joints],
            n if n == joints => sd.clone(),
            n => bail!("--noise-sd: expected one σ or one per joint ({joints}), found {n}"),
        };
        if let Some(bad) = sd.iter().find(|s| !(**s > 0.0 && s.is_finite())) {
            bail!("--noise-sd: expected positive σ, found {bad}");
        }
        return Ok(RowNoise::white(&sd));
    }
    if let Some(path) = &args.noise_of {
        let data = RobotData::load(path, robot)?;
        let ts = Stepping::default().ts;
        if (data.ts() / ts - 1.0).abs() > 1e-6 {
            eprintln!(
                "idim: warning: {} is sampled at {} Hz, the design at {} Hz: its residual's autocovariance is taken row for row, so a lag there is not the same time as here",
                path.display(),
                1.0 / data.ts(),
                1.0 / ts
            );
        }
        return Ok(RowNoise::of_record(&robot.model, base, &data, settings)?);
    }
    Ok(RowNoise::of_disturbance(
        &args.noise,
        &settings.decimators(joints)?,
    )?)
}

/// The trajectory's CSV, its header saying what made it.
fn write_trajectory(
    out: &std::path::Path,
    outcome: &DesignOutcome,
    stepping: Stepping,
    samples: usize,
) -> Result<()> {
    let command = std::iter::once("idim".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ");
    let design = outcome.design;
    let header = vec![
        format!("command = {command}"),
        format!(
            "robot = {} (URDF {})",
            outcome.robot.path.display(),
            outcome.robot.urdf.display()
        ),
        format!(
            "criterion {} = {}, condition number of the base regressor {:.1}, seed {}",
            design.criterion.name(),
            design.value,
            outcome.condition,
            outcome.seed
        ),
    ];
    let text = trajectory_csv(
        &design.trajectory,
        &outcome.robot.model.chain.joint_names(),
        stepping.ts,
        samples,
        &header,
    );
    crate::write_atomically(out, text.as_bytes())?;
    eprintln!(
        "wrote {samples} samples of {} joints at {} Hz to {}",
        outcome.robot.model.chain.dof(),
        1.0 / stepping.ts,
        out.display()
    );
    Ok(())
}
