"""Command line of marl_ik_cpp.

  python -m marl_ik_cpp demo
  python -m marl_ik_cpp reproduce [--quick] [--out DIR] [--backend threads|ray] [--ray-address ADDR]
                                  [--threads N] [--quiet] [--seed S] [--resume]
  python -m marl_ik_cpp experiment grid|sweep|repeat|ablation [options] [--resume]
  python -m marl_ik_cpp experiment miscalibration [--quick] [--out DIR] [options] [--resume]
  python -m marl_ik_cpp plot RESULTS

Bad arguments, and the errors of the solver (a missing URDF, an unknown link, a
bad config value, a malformed target file), print "error: <message>" and exit
with code 2. The result files are written as the rows come in: after Ctrl-C
(exit code 130) or a crash, the same command with --resume carries on.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path

import numpy as np

from . import Robot, Solver, SolverConfig, __version__
from .experiment.arguments import positive_int


# --------------------------------------------------------------------------- demo


def _demo(args: argparse.Namespace) -> int:
    cases = [
        ("planar", Robot.planar(n_joints=6, length=1.0), SolverConfig.paper_planar(),
         Robot.planar(n_joints=6, length=1.0).fk([0.4, -0.3, 0.5, 0.2, -0.6, 0.3])),
        ("baxter", Robot.baxter_left_arm(), SolverConfig.paper_baxter(),
         Robot.baxter_left_arm().fk([0.3, -0.4, 0.2, 1.0, 0.1, 0.5, 0.0])),
    ]
    for name, robot, config, target in cases:
        res = Solver(robot, config).solve(target, seed=args.seed)
        print(f"{name}: target {np.round(target, 4)} m")
        print(f"  status {res.status.name}, error {res.error * 1000:.2f} mm, "
              f"{res.episodes} episodes, {res.actions} actions")
        print(f"  q = {np.round(res.q, 4)} rad")
    return 0


# --------------------------------------------------------------------------- run options


def _setting(text: str) -> tuple[str, str]:
    """--set KEY=VALUE: the text goes to SolverConfig.set_from_text, as marl_ik's --set does."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    return key.strip(), value


def _add_run_options(p: argparse.ArgumentParser, *, out_default: str = "results") -> None:
    p.add_argument("--out", default=out_default, metavar="DIR", help=f"output directory (default: {out_default})")
    p.add_argument("--backend", choices=("threads", "ray"), default="threads",
                   help="threads (default: C++ thread pool) or ray (Ray tasks)")
    p.add_argument("--ray-address", metavar="ADDR", default=None,
                   help="address of an existing Ray cluster (e.g. auto, or ray://HOST:10001); "
                        "default: start a local cluster")
    p.add_argument("--threads", type=positive_int, default=None, metavar="N",
                   help="threads (or local Ray CPUs); default: all cores")
    p.add_argument("--seed", type=int, default=0, help="base seed (default 0)")
    p.add_argument("--quiet", action="store_true", help="no progress bars, no summary lines")
    p.add_argument("--resume", action="store_true",
                   help="carry on an interrupted run in --out: keep the rows already written (after checking "
                        "that they belong to this experiment), solve the rest; the files end up as an "
                        "uninterrupted run's")


