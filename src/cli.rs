//! Command-line arguments (clap). Raw flags are turned into [`RawSettings`] here and
//! validated once by the core.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::estimation::NoiseSchedule;
use crate::model::Friction;
use crate::result::Method;
use crate::settings::{DerivativeSource, Preset, RawSettings};
use crate::simulation::NoisePreset;
use crate::smoothing::SlopeAlignment;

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
    /// Identify the parameters of a data set with LS, IV and/or AIV.
    Identify(IdentifyArgs),
    /// Simulate a closed-loop experiment and write it as a data set.
    Simulate(SimulateArgs),
    /// Open the interactive interface.
    Tui(TuiArgs),
    /// Identify on one data set, validate on another (IDIM and simulation errors).
    Validate(ValidateArgs),
    /// Check the predicted standard deviations against a Monte Carlo of simulated experiments.
    Montecarlo(MonteCarloArgs),
    /// Time each stage of the pipeline on a data set (release builds).
    Bench(BenchArgs),
}

#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Data set the parameters are identified on.
    pub data: PathBuf,
    /// Data set they are validated on (e.g. DATA_EMPS_PULSES.mat).
    #[arg(long, value_name = "OTHER")]
    pub with: PathBuf,
    #[arg(long, value_enum, default_value = "all")]
    pub method: MethodChoice,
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
    /// Noise preset of the simulated experiments: none (exact), emps (5e-8 m encoder),
    /// paper (5e-6 m encoder + AR(1) 2 N force), white (5e-6 m + white 10 N force).
    #[arg(long, value_enum, default_value = "paper")]
    pub noise: NoisePreset,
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
    /// First seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (0: one per core). The result does not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Keep every run's record in this JSON-lines file (for `idim montecarlo merge`).
    #[arg(long, value_name = "FILE.jsonl")]
    pub per_run: Option<PathBuf>,
    #[command(flatten)]
    pub flags: IdentifyFlags,
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
}

#[derive(Debug, Subcommand)]
pub enum McCommand {
    /// Merge per-run files of shards into the summary one big run would give.
    Merge {
        /// Per-run JSON-lines files written with --per-run.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
}

/// Which methods to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodChoice {
    Ls,
    Iv,
    Aiv,
    All,
}

