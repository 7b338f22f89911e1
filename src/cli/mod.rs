//! Command-line arguments (clap), the binary's alone: the library has no clap. The flags of
//! the identification settings are made from the settings table
//! ([`idim::settings::SETTINGS`]) by [`flags`]; raw flags become [`RawSettings`] here and are
//! validated once by the core.

mod flags;

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

use idim::method::Method;
use idim::simulation::Integration;
use idim::synthetic::Noise;

pub use flags::{CompareFlags, IdentifyFlags, PlantFlags};

/// idim: identify the inertia and friction of a closed-loop axis (IDIM-LS, IDIM-IV, IDIM-AIV).
#[derive(Debug, Parser)]
#[command(name = "idim", version, about, long_about = None, args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Without a subcommand: open the interface on FILE (or on the embedded data).
    #[command(flatten)]
    pub tui: TuiArgs,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Identify the parameters of a data set with LS, IV, AIV and/or DIDIM.
    Identify(IdentifyArgs),
    /// Simulate a closed-loop experiment and write it as a data set.
    Simulate(SimulateArgs),
    /// Open the interactive interface.
    Tui(TuiArgs),
    /// Identify on one data set, validate on another (IDIM and simulation errors).
    Validate(ValidateArgs),
    /// Compare models on a data set: residual, AIC/BIC, lap share, AIV–IV gap, cross-test.
    Compare(CompareArgs),
    /// Check the predicted standard deviations against a Monte Carlo of simulated experiments.
    Montecarlo(MonteCarloArgs),
    /// Time each stage of the pipeline on a data set (release builds).
    Bench(BenchArgs),
    /// Robots of n joints: read a robot description (TOML naming a URDF).
    #[command(subcommand)]
    Robot(RobotCommand),
    /// Print a shell completion script.
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
    /// Print the manual page (roff; e.g. `idim man > idim.1`).
    Man,
}

#[derive(Debug, Subcommand)]
pub enum RobotCommand {
    /// Print the chain, the standard parameters the URDF gives, and the base parameters
    /// with their definitions and the URDF's values of them.
    Describe(RobotDescribeArgs),
    /// Design the excitation: a Fourier series per joint optimised for a criterion within
    /// the joints' limits, the σ every base parameter is predicted to get, and the
    /// trajectory for the robot to run (`--out`).
    Excite(Box<RobotExciteArgs>),
}

/// What the excitation design minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CriterionChoice {
    /// The condition number of the base regressor.
    Condition,
    /// D-optimal: the largest log-determinant of the information matrix.
    DOptimal,
    /// The largest predicted relative σ of a base parameter.
    Sigma,
}

impl CriterionChoice {
    pub fn criterion(self) -> idim::robot::excitation_design::DesignCriterion {
        use idim::robot::excitation_design::DesignCriterion;
        match self {
            CriterionChoice::Condition => DesignCriterion::Condition,
            CriterionChoice::DOptimal => DesignCriterion::DOptimal,
            CriterionChoice::Sigma => DesignCriterion::WorstSigma,
        }
    }
}

#[derive(Debug, Args)]
pub struct RobotExciteArgs {
    /// The robot description (TOML); limits from its URDF, narrowed by its `limits`.
    #[arg(long, value_name = "FILE.toml")]
    pub robot: PathBuf,
    /// What the design minimises.
    #[arg(long, value_enum, default_value = "condition")]
    pub criterion: CriterionChoice,
    /// The fundamental frequency, Hz (the motion repeats at its period).
    #[arg(long, value_name = "HZ", default_value_t = 0.1)]
    pub frequency: f64,
    /// Harmonics of the fundamental per joint.
    #[arg(long, default_value_t = 5)]
    pub harmonics: usize,
    /// The record's length, s, rounded to whole periods (default 20).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// Random starts of the optimiser (run in parallel).
    #[arg(long, default_value_t = 4)]
    pub starts: usize,
    /// L-BFGS iterations per start.
    #[arg(long, default_value_t = 60)]
    pub iterations: usize,
    /// Seed of the starts.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The noise the σ are predicted for: the simulator's force disturbance (as
    /// `simulate --noise`; its encoder and position parts are not counted).
    #[arg(long, value_name = "SPEC", value_parser = noise_spec, default_value = "paper", conflicts_with_all = ["noise_of", "noise_sd"])]
    pub noise: Noise,
    /// Take the noise from LS's residual on this record of the robot.
    #[arg(long, value_name = "DATA", conflicts_with = "noise_sd")]
    pub noise_of: Option<PathBuf>,
    /// Take the noise as white on the identification rows, σ per joint (one value for all,
    /// or one per joint in chain order), N·m or N.
    #[arg(
        long,
        value_name = "SD[,SD…]",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub noise_sd: Option<Vec<f64>>,
    /// The relative σ every base parameter should reach (the report names those above it).
    #[arg(long, value_name = "SHARE", default_value_t = 0.05)]
    pub target: f64,
    /// Write the trajectory at 1 kHz (t, qg_, dqg_, ddqg_ per joint, and the coefficients);
    /// with --tui, where `w` writes (default excite.csv).
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Open the excitation screen: the knobs (harmonics, frequency, duration, criterion)
    /// redesign as they turn.
    #[arg(long, conflicts_with = "format")]
    pub tui: bool,
    /// The screen's theme (dark, light, mono) or a theme TOML file.
    #[arg(long, value_name = "NAME|PATH", requires = "tui")]
    pub theme: Option<String>,
    /// Draw the screen with ASCII characters only.
    #[arg(long, requires = "tui")]
    pub ascii: bool,
    #[command(flatten)]
    pub flags: IdentifyFlags,
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
}