def _check_run_options(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    if args.ray_address and args.backend != "ray":
        parser.error("--ray-address needs --backend ray")
    if args.seed < 0:
        parser.error(f"--seed must be >= 0, got {args.seed}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        parser.error(f"--out {args.out!r} exists and is not a directory")
    if args.backend == "ray" and importlib.util.find_spec("ray") is None:  # the ray extra
        parser.error("--backend ray needs Ray: pip install 'marl_ik_cpp[ray]'")


def _say(args, text: str) -> None:
    if not args.quiet:
        print(text, flush=True)


# --------------------------------------------------------------------------- reproduce


def _reproduce(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from .reproduce import reproduce

    _check_run_options(parser, args)
    reproduce(args.out, quick=args.quick, backend=args.backend, threads=args.threads, ray_address=args.ray_address,
              seed=args.seed, resume=args.resume, progress=False if args.quiet else None,
              say=None if args.quiet else lambda text: print(text, flush=True))
    return 0


# --------------------------------------------------------------------------- experiment


def _robot_and_config(args):
    """The robot spec and config of --robot, --base-link, --tip-link, --joints, --length, --lock and --set:
    the core's robot spec, SolverConfig.for_robot, then each --set in order (checked as a whole at the end)."""
    import logging

    from .specs import robot_from_spec, robot_spec

    if args.verbose:  # the warnings of URDF loading (urdfdom, kdl_parser) on stderr
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("%(name)s: %(levelname)s: %(message)s"))
        logging.getLogger("marl_ik_cpp").addHandler(handler)
    try:
        spec = robot_spec(args.robot, base_link=args.base_link, tip_link=args.tip_link, n_joints=args.joints,
                          length=args.length, locked=args.lock)
        robot = robot_from_spec(spec)
    except (ValueError, RuntimeError, FileNotFoundError) as e:
        raise ValueError(f"--robot: {e}") from None  # main prints "error: ..." and exits 2
    cfg = SolverConfig.for_robot(robot)
    for key, value in args.set:
        try:
            cfg.set_from_text(key, value)
        except ValueError as e:
            raise ValueError(f"--set {key}={value}: {e}") from None
    try:
        cfg.validate()
    except ValueError as e:
        raise ValueError(f"--set: {e}") from None
    return spec, cfg


def _targets_arg(parser, args, spec):
    from .specs import robot_from_spec
    from .targets import load_targets, planar_workspace, random_reachable

    text = args.targets
    if text is None:
        return None
    if text == "workspace":
        if spec["kind"] != "planar":
            parser.error("--targets workspace is only for planar robots; use random:N or a file")
        return planar_workspace(args.n or 142, length=float(spec.get("length", 1.0)))
    if text.startswith("random:"):
        try:
            n = int(text.split(":", 1)[1])
        except ValueError:
            parser.error(f"--targets random:N needs an integer N, got {text!r}")
        if n < 1:
            parser.error(f"--targets random:N needs N >= 1, got {n}")
        return random_reachable(robot_from_spec(spec), n, seed=args.seed)
    try:
        targets = load_targets(text)  # the core's reader, the same as marl_ik sweep --targets
    except (ValueError, FileNotFoundError, OSError) as e:
        raise ValueError(f"--targets: {e}") from None
    if targets.shape[1] == 7:
        raise ValueError(f"--targets: {text} holds poses (x,y,z,qw,qx,qy,qz); the experiments take positions. "
                         f"Solve poses with 'marl_ik sweep --targets {text}' or Solver.solve_many("
                         f"marl_ik_cpp.targets.poses_from_rows(load_targets(path)))")
    return targets


class _Cli:
    """What an experiment's command gets from the command line (see registry.Command)."""

    def __init__(self, args: argparse.Namespace, parser: argparse.ArgumentParser) -> None:
        from .experiment import RunOptions

        self.args, self.parser = args, parser
        # no rows kept: the rows go to the files as they come, memory does not grow with the targets
        self.options = RunOptions(args.backend, args.threads, args.ray_address, False if args.quiet else None,
                                  Path(args.out), args.resume, keep_rows=False)

    def say(self, text: str) -> None:
        _say(self.args, text)

    def error(self, text: str):
        self.parser.error(text)

    def robot_and_config(self):
        return _robot_and_config(self.args)

    def targets(self, spec):
        return _targets_arg(self.parser, self.args, spec)


def _experiment(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    _check_run_options(parser, args)
    try:
        r = args.command_record.run(args, _Cli(args, parser))
    finally:
        if args.backend == "ray":
            from . import backends

            backends.ray_shutdown()
    for line in args.command_record.lines(r, args):
        _say(args, line)
    return 0


def _add_robot_options(e: argparse.ArgumentParser) -> None:
    e.add_argument("--robot", default="planar",
                   help="planar[:N[:LENGTH]], baxter, continuum:PRESET, perturbed:E:SEED:ROBOT, or a URDF "
                        "file (default: planar); the same spellings as marl_ik --robot (marl_ik --help lists "
                        "them)")
    e.add_argument("--base-link", "--base", dest="base_link", default=None, metavar="LINK",
                   help="base link of a URDF robot")
    e.add_argument("--tip-link", "--tip", dest="tip_link", default=None, metavar="LINK",
                   help="tip link of a URDF robot")
    e.add_argument("--joints", type=int, default=None, metavar="N", help="planar only: as planar:N")
    e.add_argument("--length", type=float, default=None, metavar="L", help="planar only: as planar:N:L [m]")
    e.add_argument("--lock", action="append", default=[], metavar="JOINT",
                   help="hold JOINT at its rest value; repeatable; adds to the robot's own locks")
    e.add_argument("--set", action="append", type=_setting, default=[], metavar="KEY=VALUE",
                   help="set a SolverConfig field as marl_ik --set does, e.g. --set alpha=0.05 "
                        "--set tiles=40,24,1 --set trace_mode=accumulating; applied in order to "
                        "SolverConfig.for_robot(robot)")
    e.add_argument("--verbose", action="store_true",
                   help="print the warnings of URDF loading (urdfdom, kdl_parser) on stderr")


def _add_experiment_commands(esub) -> None:
    """One sub-command per command that a registered experiment declares, in their order."""
    from .experiment import registry

    for experiment in registry.experiments():
        for command in experiment.commands:
            e = esub.add_parser(command.name, help=command.help, description=command.help)
            if command.robot:
                _add_robot_options(e)
            command.arguments(e)
            _add_run_options(e)
            e.set_defaults(run=_experiment, subparser=e, command_record=command)


# --------------------------------------------------------------------------- plot


def _plot(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from . import report
    from .experiment import OutputDir

    src = Path(args.results)
    if not src.is_dir():
        parser.error(f"RESULTS {args.results!r} is not a directory")
    if not any(src.glob("*.json")):
        parser.error(f"RESULTS {args.results!r} holds no result .json file (run reproduce or experiment first)")
    try:
        from . import plots
    except ImportError as e:
        parser.error(f"plot: {e}")
    with OutputDir(src, run="plot") as out:
        out.claim(["report.md"])
        figs = plots.make_all(src, claim=lambda p: out.claim([Path(p).name]))
        path = report.write_report(src)
    if not args.quiet:
        for f in figs:
            print(f)
        print(path)
    return 0


# --------------------------------------------------------------------------- main


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m marl_ik_cpp", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=__version__)
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="solve one planar and one Baxter target and print the results")
    demo.add_argument("--seed", type=int, default=1)
    demo.set_defaults(run=lambda a, p: _demo(a), subparser=demo)

    rep = sub.add_parser("reproduce", help="run every experiment of the paper, draw the figures, write report.md")
    rep.add_argument("--quick", action="store_true", help="smaller runs (under a minute)")
    _add_run_options(rep)
    rep.set_defaults(run=_reproduce, subparser=rep)

    exp = sub.add_parser("experiment", help="run one experiment")
    _add_experiment_commands(exp.add_subparsers(dest="which", required=True))

    plot = sub.add_parser("plot", help="draw the figures and report.md of a results directory")
    plot.add_argument("results", metavar="RESULTS", help="directory written by reproduce or experiment")
    plot.add_argument("--quiet", action="store_true")
    plot.set_defaults(run=_plot, subparser=plot)
    return parser


def _resume_hint(argv: list[str]) -> str:
    cmd = ["python -m marl_ik_cpp", *(a if a and all(c.isalnum() or c in "-_=.,:/+" for c in a) else repr(a)
                                      for a in argv)]
    if "--resume" not in argv:
        cmd.append("--resume")
    return " ".join(cmd)


def main(argv: list[str] | None = None) -> int:
    """Runs the command line; returns the exit code (0, 2 on an error, 130 on Ctrl-C)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(argv)
    try:
        return args.run(args, args.subparser)
    except KeyboardInterrupt:
        if args.command in ("reproduce", "experiment"):
            print(f"\ninterrupted: the rows done so far are kept in {args.out}; to carry on, run\n"
                  f"  {_resume_hint(argv)}", file=sys.stderr)
        else:
            print("\ninterrupted", file=sys.stderr)
        return 130
    except (ValueError, RuntimeError, OSError) as e:  # FileNotFoundError is an OSError
        print(f"error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
