//! Subcommands. Each module defines its clap `Args` and a `run` function.

use clap::{Parser, Subcommand};

mod compare;
mod crosscheck;
mod export;
mod fit;
mod micro;
mod outputs;
mod prepare;
mod profile;
mod run;
mod solve;

/// Fiber orientation models for short-fiber composites: solve, fit to microscale data,
/// and couple to OpenFOAM.
///
/// Velocity gradient convention everywhere: L_ij = du_i/dx_j. The paper's simple shear
/// u2 = G x1 (flow along x2, gradient along x1) is L21 = G, i.e. `--shear-rate G` or
/// `--velocity-gradient '0,0,0;G,0,0;0,0,0'`.
#[derive(Parser)]
#[command(
    name = "foamfit",
    version,
    about,
    long_about = None,
    propagate_version = true,
    after_help = "Convention: L_ij = du_i/dx_j. The paper's simple shear u2 = G x1 (flow along x2, \
                  gradient along x1) is L21 = G: --shear-rate G or --velocity-gradient '0,0,0;G,0,0;0,0,0'.",
    args_override_self = true
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Integrate A(t) in a constant velocity gradient.
    Solve(solve::SolveArgs),
    /// Fit FT, RSC, ARD-RSC, MRD, iARD-RPR or pARD-RPR parameters to microscale orientation
    /// data.
    Fit(fit::FitArgs),
    /// Run the SPH bead-chain shear box (fibers in a sheared fluid) and write the A(t)
    /// series fit takes.
    Micro(micro::MicroArgs),
    /// Through-thickness A11, A22 of OpenFOAM cases or VTK results against CT profiles: MSE
    /// table and plots.
    Compare(compare::CompareArgs),
    /// A11, A22 along the flow path under the surface or in the midplane.
    Profile(profile::ProfileArgs),
    /// Write an OpenFOAM case: the simple-shear cuboid, the centre-gated disk, the compare
    /// slab or the injection-moulded plate.
    Prepare(prepare::PrepareArgs),
    /// Run an OpenFOAM case: blockMesh, the cell centres, the solver (decomposed with
    /// --np > 1); a plate case's sanity report.
    Run(run::RunArgs),
    /// Compare an OpenFOAM run's orientation with foamfit's integration of the same model.
    Crosscheck(crosscheck::CrosscheckArgs),
    /// Write a case's cells with A, its eigenvalues and principal direction as a VTK file.
    Export(export::ExportArgs),
}

/// The command line definition: negative numbers are values everywhere (`--time -1`,
/// `--surface-x3 -0.5`), validated by each command, not "unexpected argument '-1'".
fn command() -> clap::Command {
    fn negatives(cmd: clap::Command) -> clap::Command {
        let names: Vec<String> = cmd
            .get_subcommands()
            .map(|s| s.get_name().to_string())
            .collect();
        let mut cmd = cmd.allow_negative_numbers(true);
        for n in names {
            cmd = cmd.mut_subcommand(n, negatives);
        }
        cmd
    }
    use clap::CommandFactory;
    negatives(Cli::command())
}

/// A clap error as one line: the message, the items clap lists under it (the missing
/// arguments, the possible values), its tips and the usage line, without the blank lines
/// and the "For more information" footer.
pub(crate) fn clap_one_line(text: &str) -> String {
    let mut head = String::new();
    let mut items: Vec<String> = Vec::new();
    let mut tips: Vec<String> = Vec::new();
    let mut usage: Option<String> = None;
    for line in text.lines() {
        let t = line.trim();
        if t.is_empty() || t.starts_with("For more information") {
            continue;
        }
        if let Some(u) = t.strip_prefix("Usage:") {
            usage = Some(u.trim().to_string());
        } else if head.is_empty() {
            head = t.strip_prefix("error: ").unwrap_or(t).to_string();
        } else if let Some(u) = usage.as_mut() {
            // A usage of several lines (subcommands).
            u.push_str(" | ");
            u.push_str(t);
        } else if t.starts_with("tip:") {
            tips.push(t.to_string());
        } else {
            items.push(t.to_string());
        }
    }
    if head.is_empty() {
        head = "invalid arguments".into();
    }
    let mut out = head.trim_end_matches(':').to_string();
    if !items.is_empty() {
        out.push_str(": ");
        out.push_str(&items.join(", "));
    }
    for tip in tips {
        out.push_str("; ");
        out.push_str(&tip);
    }
    match usage {
        Some(u) => out.push_str(&format!(" (usage: {u}; see --help)")),
        None => out.push_str(" (see 'foamfit --help')"),
    }
    out
}

pub fn run() -> anyhow::Result<()> {
    use clap::FromArgMatches;
    let parsed = command()
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m));
    let cli = match parsed {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                e.exit();
            }
            anyhow::bail!("{}", clap_one_line(&e.render().to_string()));
        }
    };
    match cli.command {
        Command::Solve(args) => solve::run(args),
        Command::Fit(args) => fit::run(args),
        Command::Micro(args) => micro::run(args),
        Command::Compare(args) => compare::run(args),
        Command::Profile(args) => profile::run(args),
        Command::Prepare(args) => prepare::run(args),
        Command::Run(args) => run::run(args),
        Command::Crosscheck(args) => crosscheck::run(args),
        Command::Export(args) => export::run(args),
    }
}

/// Parses `N` comma-separated values of a flag (e.g. `--a0 1,0,0,0,0,0`, `--cells 8,10,10`).
/// Non-finite floats are refused by the callers that need finite values.
pub(crate) fn parse_list<T: std::str::FromStr, const N: usize>(
    s: &str,
    what: &str,
) -> anyhow::Result<[T; N]> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != N {
        anyhow::bail!(
            "{what}: expected {N} comma-separated values, got {} in '{}'",
            parts.len(),
            foamfit::numerics::limits::quote(s)
        );
    }
    let mut out = Vec::with_capacity(N);
    for (i, p) in parts.iter().enumerate() {
        let v = p.parse::<T>().map_err(|_| {
            anyhow::anyhow!(
                "{what}: '{}' (item {}) is not a number",
                foamfit::numerics::limits::quote(p),
                i + 1
            )
        })?;
        out.push(v);
    }
    out.try_into()
        .map_err(|_| anyhow::anyhow!("{what}: expected {N} values"))
}