#[derive(Debug, Args)]
pub struct RobotDescribeArgs {
    /// The robot description (TOML: `urdf = "…"`, gravity, per-joint terms and gains).
    #[arg(long, value_name = "FILE.toml")]
    pub robot: PathBuf,
    /// Random states the base parameters are found at.
    #[arg(long, default_value_t = 60)]
    pub states: usize,
    /// Seed of the random states.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
}

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Data set the models are identified on.
    pub data: PathBuf,
    /// A model to compare (the terms, as for identify); give it once per model.
    #[arg(long = "model", value_name = "TERMS", required = true)]
    pub models: Vec<String>,
    /// Data set each model's IV estimate is cross-tested on.
    #[arg(long, value_name = "OTHER")]
    pub with: Option<PathBuf>,
    #[command(flatten)]
    pub flags: CompareFlags,
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
}

#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Data set the parameters are identified on.
    pub data: PathBuf,
    /// Data set they are validated on (e.g. DATA_EMPS_PULSES.mat).
    #[arg(long, value_name = "OTHER")]
    pub with: PathBuf,
    /// Both data sets are a robot's (see `identify --robot`): validate the base parameters
    /// of this description's model, per joint.
    #[arg(long, value_name = "FILE.toml")]
    pub robot: Option<PathBuf>,
    /// Score these parameters too (with --robot): a URDF of the same chain, or a table of
    /// `name value` lines, every base parameter or any standard ones (a paper's, another
    /// tool's), through the same filters.
    #[arg(long = "params", value_name = "FILE", requires = "robot")]
    pub given: Option<PathBuf>,
    /// Methods to validate, comma-separated (e.g. iv,aiv,didim).
    #[arg(long, value_enum, value_delimiter = ',', default_value = "all")]
    pub method: Vec<MethodChoice>,
    #[command(flatten)]
    pub flags: IdentifyFlags,
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
}

/// Which identification settings a Monte Carlo runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum McSetting {
    /// The paper's good case (60/40 Hz).
    Good,
    /// The paper's poor case (180/120 Hz).
    Poor,
    /// Both, on the same simulated experiments.
    Both,
}