impl MethodChoice {
    /// The methods this choice names.
    pub fn methods(self) -> Vec<Method> {
        match self {
            MethodChoice::Ls => vec![Method::Ls],
            MethodChoice::Iv => vec![Method::Iv],
            MethodChoice::Aiv => vec![Method::Aiv],
            MethodChoice::All => Method::ALL.to_vec(),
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

/// The identification settings as flags (shared by `identify`, `tui` and `bench`).
#[derive(Debug, Clone, Default, Args)]
pub struct IdentifyFlags {
    /// Group of defaults: good = 60/40 Hz, poor = 180/120 Hz, benchmark = the EMPS script.
    #[arg(long, value_enum)]
    pub preset: Option<Preset>,
    /// Butterworth cut-off of the LS/IV derivatives, Hz.
    #[arg(long, value_name = "HZ")]
    pub fq: Option<f64>,
    /// Decimate cut-off, Hz (sets nd = round(0.8·fs/2/fp) unless --nd is given).
    #[arg(long, value_name = "HZ")]
    pub fp: Option<f64>,
    /// Decimation factor (sets fp = 0.8·fs/2/nd unless --fp is given).
    #[arg(long, value_name = "N")]
    pub nd: Option<usize>,
    /// Largest AR order searched by AIC (AIV).
    #[arg(long, value_name = "P")]
    pub max_ar: Option<usize>,
    /// Identify a constant offset force.
    #[arg(long, overrides_with = "no_offset")]
    pub offset: bool,
    /// Do not identify an offset (overrides a preset).
    #[arg(long)]
    pub no_offset: bool,
    /// Friction model.
    #[arg(long, value_enum)]
    pub friction: Option<Friction>,
    /// Derivative estimator for every method (default: Butterworth for LS/IV, IRWSM for AIV).
    #[arg(long, value_enum)]
    pub derivatives: Option<DerivativeSource>,
    /// Position gain kp, 1/s (default: from the file, else 160.18).
    #[arg(long, value_name = "X")]
    pub kp: Option<f64>,
    /// Velocity gain kv, V/(m/s) (default: from the file, else 243.45).
    #[arg(long, value_name = "X")]
    pub kv: Option<f64>,
    /// Drive gain, N/V (default: from the file, else 35.15).
    #[arg(long, value_name = "X")]
    pub gtau: Option<f64>,
    /// Controller output delay of the instrument simulation, samples (0 or 1).
    #[arg(long, value_name = "0|1")]
    pub delay: Option<usize>,
    /// Iteration cap of IV and AIV.
    #[arg(long, value_name = "N")]
    pub max_iter: Option<usize>,
    /// Starting estimate of IV/AIV, comma-separated in parameter order (default 100,0,0).
    #[arg(
        long,
        value_name = "M,Fv,Fc",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub theta0: Option<Vec<f64>>,
    /// When AIV identifies its noise model: every iteration (the paper) or once after IV.
    #[arg(long, value_enum)]
    pub noise_model: Option<NoiseSchedule>,
    /// Alignment of the IRW slopes.
    #[arg(long, value_enum)]
    pub alignment: Option<SlopeAlignment>,
    /// Requantise the measured position to a coarser encoder step, m (e.g. 5e-6).
    #[arg(long, value_name = "M")]
    pub requantise: Option<f64>,
    /// Autocorrelation lags in the whiteness diagnostics (default 50; Ljung–Box uses 20).
    #[arg(long, value_name = "K")]
    pub acf_lags: Option<usize>,
}

impl IdentifyFlags {
    /// The flags as raw settings (unset flags stay unset).
    pub fn raw(&self) -> RawSettings {
        RawSettings {
            preset: self.preset,
            fq: self.fq,
            fp: self.fp,
            nd: self.nd,
            max_ar: self.max_ar,
            offset: if self.offset {
                Some(true)
            } else if self.no_offset {
                Some(false)
            } else {
                None
            },
            friction: self.friction,
            derivatives: self.derivatives,
            kp: self.kp,
            kv: self.kv,
            gtau: self.gtau,
            delay: self.delay,
            max_iter: self.max_iter,
            theta0: self.theta0.clone(),
            noise_model: self.noise_model,
            alignment: self.alignment,
            encoder_step: self.requantise,
            acf_lags: self.acf_lags,
        }
    }
}

#[derive(Debug, Args)]
pub struct IdentifyArgs {
    /// Data set (.mat or .csv).
    pub data: PathBuf,
    /// Methods to run.
    #[arg(long, value_enum, default_value = "all")]
    pub method: MethodChoice,
    #[command(flatten)]
    pub flags: IdentifyFlags,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
}

/// Reference of a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Trajectory {
    /// The EMPS-like three-speed trapezoid, back and forth.
    Trapezoid,
}

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Output CSV file.
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,
    /// Replay the reference (and gains) of this data set, sample by sample.
    #[arg(long, value_name = "DATA", conflicts_with_all = ["trajectory", "duration"])]
    pub reference: Option<PathBuf>,
    /// Generated reference.
    #[arg(long, value_enum)]
    pub trajectory: Option<Trajectory>,
    /// Duration of a generated reference, s (default: four laps, 25.024 s).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// True parameters in model order (symmetric: M,Fv,Fc[,OF]; asymmetric: M,Fv+,Fc+,Fv-,Fc-).
    #[arg(
        long,
        value_name = "M,Fv,Fc[,OF]",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub params: Option<Vec<f64>>,
    /// Friction model of the plant.
    #[arg(long, value_enum, default_value = "symmetric")]
    pub friction: Friction,
    /// Controller output delay, samples (0 or 1).
    #[arg(long, default_value_t = 0)]
    pub delay: usize,
    /// Measurement noise preset.
    #[arg(long, value_enum, default_value = "none")]
    pub noise: NoisePreset,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Also write the true states q, qd, qdd.
    #[arg(long)]
    pub states: bool,
    /// Position gain, 1/s.
    #[arg(long)]
    pub kp: Option<f64>,
    /// Velocity gain, V/(m/s).
    #[arg(long)]
    pub kv: Option<f64>,
    /// Drive gain, N/V.
    #[arg(long)]
    pub gtau: Option<f64>,
    /// Coulomb regularisation ε of sign(q̇) ≈ tanh(q̇/ε), m/s (0: exact sign).
    #[arg(long, default_value_t = 1e-4)]
    pub coulomb_eps: f64,
}

#[derive(Debug, Clone, Default, Args)]
pub struct TuiArgs {
    /// Data set (.mat or .csv); the embedded synthetic data set if omitted.
    pub file: Option<PathBuf>,
    #[command(flatten)]
    pub flags: IdentifyFlags,
    /// Settings file (TOML); written by the interface's save key.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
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
}

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Data set (.mat or .csv); the embedded data set if omitted.
    pub data: Option<PathBuf>,
    /// Repetitions of each measurement (the median is reported).
    #[arg(long, default_value_t = 5)]
    pub repeat: usize,
    #[command(flatten)]
    pub flags: IdentifyFlags,
}
