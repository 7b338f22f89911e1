//! `idim montecarlo plan`: the script that gives a Monte Carlo's shards to a scheduler
//! that exists (a Slurm job array, or GNU parallel on one machine), and the merge after.
//!
//! Why: a Monte Carlo of thousands of robot runs is hours on one machine; the shards
//! (`--shard K/N`, `--per-run`) already merge into the one big run's summary byte for byte,
//! so what is left is to start them where the cores are. idim builds no scheduler of its
//! own: it writes the script, with the user's Monte Carlo arguments checked now rather than
//! on the cluster, quoted for the shell, and the merge command with the same robot.

use anyhow::{Result, bail};
use clap::Parser as _;

use crate::cli::{Cli, Command, McScheduler, MonteCarloArgs};

/// What the script is for.
pub struct PlanRequest<'a> {
    pub shards: usize,
    pub scheduler: McScheduler,
    /// Cores per shard (Slurm's --cpus-per-task; GNU parallel's jobs are one a core).
    pub cpus: usize,
    /// The per-run files: `<prefix>-<K>.jsonl`, K zero-padded.
    pub prefix: &'a str,
    /// The idim the nodes run.
    pub idim: &'a str,
    /// The Monte Carlo's own arguments.
    pub args: &'a [String],
}

/// The arguments the plan sets itself.
const SET_BY_THE_PLAN: [&str; 4] = ["--shard", "--per-run", "--threads", "--regimes"];

/// The script of `request`, once its Monte Carlo arguments parse and every shard has runs
/// enough.
pub fn plan_script(request: &PlanRequest<'_>) -> Result<String> {
    let parsed = checked_args(request)?;
    let width = request.shards.to_string().len();
    let merge = merge_command(request, &parsed);
    Ok(match request.scheduler {
        McScheduler::Slurm => slurm_script(request, &run_words(request, 1), &merge, width),
        McScheduler::Parallel => parallel_script(request, &run_words(request, 2), &merge),
    })
}

/// `idim montecarlo ARGS…` quoted for `depth` shells: GNU parallel hands its command to a
/// shell of its own, so a word there is quoted once for the script and once for that one.
fn run_words(request: &PlanRequest<'_>, depth: usize) -> String {
    let quote = |word: &str| (0..depth).fold(word.to_string(), |w, _| shell_quoted(&w));
    std::iter::once(quote(request.idim))
        .chain(std::iter::once("montecarlo".to_string()))
        .chain(request.args.iter().map(|a| quote(a)))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The Monte Carlo arguments, parsed as `idim montecarlo` would with the last shard given:
/// an error names what the plan sets itself, or what clap or the shard's count refuse.
fn checked_args(request: &PlanRequest<'_>) -> Result<MonteCarloArgs> {
    if let Some(arg) = request.args.iter().find(|a| {
        SET_BY_THE_PLAN
            .iter()
            .any(|set| a.as_str() == *set || a.starts_with(&format!("{set}=")))
    }) {
        bail!(
            "montecarlo plan: {arg} is set by the plan (each shard's --shard, --per-run and --threads); leave it out"
        );
    }
    if request.shards < 2 {
        bail!(
            "montecarlo plan: --shards {}: expected at least 2",
            request.shards
        );
    }
    let last = format!("{0}/{0}", request.shards);
    let argv = ["idim", "montecarlo"]
        .into_iter()
        .map(String::from)
        .chain(request.args.iter().cloned())
        .chain(["--shard".to_string(), last]);
    let cli = Cli::try_parse_from(argv)
        .map_err(|e| anyhow::anyhow!("montecarlo plan: the Monte Carlo's arguments: {e}"))?;
    let Some(Command::Montecarlo(args)) = cli.command else {
        bail!("montecarlo plan: the arguments do not make a Monte Carlo");
    };
    if args.merge.is_some() {
        bail!("montecarlo plan: give the Monte Carlo's arguments, not a subcommand");
    }
    args.seeds()?;
    Ok(args)
}

/// `idim montecarlo merge` of the shards' files, with the robot when it is one's.
fn merge_command(request: &PlanRequest<'_>, args: &MonteCarloArgs) -> String {
    let robot = args
        .robot
        .as_ref()
        .map(|r| format!(" --robot {}", shell_quoted(&r.display().to_string())))
        .unwrap_or_default();
    format!(
        "{} montecarlo merge{robot} {}-*.jsonl",
        shell_quoted(request.idim),
        shell_quoted(request.prefix)
    )
}

fn slurm_script(request: &PlanRequest<'_>, run: &str, merge: &str, width: usize) -> String {
    let n = request.shards;
    format!(
        "#!/bin/sh\n\
         # A Slurm job array of {n} Monte Carlo shards, written by `idim montecarlo plan`.\n\
         # Submit it, then the merge once every shard is done:\n\
         #   job=$(sbatch --parsable THIS_FILE)\n\
         #   sbatch --dependency=afterok:$job --wrap \"{merge_escaped}\"\n\
         #SBATCH --job-name=idim-montecarlo\n\
         #SBATCH --array=1-{n}\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --output={prefix}-%a.log\n\
         set -eu\n\
         k=$(printf '%0{width}d' \"$SLURM_ARRAY_TASK_ID\")\n\
         {run} --shard \"$SLURM_ARRAY_TASK_ID/{n}\" --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" \\\n    --per-run {prefix_quoted}\"-$k.jsonl\" > /dev/null\n",
        merge_escaped = merge.replace('\\', "\\\\").replace('"', "\\\""),
        cpus = request.cpus,
        prefix = request.prefix,
        prefix_quoted = shell_quoted(request.prefix),
    )
}

fn parallel_script(request: &PlanRequest<'_>, run: &str, merge: &str) -> String {
    let n = request.shards;
    // GNU parallel puts each argument for {}: the shard, zero-padded by `seq -w` so that
    // the merge's glob lists the files in order (--shard reads 01 as 1).
    format!(
        "#!/bin/sh\n\
         # {n} Monte Carlo shards on this machine's cores with GNU parallel, written by\n\
         # `idim montecarlo plan`; the merge prints the one big run's summary.\n\
         set -eu\n\
         seq -w 1 {n} | parallel -j \"$(nproc)\" \\\n    {run} --shard {{}}/{n} --threads {cpus} \\\n    --per-run {prefix}-{{}}.jsonl '>' /dev/null\n\
         {merge}\n",
        cpus = request.cpus,
        prefix = shell_quoted(&shell_quoted(request.prefix)),
    )
}

/// `text` as one shell word: bare when it holds only safe characters, else single-quoted.
pub fn shell_quoted(text: &str) -> String {
    let safe = !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if safe {
        text.to_string()
    } else {
        format!("'{}'", text.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shell_words_are_quoted_only_when_they_must_be() {
        assert_eq!(shell_quoted("--runs"), "--runs");
        assert_eq!(shell_quoted("my robot.toml"), "'my robot.toml'");
        assert_eq!(shell_quoted("it's"), "'it'\\''s'");
        assert_eq!(shell_quoted(""), "''");
    }
}