#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct MonteCarloArgs {
    #[command(subcommand)]
    pub merge: Option<McCommand>,
    /// Number of runs (seeds seed..seed+runs-1).
    #[arg(long, default_value_t = 100)]
    pub runs: usize,
    /// Noise of the simulated experiments: a preset (none, emps, paper, white, real) or a
    /// spec of parts, e.g. real,ripple=1.5@0.02 (see `idim simulate --help`).
    #[arg(long, value_name = "SPEC", value_parser = noise_spec, default_value = "paper")]
    pub noise: Noise,
    #[command(flatten)]
    pub plant_law: PlantLawFlags,
    /// The generated reference of every experiment (the ladder excites Stribeck and
    /// quadratic friction, which the trapezoid's three speeds do not).
    #[arg(
        long,
        value_enum,
        default_value = "trapezoid",
        conflicts_with = "robot"
    )]
    pub trajectory: Trajectory,
    /// True parameters in model order (default: the benchmark's published values).
    #[arg(
        long,
        value_name = "M,Fv,Fc[,OF]",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub params: Option<Vec<f64>>,
    /// Identification settings (ignored when --fq, --fp or --nd set a custom one).
    #[arg(long, value_enum, default_value = "both")]
    pub setting: McSetting,
    /// Methods run on every experiment, comma-separated (e.g. iv,aiv,didim).
    #[arg(long, value_enum, value_delimiter = ',', default_value = "all")]
    pub method: Vec<MethodChoice>,
    /// First seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Run only shard K of N of the --runs seeds (contiguous, near-equal parts; with
    /// --per-run, `idim montecarlo merge` of the N files gives the one big run's summary).
    #[arg(long, value_name = "K/N", conflicts_with = "regimes")]
    pub shard: Option<idim::montecarlo::Shard>,
    /// Worker threads (0: one per core). The result does not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Keep every run's record in this JSON-lines file (for `idim montecarlo merge`).
    #[arg(long, value_name = "FILE.jsonl", conflicts_with = "regimes")]
    pub per_run: Option<PathBuf>,
    /// Run the regime matrix instead of one noise and plant: encoder 5e-8/5e-6 m × force
    /// disturbance none/AR(1) × plant friction smooth/exact, the same seeds in each.
    #[arg(long, conflicts_with_all = ["noise", "plant_friction", "static_friction", "coulomb_eps"])]
    pub regimes: bool,
    /// Simulate and identify the robot of this description (TOML naming a URDF) under a
    /// Fourier excitation, the same in every run, instead of the axis: per base parameter
    /// each method's bias and σ ratio.
    #[arg(long, value_name = "FILE.toml", conflicts_with_all = ["regimes", "params"])]
    pub robot: Option<PathBuf>,
    /// A robot experiment's length, s (default 20).
    #[arg(long, value_name = "S", requires = "robot")]
    pub duration: Option<f64>,
    /// Seed of a robot's excitation (the noise has --seed).
    #[arg(long, value_name = "N", default_value_t = 1, requires = "robot")]
    pub excitation_seed: u64,
    /// A robot's excitation: `fourier` (a Fourier series per joint), `trapezoid` (moves
    /// with dwell), or a trajectory file (as `idim robot excite --out` writes; it sets the
    /// length).
    #[arg(long, value_name = "fourier|trapezoid|FILE.csv", value_parser = excitation_kind, default_value = "fourier", requires = "robot")]
    pub excitation: ExcitationKind,
    #[command(flatten)]
    pub flags: IdentifyFlags,
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
}

impl MonteCarloArgs {
    /// The first seed and the number of runs this process runs: all of `--runs` from
    /// `--seed`, or its `--shard`; checked with the threads, a shard too small named.
    pub fn seeds(&self) -> anyhow::Result<(u64, usize)> {
        let (first, runs) = match self.shard {
            Some(shard) => shard.seeds(self.seed, self.runs),
            None => (self.seed, self.runs),
        };
        idim::montecarlo::check_counts(runs, self.threads).map_err(|e| match self.shard {
            Some(shard) => anyhow::anyhow!(
                "--shard {}/{} of --runs {} has {runs} run{}: {e}",
                shard.index,
                shard.count,
                self.runs,
                if runs == 1 { "" } else { "s" }
            ),
            None => e.into(),
        })?;
        Ok((first, runs))
    }
}

#[derive(Debug, Subcommand)]
pub enum McCommand {
    /// Merge per-run files of shards into the summary one big run would give.
    Merge {
        /// Per-run JSON-lines files written with --per-run.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// The robot description the shards were run with (shards of a robot Monte Carlo).
        #[arg(long, value_name = "FILE.toml")]
        robot: Option<PathBuf>,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Write the script that runs a Monte Carlo's shards on a scheduler (a Slurm job array,
    /// or GNU parallel on this machine) and merges them: `idim montecarlo plan --shards 64
    /// -- --robot ur5.toml --runs 6400`.
    Plan {
        /// How many shards (array tasks, or parallel jobs).
        #[arg(long, value_name = "N")]
        shards: usize,
        #[arg(long, value_enum, default_value = "slurm")]
        scheduler: McScheduler,
        /// Cores for each shard (its --threads; Slurm's --cpus-per-task).
        #[arg(long, value_name = "N", default_value_t = 1)]
        cpus: usize,
        /// The shards' per-run files are PREFIX-K.jsonl.
        #[arg(long, value_name = "PREFIX", default_value = "shard")]
        prefix: String,
        /// The idim the script runs.
        #[arg(long, value_name = "PATH", default_value = "idim")]
        idim: String,
        /// The Monte Carlo's arguments, after `--` (checked now: as `idim montecarlo`
        /// would take them, each shard with two runs at least).
        #[arg(last = true, required = true, value_name = "MONTECARLO ARGS")]
        args: Vec<String>,
    },
}

/// The scheduler a Monte Carlo plan is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum McScheduler {
    /// A Slurm job array: one task a shard.
    Slurm,
    /// GNU parallel: one job a core on this machine.
    Parallel,
}

