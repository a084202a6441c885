"""The ``elbowsim`` console command: argparse subcommands that other modules can add to.

Add a subcommand with ``add_subcommand(name, help, configure, run)``: ``configure`` receives the
subcommand's ``argparse.ArgumentParser`` to declare its options, ``run`` receives the parsed
namespace and returns the exit status. Registration must happen before ``build_parser()`` runs
(register at import time in this module, or import the registering module in
``_register_builtin_subcommands``). A subcommand defined in a module with heavy imports is registered
by the module's name instead (``add_module_subcommand``): its ``add_arguments`` and ``run`` are imported
only when that subcommand is the one run, so ``elbowsim inspect`` or ``elbowsim --help`` does not pay
for ``simulate-demo``'s SciPy signal import (about 1.2 s of CPU).
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from elbowsim import __version__
from elbowsim.io.device import SHIMMER_CLOCK_HZ

Configure = Callable[[argparse.ArgumentParser], None]
Run = Callable[[argparse.Namespace], int]


@dataclass(frozen=True)
class Subcommand:
    help: str
    functions: Callable[[], tuple[Configure, Run]]  # its options and action (importing their module, if by name)
    by_module: bool = False


SUBCOMMANDS: dict[str, Subcommand] = {}


def _register(name: str, command: Subcommand) -> None:
    if name in SUBCOMMANDS:
        raise ValueError(f"elbowsim subcommand {name!r} is already registered")
    SUBCOMMANDS[name] = command


def add_subcommand(name: str, help: str, configure: Configure, run: Run) -> None:
    """Register ``elbowsim NAME``; a name may be registered once."""
    _register(name, Subcommand(help, lambda: (configure, run)))


def add_module_subcommand(name: str, help: str, module: str) -> None:
    """Register ``elbowsim NAME`` whose options and action are ``module``'s ``add_arguments`` and ``run``,
    imported only when the subcommand is configured."""

    def functions() -> tuple[Configure, Run]:
        loaded = importlib.import_module(module)
        return loaded.add_arguments, loaded.run

    _register(name, Subcommand(help, functions, by_module=True))


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The top-level parser with every registered subcommand. With ``only``, a subcommand registered by
    module name is given its options only if it is the one named (the others are listed, unconfigured)."""
    _register_builtin_subcommands()
    parser = argparse.ArgumentParser(
        prog="elbowsim",
        description="Shimmer3 EMG versus static-optimisation predictions of elbow muscle load sharing.",
    )
    parser.add_argument("--version", action="version", version=f"elbowsim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, command in SUBCOMMANDS.items():
        child = sub.add_parser(name, help=command.help, description=command.help)
        if command.by_module and only is not None and name != only:
            continue
        configure, run = command.functions()
        configure(child)
        child.set_defaults(_run=run)
    return parser


def _command_named(argv: Sequence[str]) -> str:
    """The subcommand that ``argv`` runs: its first word that is not an option (the top-level options,
    ``--help`` and ``--version``, take no value); "" if none."""
    return next((word for word in argv if not word.startswith("-")), "")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``elbowsim`` console script; returns the exit status."""
    words = list(argv) if argv is not None else sys.argv[1:]
    parser = build_parser(only=_command_named(words))
    args = parser.parse_args(words)
    return int(args._run(args))


# ---------------------------------------------------------------------------------------------
# elbowsim inspect


def _configure_inspect(parser: argparse.ArgumentParser) -> None:
    from elbowsim.io.formats import FORMATS

    parser.add_argument("files", nargs="+", metavar="FILE",
                        help="recordings: Shimmer CSV exports (.csv, .csv.gz), Noraxon MR3 .mat, C3D, or tables")
    parser.add_argument(
        "--format",
        choices=("auto", *FORMATS),
        default="auto",
        help="the files' format (cohorts.<c>.format); auto: .c3d is C3D, a --layout means a table, .mat a "
        "Noraxon MR3 export, anything else a Shimmer export",
    )
    parser.add_argument(
        "--layout",
        default=None,
        metavar="YAML",
        help="a YAML file holding a table's layout (the keys of cohorts.<c>.layout); implies --format table",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON list instead of text blocks")
    parser.add_argument(
        "--gain",
        type=float,
        default=None,
        help="ExG gain to convert UNCAL counts to mV (1, 2, 3, 4, 6, 8 or 12)",
    )
    parser.add_argument(
        "--rate", type=float, default=None, metavar="HZ", help="refuse files not sampled at this rate"
    )
    parser.add_argument(
        "--require",
        action="append",
        default=[],
        metavar="CHANNEL",
        help="a channel stem the file must have (e.g. EMG_CH1_24BIT); repeat for several",
    )


_MAX_GAPS_SHOWN = 10


def format_report(report: dict[str, Any]) -> str:
    """The human-readable block ``elbowsim inspect`` prints for one describe() report."""
    status = "OK" if report["ok"] else "UNUSABLE"
    lines = [f"{report['file']}: {status}"]

    def row(label: str, text: str) -> None:
        lines.append(f"  {label:<14} {text}")

    shimmer = report.get("format", "shimmer") == "shimmer"
    if report["variant"] is not None and not shimmer:
        row("format", report["variant"])
        if report["device"]:
            row("device", report["device"])
    if report["variant"] is not None and shimmer:
        row(
            "variant",
            f"{report['variant']} ({report['delimiter']}-delimited; timestamps {report['timestamp_column']})",
        )
        row("device", report["device"] or "(no device prefix)")
    if report["ok"]:
        rate = report["sampling_rate_hz"]
        clock = (f" ({SHIMMER_CLOCK_HZ:g}/{round(SHIMMER_CLOCK_HZ / rate)})" if shimmer
                 else " (as declared, checked against the time column if any)" if report["variant"] == "table"
                 else " (declared by the file)")
        row("sampling rate", f"{rate:.6g} Hz{clock}")
        row("samples", f"{report['n_samples']} ({report['duration_s']:.3f} s)")
        row("start time", report["start_time"] or ("unknown (the clock counts from power-on)" if shimmer
                                                   else "unknown (not in the file)"))
    for i, channel in enumerate(report["channels"]):
        converted = not channel["calibrated"] and channel["unit"] != channel.get("source_unit", channel["unit"])
        kind = f"(file: {channel.get('source_unit')})" if not shimmer else "CAL" if channel["calibrated"] else (
            f"UNCAL ({channel.get('source_unit')} converted to {channel['unit']})" if converted else "UNCAL")
        row("channels" if i == 0 else "", f"{channel['name']:<24} {channel['unit']:<10} {kind}")
    if report["ok"]:
        gaps = report["gaps"]
        if not gaps:
            row("gaps", "none")
        for i, gap in enumerate(gaps[:_MAX_GAPS_SHOWN]):
            row(
                "gaps" if i == 0 else "",
                f"after sample {gap['after_sample']} (t = {gap['time_s']:.3f} s): "
                f"{gap['missing_samples']} missing sample(s)",
            )
        if len(gaps) > _MAX_GAPS_SHOWN:
            row("", f"... and {len(gaps) - _MAX_GAPS_SHOWN} more")
    for i, warning in enumerate(report["warnings"]):
        row("warnings" if i == 0 else "", warning)
    if report["problems"]:
        for i, problem in enumerate(report["problems"]):
            row("problems" if i == 0 else "", problem)
    else:
        row("problems", "none")
    return "\n".join(lines)


def _run_inspect(args: argparse.Namespace) -> int:
    from elbowsim.io.formats import describe_file, guess_format

    layout = None
    if args.layout is not None:
        import yaml

        from elbowsim.io.schema import schema_node, schema_problems

        layout = yaml.safe_load(Path(args.layout).read_text()) or {}
        problems = schema_problems(layout, schema_node("cohorts.*.layout"))
        if problems:
            sys.stderr.write(f"{args.layout}: not a valid layout: "
                             + "; ".join(f"{'.'.join(map(str, p.path)) or 'layout'}: {p.message}" for p in problems)
                             + "\n")
            return 2
    reports = [
        describe_file(f, args.format if args.format != "auto" else guess_format(f, layout is not None), layout,
                      gain=args.gain, required_channels=tuple(args.require), expected_rate_hz=args.rate)
        for f in args.files
    ]
    if args.json:
        json.dump(reports, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        sys.stdout.write("\n\n".join(format_report(r) for r in reports) + "\n")
    return 0 if all(r["ok"] for r in reports) else 1


# ---------------------------------------------------------------------------------------------
# elbowsim export-osim


def _configure_export_osim(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("out", type=Path, help="the .osim file to write")
    parser.add_argument("--config", type=Path, default=Path("config/config.yaml"),
                        help="the configuration whose model section is written (default config/config.yaml)")
    parser.add_argument("--configfile", type=Path, action="append", default=[], metavar="FILE",
                        help="a scenario merged over --config, as snakemake --configfile merges (repeatable)")
    parser.add_argument("--body-mass-kg", type=float, required=True, help="body mass (kg) the segment is scaled to")
    parser.add_argument("--height-m", type=float, required=True, help="height (m) the segment is scaled to")


def _run_export_osim(args: argparse.Namespace) -> int:
    from elbowsim.config import ConfigError, load_config_files, validate_config
    from elbowsim.model.opensim_export import COORDINATE, export_osim
    from elbowsim.model.settings import ModelConfigError, ModelSettings

    # Relative paths in a configuration (the geometry table) are the repository's: config/ sits in it.
    base = args.config.resolve().parent.parent if args.config.parent.name == "config" else Path.cwd()
    try:
        config = validate_config(load_config_files([args.config, *args.configfile]))
        settings = ModelSettings.from_config(config["model"], base_dir=base)
        heads = export_osim(settings, args.body_mass_kg, args.height_m, args.out)
    except (ConfigError, ModelConfigError, ValueError) as error:
        sys.stderr.write(f"elbowsim export-osim: {error}\n")
        return 2
    sys.stdout.write(f"wrote {args.out}: coordinate {COORDINATE}, {len(heads)} heads "
                     f"({', '.join(h.head for h in heads)}), scaled to {args.body_mass_kg:g} kg and "
                     f"{args.height_m:g} m\n")
    return 0


# ---------------------------------------------------------------------------------------------
# elbowsim check-config


def _configure_check_config(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", type=Path, default=Path("config/config.yaml"),
                        help="the configuration to check (default config/config.yaml)")
    parser.add_argument("--configfile", type=Path, action="append", default=[], metavar="FILE",
                        help="a scenario merged over --config, as snakemake --configfile merges (repeatable)")


def _run_check_config(args: argparse.Namespace) -> int:
    """The configuration and the sheets of the cohorts it runs, checked as the workflow checks them at its
    start, with relative paths taken from the working directory (run it where you run snakemake)."""
    from elbowsim.config import ConfigError, load_config_files, validate_config
    from elbowsim.io.sheets import SheetError, read_cohort_sheets

    files = [args.config, *args.configfile]
    try:
        config = validate_config(load_config_files(files), base_dir=Path.cwd())
    except ConfigError as error:
        sys.stderr.write(f"elbowsim check-config: {error}\n")
        return 2
    names = list(config["run_cohorts"] or config["cohorts"])
    counts = []
    for name in names:
        try:
            people, trials = read_cohort_sheets(config["cohorts"][name])
        except SheetError as error:
            sys.stderr.write(f"elbowsim check-config: cohort {name!r}: {error}\n")
            return 2
        counts.append(f"{name} ({len(people)} participants, {len(trials)} trials)")
    sys.stdout.write(f"{' + '.join(map(str, files))}: OK; cohorts run: {', '.join(counts)}\n")
    return 0


def _register_builtin_subcommands() -> None:
    if "inspect" not in SUBCOMMANDS:
        add_subcommand(
            "inspect",
            "check recordings before adding them to a cohort: format, device, channels, rate, gaps, problems",
            _configure_inspect,
            _run_inspect,
        )
    if "geometry-table" not in SUBCOMMANDS:
        add_module_subcommand(
            "geometry-table",
            "write a geometry table (moment arm and musculotendon length per head and angle) from an OpenSim model",
            "elbowsim.model.geometry_export",
        )
    if "export-osim" not in SUBCOMMANDS:
        add_subcommand(
            "export-osim",
            "write the configured elbow model as an OpenSim model (.osim) to open in the OpenSim GUI or tools",
            _configure_export_osim,
            _run_export_osim,
        )
    if "simulate-known-answer" not in SUBCOMMANDS:
        add_module_subcommand(
            "simulate-known-answer",
            "write a SYNTHETIC cohort whose EMG is one Hill-Langmuir criterion's prediction (k, delay, gains)",
            "elbowsim.known_answer",
        )
    if "check-config" not in SUBCOMMANDS:
        add_subcommand(
            "check-config",
            "check a configuration and its cohorts' sheets as the workflow does at its start (from the folder "
            "snakemake runs in)",
            _configure_check_config,
            _run_check_config,
        )
    # elbowsim simulate-demo (defined in elbowsim.synthetic.demo)
    if "simulate-demo" not in SUBCOMMANDS:
        add_module_subcommand(
            "simulate-demo",
            "write the SYNTHETIC demo cohort (Shimmer3 exports + ground truth) from a seed",
            "elbowsim.synthetic.demo",
        )


if __name__ == "__main__":
    raise SystemExit(main())
