//! The binaries' own command line: the arguments outside `--ros-args` (split off by
//! [`crate::args`]) parsed by a clap parser the binary declares, with one shared help section
//! on the ROS arguments and the environment, so no binary repeats it.
//!
//! Parsing happens before any DDS participant exists: `--help`, `--version` and a bad own
//! argument end the process without touching the network.

use clap::{CommandFactory, Parser};

/// The help text on what every node accepts besides its own arguments: the `--ros-args`
/// subset [`crate::args`] parses, and the environment the runtime reads.
pub const ROS_HELP: &str = "\
ROS arguments (after --ros-args, as rcl reads them; `--` closes the section):
  --params-file FILE               parameter file (`/**:` or `/ns/node:` sections with
                                   `ros__parameters:`); repeatable, later files win
  -p, --param [NODE:]NAME:=VALUE   parameter override, VALUE read as YAML; repeatable,
                                   wins over the files
  -r, --remap [NODE:]FROM:=TO      topic or service remapping; repeatable, first match wins
  -r __ns:=/NS                     the node's namespace
  -r __node:=NAME                  the node's name
  --log-level LEVEL                log filter (e.g. debug) when RUST_LOG is unset
Any other ROS argument is refused (exit code 2).

Environment:
  ROS_DOMAIN_ID   DDS domain, 0..=232 (default 0)
  RUST_LOG        log filter (tracing-subscriber syntax); overrides --log-level

Exit codes: 0 done, 2 bad command line or parameters, 1 any other failure.";

/// A binary without arguments of its own (only `--help`, `--version` and the ROS arguments).
#[derive(Debug, Clone, Copy, Default, Parser)]
#[command(version)]
pub struct NoArgs {}

/// The program name to show: the file name of `argv[0]`, else the node name.
fn program_name(argv0: Option<&str>, node: &str) -> String {
    argv0
        .and_then(|a| std::path::Path::new(a).file_name())
        .and_then(|f| f.to_str())
        .filter(|f| !f.is_empty())
        .unwrap_or(node)
        .to_string()
}

/// `A`'s clap command named `program`, its help extended by the node's name and
/// [`ROS_HELP`], its usage by `[--ros-args ...]`.
pub fn command_for<A: CommandFactory>(node: &str, program: &str) -> clap::Command {
    let mut cmd = A::command().name(program.to_string()).bin_name(program);
    if cmd.get_about().is_none() {
        cmd = cmd.about(format!("The folla node /{node}."));
    }
    let node_line =
        format!("ROS node: /{node} (default name; `-r __node:=NAME`, `-r __ns:=/NS` change it)");
    let after = match cmd.get_after_help() {
        Some(own) => format!("{own}\n\n{node_line}\n\n{ROS_HELP}"),
        None => format!("{node_line}\n\n{ROS_HELP}"),
    };
    let usage = cmd.render_usage().to_string();
    let usage = usage.strip_prefix("Usage: ").unwrap_or(&usage).trim_end();
    cmd.after_help(after)
        .override_usage(format!("{usage} [--ros-args ...]"))
}

/// Parses the binary's own arguments `user` (program name excluded) for node `node`;
/// `argv0` names the program in help and errors. A `clap::Error` is help, version or a
/// usage error: `print()` it and exit with its `exit_code()` (0 or 2).
pub fn parse_own_args<A: Parser>(
    node: &str,
    argv0: Option<&str>,
    user: &[String],
) -> Result<A, clap::Error> {
    let program = program_name(argv0, node);
    let mut matches = command_for::<A>(node, &program).try_get_matches_from(
        std::iter::once(program.as_str()).chain(user.iter().map(String::as_str)),
    )?;
    A::from_arg_matches_mut(&mut matches)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::error::ErrorKind;

    /// A probe with one option and one positional.
    #[derive(Debug, Parser)]
    #[command(version)]
    struct Probe {
        /// How long to stay up, s.
        secs: Option<f64>,
        /// The frame.
        #[arg(long, default_value = "map")]
        frame: String,
    }

    fn args(a: &[&str]) -> Vec<String> {
        a.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn own_arguments_are_parsed() {
        let p: Probe = parse_own_args(
            "probe",
            Some("/x/probe"),
            &args(&["2.5", "--frame", "odom"]),
        )
        .unwrap();
        assert_eq!((p.secs, p.frame.as_str()), (Some(2.5), "odom"));
        let p: Probe = parse_own_args("probe", None, &[]).unwrap();
        assert_eq!((p.secs, p.frame.as_str()), (None, "map"));
    }

    #[test]
    fn help_names_program_node_options_ros_arguments_and_environment() {
        let e = parse_own_args::<Probe>("probe", Some("/bin/params_probe"), &args(&["--help"]))
            .unwrap_err();
        assert_eq!(e.kind(), ErrorKind::DisplayHelp);
        assert_eq!(e.exit_code(), 0);
        let text = e.render().to_string();
        for needle in [
            "Usage: params_probe [OPTIONS] [SECS] [--ros-args ...]",
            "--frame <FRAME>",
            "How long to stay up",
            "ROS node: /probe",
            "--params-file FILE",
            "-p, --param",
            "-r, --remap",
            "__ns",
            "__node",
            "--log-level",
            "ROS_DOMAIN_ID",
            "RUST_LOG",
        ] {
            assert!(text.contains(needle), "`{needle}` missing in\n{text}");
        }
    }

    #[test]
    fn no_args_help_names_the_node() {
        let e = parse_own_args::<NoArgs>("global_planner", Some("folla_planner"), &args(&["-h"]))
            .unwrap_err();
        let text = e.render().to_string();
        assert!(text.contains("/global_planner"), "{text}");
        assert!(
            text.contains("Usage: folla_planner [--ros-args ...]"),
            "{text}"
        );
    }

    #[test]
    fn version_and_unknown_arguments() {
        let e = parse_own_args::<NoArgs>("n", Some("folla_x"), &args(&["--version"])).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::DisplayVersion);
        assert_eq!(e.exit_code(), 0);
        assert!(e.render().to_string().starts_with("folla_x "));
        let e = parse_own_args::<NoArgs>("n", None, &args(&["--bogus"])).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::UnknownArgument);
        assert_eq!(e.exit_code(), 2);
        let e = parse_own_args::<NoArgs>("n", None, &args(&["extra"])).unwrap_err();
        assert_eq!(e.exit_code(), 2);
    }
}