/// Which methods to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodChoice {
    Ls,
    Iv,
    Aiv,
    /// The closed-loop output-error method.
    Didim,
    /// LS, IV and AIV.
    All,
    /// LS, IV, AIV and DIDIM.
    Every,
}

impl MethodChoice {
    /// The methods this choice names.
    pub fn methods(self) -> Vec<Method> {
        match self {
            MethodChoice::Ls => vec![Method::Ls],
            MethodChoice::Iv => vec![Method::Iv],
            MethodChoice::Aiv => vec![Method::Aiv],
            MethodChoice::Didim => vec![Method::Didim],
            MethodChoice::All => Method::ALL.to_vec(),
            MethodChoice::Every => Method::EVERY.to_vec(),
        }
    }
}

/// The methods of a comma-separated `--method` list, in table order, each once.
pub fn methods_of(choices: &[MethodChoice]) -> Vec<Method> {
    Method::EVERY
        .into_iter()
        .filter(|m| choices.iter().any(|c| c.methods().contains(m)))
        .collect()
}

/// A robot's excitation trajectory: one idim makes, or a file's.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ExcitationKind {
    /// A finite Fourier series per joint (Swevers et al.), 0.1 Hz, 5 harmonics.
    Fourier,
    /// Per-joint rest-to-rest trapezoid moves at many speeds, 0.25 s dwell between them.
    Trapezoid,
    /// The reference of a trajectory file (`idim robot excite --out`: t and qg_<joint>).
    File(PathBuf),
}

/// `fourier`, `trapezoid`, or a trajectory file's path.
fn excitation_kind(text: &str) -> Result<ExcitationKind, String> {
    match text {
        "fourier" => Ok(ExcitationKind::Fourier),
        "trapezoid" => Ok(ExcitationKind::Trapezoid),
        "" => Err(
            "expected fourier, trapezoid or a trajectory file (CSV with t and qg_<joint>)".into(),
        ),
        path => Ok(ExcitationKind::File(PathBuf::from(path))),
    }
}

impl ExcitationKind {
    /// The excitation of this kind with `seed` (None for a file's).
    pub fn excitation(&self, seed: u64) -> Option<idim::robot::excitation::Excitation> {
        use idim::robot::excitation::{Excitation, FourierExcitation, TrapezoidExcitation};
        match self {
            ExcitationKind::Fourier => Some(Excitation::Fourier(FourierExcitation {
                seed,
                ..FourierExcitation::default()
            })),
            ExcitationKind::Trapezoid => Some(Excitation::Trapezoid(TrapezoidExcitation {
                seed,
                ..TrapezoidExcitation::default()
            })),
            ExcitationKind::File(_) => None,
        }
    }
}

/// Output format of the batch commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum Format {
    #[default]
    Table,
    Json,
}

#[derive(Debug, Args)]
pub struct IdentifyArgs {
    /// Data set (.mat or .csv).
    pub data: PathBuf,
    /// More records of the same robot (with --robot): each filtered and decimated on its
    /// own, their rows stacked for LS.
    #[arg(value_name = "MORE", requires = "robot")]
    pub more: Vec<PathBuf>,
    /// The data are a robot's (CSV with t, q_<joint>, qg_<joint>, tau_<joint> or
    /// vir_<joint>): identify the base parameters of this description's model.
    #[arg(long, value_name = "FILE.toml")]
    pub robot: Option<PathBuf>,
    /// Methods to run, comma-separated (e.g. iv,aiv,didim).
    #[arg(long, value_enum, value_delimiter = ',', default_value = "all")]
    pub method: Vec<MethodChoice>,
    #[command(flatten)]
    pub flags: IdentifyFlags,
    /// With --robot: also the physically consistent LS estimate, the physical robot nearest
    /// LS's (links of positive semidefinite pseudo-inertia, armature and friction ≥ 0):
    /// every standard parameter, its base parameters and its cost in each joint's residual.
    #[arg(long, requires = "robot")]
    pub consistent: bool,
    /// With --robot: write the robot's URDF with the consistent estimate's links and each
    /// joint's viscous and Coulomb friction as its <dynamics> (implies --consistent).
    #[arg(long, value_name = "OUT.urdf", requires = "robot")]
    pub export_urdf: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
}

/// Reference of a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Trajectory {
    /// The EMPS-like three-speed trapezoid, back and forth.
    Trapezoid,
    /// Eight plateau speeds doubling from 2 mm/s to 0.2 m/s, out and back, with rest
    /// between moves (excites Stribeck and quadratic friction).
    Speeds,
}

impl Trajectory {
    /// The core's name of the reference.
    pub fn shape(self) -> idim::synthetic::ReferenceShape {
        match self {
            Trajectory::Trapezoid => idim::synthetic::ReferenceShape::Trapezoid,
            Trajectory::Speeds => idim::synthetic::ReferenceShape::Speeds,
        }
    }
}

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Output CSV file.
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,
    /// Simulate the robot of this description (TOML naming a URDF) under a Fourier
    /// excitation, instead of the axis.
    #[arg(long, value_name = "FILE.toml", conflicts_with_all = ["reference", "trajectory", "params", "states"])]
    pub robot: Option<PathBuf>,
    /// Seed of a robot's excitation (the noise has --seed).
    #[arg(long, value_name = "N", default_value_t = 1, requires = "robot")]
    pub excitation_seed: u64,
    /// A robot's excitation: `fourier` (a Fourier series per joint), `trapezoid` (moves
    /// with dwell), or a trajectory file (as `idim robot excite --out` writes; it sets the
    /// length).
    #[arg(long, value_name = "fourier|trapezoid|FILE.csv", value_parser = excitation_kind, default_value = "fourier", requires = "robot")]
    pub excitation: ExcitationKind,
    /// Replay the reference (and gains) of this data set, sample by sample.
    #[arg(long, value_name = "DATA", conflicts_with_all = ["trajectory", "duration"])]
    pub reference: Option<PathBuf>,
    /// Generated reference.
    #[arg(long, value_enum)]
    pub trajectory: Option<Trajectory>,
    /// Duration of a generated reference, s (default: four laps, 25.024 s).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// True parameters in the model's order (symmetric: M,Fv,Fc[,OF]; asymmetric: M,Fv+,Fc+,Fv-,Fc-; a declared --model: its parameter names).
    #[arg(
        long,
        value_name = "M,Fv,Fc[,OF]",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub params: Option<Vec<f64>>,
    /// Noise: a preset — none (exact position), emps (5e-8 m encoder), paper (5e-6 m encoder,
    /// AR(1) force 2 N std, pole 0.95), white (5e-6 m, white force 10 N), real (5e-8 m
    /// encoder, AR(1) force 2 N, pole 0.95) — or parts, comma-separated, after an optional
    /// preset: encoder=M|off, position=M (white position std), white=N (white force std),
    /// ar1=N@POLE|off, ripple=N@M|off (force amplitude @ spatial period).
    #[arg(long, value_name = "SPEC", value_parser = noise_spec, default_value = "none")]
    pub noise: Noise,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Also write the true states q, qd, qdd.
    #[arg(long)]
    pub states: bool,
    /// The plant's friction model and the controller (the identification's settings).
    #[command(flatten)]
    pub plant: PlantFlags,
    #[command(flatten)]
    pub plant_law: PlantLawFlags,
}

/// The simulated plant's Coulomb friction law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PlantFriction {
    /// tanh(q̇/ε), integrated by RK4 (idim's instruments use this).
    Smooth,
    /// The exact sign with sticking, solved in closed form between reversals.
    Exact,
}

/// How the simulated plant's Coulomb friction behaves.
#[derive(Debug, Clone, Args)]
pub struct PlantLawFlags {
    /// Coulomb friction of the simulated plant.
    #[arg(long, value_enum, default_value = "smooth")]
    pub plant_friction: PlantFriction,
    /// ε of the smooth plant's tanh(q̇/ε), m/s.
    #[arg(long, value_name = "M/S", default_value_t = 1e-4)]
    pub coulomb_eps: f64,
    /// Static friction of the exact plant, as a multiple of Fc (≥ 1; 1 = none).
    #[arg(long, value_name = "RATIO", default_value_t = 1.0)]
    pub static_friction: f64,
}

impl PlantLawFlags {
    /// The plant's integration settings, checked.
    pub fn integration(&self) -> anyhow::Result<Integration> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        match self.plant_friction {
            PlantFriction::Smooth if !ok(self.coulomb_eps) => anyhow::bail!(
                "invalid setting `coulomb-eps`: expected a value > 0 m/s, found {} (for the exact sign use --plant-friction exact)",
                self.coulomb_eps
            ),
            PlantFriction::Smooth => Ok(Integration {
                coulomb_eps: self.coulomb_eps,
                ..Integration::default()
            }),
            PlantFriction::Exact
                if !(self.static_friction.is_finite() && self.static_friction >= 1.0) =>
            {
                anyhow::bail!(
                    "invalid setting `static-friction`: expected a multiple of Fc ≥ 1, found {}",
                    self.static_friction
                )
            }
            PlantFriction::Exact => Ok(Integration::exact(self.static_friction)),
        }
    }
}

/// Reads a `--noise` spec.
fn noise_spec(text: &str) -> Result<Noise, String> {
    text.parse()
}

#[derive(Debug, Clone, Default, Args)]
pub struct TuiArgs {
    /// Data set (.mat or .csv); the embedded synthetic data set if omitted.
    pub file: Option<PathBuf>,
    /// Open a robot's data set (columns t, then q_, qg_ and tau_ or vir_ per joint) with the
    /// robot of this description: base parameters, a joint selector, per-joint gains.
    #[arg(long, value_name = "FILE.toml", requires = "file")]
    pub robot: Option<PathBuf>,
    #[command(flatten)]
    pub flags: IdentifyFlags,
    /// Methods to run, comma-separated (LS always runs; `d` adds or removes DIDIM).
    #[arg(long, value_enum, value_delimiter = ',', default_value = "all")]
    pub method: Vec<MethodChoice>,
    /// Theme name (dark, light, mono) or path to a theme TOML file.
    #[arg(long, value_name = "NAME|PATH")]
    pub theme: Option<String>,
    /// Draw with ASCII characters only.
    #[arg(long)]
    pub ascii: bool,
    /// Run a script of actions headless instead of an interactive session.
    #[arg(long, value_name = "SCRIPT")]
    pub script: Option<PathBuf>,
    /// Screen size of a headless run, e.g. 100x30.
    #[arg(long, value_name = "WxH", default_value = "100x30")]
    pub size: String,
    /// Where a headless run writes its final screen (standard output if omitted).
    #[arg(long, value_name = "OUT.txt")]
    pub screen_out: Option<PathBuf>,
    /// Select knobs and methods by clicking, move the knob selection with the wheel (the
    /// terminal's own text selection then needs Shift in most terminals).
    #[arg(long)]
    pub mouse: bool,
}

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Data set (.mat or .csv); the embedded data set if omitted.
    pub data: Option<PathBuf>,
    /// Repetitions of each measurement (the median is reported).
    #[arg(long, default_value_t = 5)]
    pub repeat: usize,
    /// Time the robot of this description instead of the axis: a 20 s experiment simulated
    /// (with the noise of `--noise`), then each method on it and all of them together.
    #[arg(long, value_name = "FILE.toml", conflicts_with = "data")]
    pub robot: Option<PathBuf>,
    /// The robot experiment's noise (see `idim simulate --help`).
    #[arg(long, value_name = "SPEC", value_parser = noise_spec, default_value = "encoder=5e-8,ar1=0.2@0.95", requires = "robot")]
    pub noise: Noise,
    #[command(flatten)]
    pub flags: IdentifyFlags,
}

#[cfg(feature = "tui")]
impl TuiArgs {
    /// The interface's start options.
    pub fn options(&self) -> idim::tui::Options {
        idim::tui::Options {
            settings: self.flags.raw.clone(),
            config: self.flags.config.clone(),
            theme: self.theme.clone(),
            ascii: self.ascii || !utf8_locale(),
            script: self.script.clone(),
            size: self.size.clone(),
            screen_out: self.screen_out.clone(),
            mouse: self.mouse,
            methods: methods_of(&self.method),
        }
    }
}

/// False when the locale says the terminal cannot draw Unicode (LANG=C, POSIX or a
/// non-UTF-8 charset); an unset locale counts as UTF-8, as most terminals are.
#[cfg(feature = "tui")]
pub fn utf8_locale() -> bool {
    let locale = ["LC_ALL", "LC_CTYPE", "LANG"]
        .iter()
        .find_map(|v| std::env::var(v).ok().filter(|s| !s.is_empty()));
    match locale {
        None => true,
        Some(l) => {
            let l = l.to_ascii_lowercase();
            l.contains("utf-8") || l.contains("utf8")
        }
    }
}
