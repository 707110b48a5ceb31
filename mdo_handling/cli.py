"""Command-line interface: thin verbs over :mod:`mdo_handling.api`.

Exit codes: 0 success, 2 bad input (study file, unknown name, bad value, an ``--out`` that
would be corrupted), 1 a failed run, 130 interrupted (Ctrl-C), 143 terminated (SIGTERM),
141 stdout closed early (a broken pipe, ended quietly). Human-readable tables go to stdout
by default; ``--json`` prints one strict JSON object on stdout (non-finite numbers as
``null``). Messages go to stderr.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from mdo_handling import ATTRIBUTES, __version__, api, strict_json
from mdo_handling.atomic import write_atomic
from mdo_handling.parallel.execution import default_workers
from mdo_handling.parallel.mpi import world_rank
from mdo_handling.registry import PluginError
from mdo_handling.reporting.tables import text_table
from mdo_handling.runfolder import Terminated
from mdo_handling.schema import InputWarning
from mdo_handling.study import StudyError

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2
EXIT_INTERRUPTED, EXIT_BROKEN_PIPE, EXIT_TERMINATED = 130, 141, 143


class BadInputError(Exception):
    """A user error the CLI reports with exit code 2."""


def _emit(args: argparse.Namespace, payload: dict[str, Any], text: Callable[[], str]) -> None:
    if getattr(args, "json", False):
        sys.stdout.write(strict_json.dumps(payload, indent=2) + "\n")
    else:
        sys.stdout.write(text() + "\n")


def _cmd_validate(args: argparse.Namespace) -> int:
    study = api.validate_study(args.study, args.profile)
    message = (f"{args.study}: valid {study.kind} study (schema_version "
               f"{study.data['schema_version']})")
    print(message, file=sys.stderr)
    if args.json:
        _emit(args, {"file": str(study.file), "valid": True, "kind": study.kind,
                     "schema_version": study.data["schema_version"],
                     "profile": args.profile}, lambda: message)
    return EXIT_OK


def _cmd_schema(args: argparse.Namespace) -> int:
    text = json.dumps(api.json_schema(), indent=2)
    if args.out is not None:
        out = Path(args.out)
        if not args.out.strip() or out.is_dir():
            raise BadInputError(f"schema --out {args.out!r}: give a file name, not a folder")
        write_atomic(out, text + "\n")
        print(f"wrote {args.out}", file=sys.stderr)
    else:
        sys.stdout.write(text + "\n")
    return EXIT_OK


def _cmd_plugins(args: argparse.Namespace) -> int:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        found = api.list_plugins()
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)

    def text() -> str:
        parts = []
        for group, plugins in found["plugins"].items():
            rows = [(p["name"], p["distribution"], p["version"], p["value"]) for p in plugins]
            parts.append(f"{group} ({len(rows)})\n"
                         + text_table(["name", "distribution", "version", "object"], rows))
        return "\n\n".join(parts)

    _emit(args, found, text)
    return EXIT_OK


def _cmd_market(args: argparse.Namespace) -> int:
    file = Path(args.file)
    brands = args.brand or None
    reference = vehicle = None
    from mdo_handling.documents import read_yaml

    data, _ = read_yaml(file)
    if isinstance(data, dict) and data.get("kind") == "market_targets":
        study = api.load_study(file, args.profile)
        sec = study.section
        file = Path(sec["market"])
        brands = brands or sec["brands"] or None
        reference = sec["reference_metrics"] or None
        vehicle = sec["vehicle_metrics"] or None
    report = api.market_report(file, brands, reference, vehicle)

    def text() -> str:
        heads = ["brand", *ATTRIBUTES]
        ref = report["reference_attributes"]
        blocks = [
            "Reference vehicle attributes (Eq. 2; metrics normalized by the reference)\n"
            + text_table(["", *ATTRIBUTES], [["reference", *(ref[a] for a in ATTRIBUTES)]]),
        ]
        if "vehicle_attributes" in report:
            v = report["vehicle_attributes"]
            blocks.append("Vehicle attributes\n" + text_table(
                ["", *ATTRIBUTES], [["vehicle", *(v[a] for a in ATTRIBUTES)]]))
        for key, title, digits in (
            ("ratings", "Ratings (1-5)", 2),
            ("percent_difference", f"% difference from {report['reference_brand']}", 1),
            ("dna_weights", "Brand DNA weights", 3),
            ("desired_targets", "Desired attribute targets", 3),
        ):
            rows = [[b, *(d[key][a] for a in ATTRIBUTES)] for b, d in report["brands"].items()]
            blocks.append(f"{title}\n" + text_table(heads, rows, digits))
        if report["tradeoff_weights"]:
            rows = [[n, *(w[a] for a in ATTRIBUTES)] for n, w in report["tradeoff_weights"].items()]
            blocks.append("Trade-off weight sets\n" + text_table(["set", *ATTRIBUTES], rows, 2))
        return "\n\n".join(blocks)

    _emit(args, report, text)
    return EXIT_OK


def _run_summary(run_dir: Path) -> dict[str, Any]:
    """The ``--json`` object of ``run`` and ``report``: the folder, its state and files."""
    status = json.loads((run_dir / "status.json").read_text(encoding="utf-8"))
    files = sorted(str(p.relative_to(run_dir)) for p in run_dir.rglob("*")
                   if p.is_file() and not p.name.startswith("."))
    return {"run_dir": str(run_dir), "state": status.get("state"),
            "provenance": status.get("provenance"), "files": files}


def _cmd_run(args: argparse.Namespace) -> int:
    workers = default_workers() if args.workers is None else args.workers
    out = api.run_study(args.study, args.out, args.profile, args.seed, args.quiet,
                        resume=args.resume, force=args.force, workers=workers)
    if world_rank() != 0:  # under mpirun, rank 0 reports the run
        return EXIT_OK
    if not args.quiet:
        print(f"run folder: {out}", file=sys.stderr)
    if args.json:
        _emit(args, _run_summary(Path(out)), str)
    return EXIT_OK


def _cmd_n2(args: argparse.Namespace) -> int:
    out = api.write_study_n2(args.study, args.out, args.level, args.profile)
    print(f"wrote {out}", file=sys.stderr)
    if args.json:
        _emit(args, {"file": str(out), "level": args.level}, str)
    return EXIT_OK


def _cmd_report(args: argparse.Namespace) -> int:
    out = api.report_run(args.run_dir)
    state = _run_summary(Path(out))["state"]
    print(f"rebuilt report in {out}" if state == "finished" else
          f"wrote a partial report in {out} (the run is {state}; --resume continues it)",
          file=sys.stderr)
    if args.json:
        _emit(args, _run_summary(Path(out)), str)
    return EXIT_OK


def _parse_sets(items: list[str] | None) -> dict[str, float]:
    out: dict[str, float] = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise BadInputError(f"--set expects NAME=VALUE, got {item!r}")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise BadInputError(f"--set {name}: {value!r} is not a number") from None
    return out


def _reason(exc: Exception) -> str:
    """The model's reason without OpenMDAO's "'<path>' <class ...>: Error calling ..." prefix."""
    text = str(exc)
    marker = "infeasible design: "
    return text[text.index(marker) + len(marker):] if marker in text else text


def _cmd_metrics(args: argparse.Namespace) -> int:
    from components.vehicle_metrics.feasibility import InfeasibleDesignError

    try:
        report = api.vehicle_metrics(args.vehicle, _parse_sets(args.set), args.reference)
    except InfeasibleDesignError as exc:
        raise BadInputError(f"{args.vehicle}: infeasible design: {_reason(exc)}") from None

    def text() -> str:
        rows = [[k, d["units"] or "-", d["value"], d["reference"],
                 "" if d["table8"] is None else d["table8"]]
                for k, d in report["metrics"].items()]
        blocks = [f"{report['name'] or report['vehicle']} (reference: {report['reference']})",
                  text_table(["metric", "units", "value", "reference", "Table 8"], rows),
                  "Attributes (Eq. 2, metrics normalized by the reference)",
                  text_table(["", *ATTRIBUTES], [
                      ["vehicle", *(report["attributes"][a] for a in ATTRIBUTES)],
                      ["reference", *(report["reference_attributes"][a] for a in ATTRIBUTES)]]),
                  "Understeer gradient contributions (deg/G)",
                  text_table(["term", "deg/G"], [
                      [k.removeprefix("understeer_"), v]
                      for k, v in report["understeer_contributions"].items()])]
        return "\n\n".join(blocks)

    _emit(args, report, text)
    return EXIT_OK


def _cmd_step_steer(args: argparse.Namespace) -> int:
    from components.vehicle_metrics.feasibility import InfeasibleDesignError

    if not args.out.strip() or (Path(args.out).exists() and not Path(args.out).is_dir()):
        raise BadInputError(f"step-steer --out {args.out!r}: give a folder (it is created "
                            "if needed)")
    try:
        report = api.step_steer_report(args.vehicle, args.out, _parse_sets(args.set))
    except InfeasibleDesignError as exc:
        raise BadInputError(f"{args.vehicle}: infeasible design: {_reason(exc)}") from None
    print(f"wrote {report['csv']} and {report['figure']}", file=sys.stderr)
    _emit(args, report, lambda: text_table(
        ["response", "steady state", "overshoot %"],
        [[k, report["steady_state"][k], report["overshoot_percent"][k]]
         for k in report["overshoot_percent"]]))
    return EXIT_OK


# -- verbs in the FAST-OAD manner: init, variables, compare, check ---------------------------
def _cmd_init(args: argparse.Namespace) -> int:
    out = Path(args.out or f"{args.kind}.yaml")
    if out.exists() and not args.force:
        raise BadInputError(f"{out} exists; choose another --out or pass --force")
    path = api.write_study_template(args.kind, out)
    print(f"wrote {path} (check it: mdo-handling validate {path})", file=sys.stderr)
    if args.json:
        _emit(args, {"file": str(path), "kind": args.kind}, str)
    return EXIT_OK


def _cmd_variables(args: argparse.Namespace) -> int:
    listing = api.variable_catalogue()

    def bound(v: Any) -> Any:
        if v is None:
            return ""
        return ", ".join(f"{c:g}" for c in v) if isinstance(v, list) else float(v)

    def text() -> str:
        blocks = []
        for key, title in (("variables", "Level 1: subsystem variables (Tables 10, 22)"),
                           ("steering_systems", "Level 1: steering-system variables, per "
                            "steering type (vehicle file's steering section)"),
                           ("components", "Level 2: suspension hardpoints and bushings"),
                           ("metrics", "Metrics (Table 4)")):
            rows = [[e["name"], e["owner"], e["axle"] or "", e["units"],
                     bound(e["default"]) if isinstance(e["default"], list | int | float)
                     and not isinstance(e["default"], bool) else e["default"],
                     bound(e["lower"]), bound(e["upper"]), e["description"][:60]]
                    for e in listing[key]]
            blocks.append(f"{title} ({len(rows)})\n" + text_table(
                ["name", "owner", "axle", "units", "default", "lower", "upper",
                 "description"], rows, 4))
        return "\n\n".join(blocks)

    _emit(args, listing, text)
    return EXIT_OK


def _cmd_compare(args: argparse.Namespace) -> int:
    from mdo_handling.compare import comparison_markdown

    comparison = api.compare_runs(args.run_a, args.run_b)
    for w in comparison["warnings"]:
        print(f"warning: {w}", file=sys.stderr)
    if args.out:
        from mdo_handling.runfolder import write_atomic

        write_atomic(Path(args.out), comparison_markdown(comparison))
        print(f"wrote {args.out}", file=sys.stderr)

    def text() -> str:
        rows = [[r["design"], r["section"], r["name"], r["units"],
                 "n/a" if r["a"] is None else r["a"], "n/a" if r["b"] is None else r["b"],
                 "n/a" if r["change_percent"] is None else r["change_percent"]]
                for r in comparison["rows"]]
        return text_table(["design", "section", "name", "units", "A", "B", "% B vs A"],
                          rows, 4)

    _emit(args, comparison, text)
    return EXIT_OK


def _cmd_check(args: argparse.Namespace) -> int:
    report = api.check_study(args.study, args.profile)

    def text() -> str:
        if report["model"] is None:
            return f"{report['study']}: a {report['kind']} study builds no OpenMDAO model"
        head = (f"{report['study']}: {report['model']}; checks {', '.join(report['checks'])}"
                f"; {report['counts'] or 'no findings'}")
        rows = [[f["level"], f["where"], f["message"].strip()] for f in report["findings"]]
        return head + ("\n" + text_table(["level", "study name", "message"], rows)
                       if rows else "")

    _emit(args, report, text)
    return EXIT_OK


def _add_json(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def _study_verb(sub: Any, name: str, help_text: str, func: Callable[..., int]) -> None:
    """A verb on one study file with ``--profile`` and ``--json`` (validate, check)."""
    p = sub.add_parser(name, help=help_text)
    p.add_argument("study", help="study YAML file")
    p.add_argument("--profile", help="apply a named profile of the study first")
    _add_json(p)
    p.set_defaults(func=func)


def _add_new_verbs(sub: Any) -> None:
    """The verbs init, variables, compare and check."""
    from mdo_handling.study import KINDS, ensure_builtin_kinds

    ensure_builtin_kinds()
    p = sub.add_parser("init", help="write a commented study template of a kind")
    p.add_argument("kind", choices=sorted(KINDS), help="study kind")
    p.add_argument("--out", help="file to write (default: <kind>.yaml)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    _add_json(p)
    p.set_defaults(func=_cmd_init)

    p = sub.add_parser("variables", help="list the design variables, components and metrics")
    _add_json(p)
    p.set_defaults(func=_cmd_variables)

    p = sub.add_parser("compare", help="side-by-side of two run folders")
    p.add_argument("run_a", help="a finished run folder (A)")
    p.add_argument("run_b", help="a finished run folder (B)")
    p.add_argument("--out", help="also write the comparison as Markdown to this file")
    _add_json(p)
    p.set_defaults(func=_cmd_compare)

    _study_verb(sub, "check", "OpenMDAO configuration checks of a study's problem", _cmd_check)


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``mdo-handling``."""
    parser = argparse.ArgumentParser(
        prog="mdo-handling",
        description="Plugin-based MDO on OpenMDAO for the conceptual design of vehicle "
        "handling dynamics (market research -> targets -> subsystem and component design).",
    )
    parser.add_argument("--version", action="version", version=f"mdo-handling {__version__}")
    parser.add_argument("--reports", action="store_true",
                        help="let OpenMDAO write its automatic reports (off by default)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("run", help="run a study and write its run folder")
    p.add_argument("study", help="study YAML file")
    p.add_argument("--out", help="run folder (default: <study>_out next to the study)")
    p.add_argument("--profile", help="apply a named profile of the study (e.g. fast)")
    p.add_argument("--seed", type=int, help="override the study's seed")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="local worker processes computing the study's independent units "
                   "side by side (default: the number of cores, or $MDO_HANDLING_WORKERS; "
                   "1 runs serially; the same results for any N); under `mpirun -n K` the "
                   "K ranks are the workers")
    again = p.add_mutually_exclusive_group()
    again.add_argument("--resume", action="store_true",
                       help="continue the interrupted or failed run of this study in --out, "
                       "keeping the units it finished")
    again.add_argument("--force", action="store_true",
                       help="empty --out first when it holds a run of this study")
    _add_json(p)
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("report", help="rebuild tables, figures and report.md of a run folder")
    p.add_argument("run_dir", help="a finished run folder")
    _add_json(p)
    p.set_defaults(func=_cmd_report)

    p = sub.add_parser("n2", help="write the N2 diagram of a study's ATC model (HTML)")
    p.add_argument("study", help="study YAML file with a 'design' section")
    p.add_argument("--out", required=True, help="HTML file to write")
    p.add_argument("--level", type=int, help="open zoomed on this ATC level (1 or 2)")
    p.add_argument("--profile", help="apply a named profile of the study first")
    _add_json(p)
    p.set_defaults(func=_cmd_n2)

    _study_verb(sub, "validate", "check a study file without running it", _cmd_validate)

    p = sub.add_parser("schema", help="print the study-file JSON Schema (editor completion)")
    p.add_argument("--out", help="write to this file instead of stdout")
    p.set_defaults(func=_cmd_schema)

    p = sub.add_parser("plugins", help="list suspension types and metrics found")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_plugins)

    p = sub.add_parser("market", help="brand %% differences, DNA weights and desired targets")
    p.add_argument("file", help="market-data YAML, or a market_targets study")
    p.add_argument("--brand", action="append", help="report only this brand (repeatable)")
    p.add_argument("--profile", help="profile of a market_targets study")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_market)

    p = sub.add_parser("metrics", help="all handling metrics of a vehicle file, with attributes")
    p.add_argument("vehicle", help="vehicle YAML (e.g. studies/vehicles/rwd_coupe_reference.yaml)")
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="override a vehicle, subsystem or scenario value (file units)")
    p.add_argument("--reference", help="reference vehicle file (default: the vehicle's own)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_metrics)

    p = sub.add_parser("step-steer", help="step-steer histories (CSV) and plot of a vehicle")
    p.add_argument("vehicle", help="vehicle YAML")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="override a vehicle, subsystem or scenario value (file units)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_step_steer)
    _add_new_verbs(sub)
    return parser


def _terminate(signum: int, frame: Any) -> None:
    """SIGTERM: stop like Ctrl-C (the run folder is marked interrupted, files complete)."""
    raise Terminated(f"terminated by {signal.Signals(signum).name}")


def _quiet_stdout() -> None:
    """After a broken pipe: point stdout at /dev/null so the final flush is silent too."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):  # no real file descriptor (tests)
        pass


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; return the exit code."""
    from mdo_handling.provenance import set_command_line

    parser = build_parser()
    args = parser.parse_args(argv)
    set_command_line(["mdo-handling", *(sys.argv[1:] if argv is None else argv)])
    if args.reports:
        from mdo_handling.om_reports import enable

        enable()
    else:
        os.environ["OPENMDAO_REPORTS"] = "0"
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return EXIT_BAD_INPUT
    warnings.filterwarnings("default", category=InputWarning)
    show = warnings.showwarning

    def _show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, InputWarning):
            print(f"warning: {message}", file=sys.stderr)
        else:
            show(message, category, filename, lineno, file, line)

    warnings.showwarning = _show
    try:
        previous = signal.signal(signal.SIGTERM, _terminate)
    except ValueError:  # not the main thread: leave signals alone
        previous = None
    try:
        code = args.func(args)
        sys.stdout.flush()
        return code
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_BROKEN_PIPE
    except (StudyError, PluginError, BadInputError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyError as exc:
        print(f"error: {exc.args[0] if exc.args else exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt as exc:
        print(f"interrupted{f': {exc}' if str(exc) else ''}", file=sys.stderr)
        return EXIT_TERMINATED if isinstance(exc, Terminated) else EXIT_INTERRUPTED
    except Exception as exc:  # a failed run: say what, exit 1
        print(f"error: run failed: {type(exc).__name__}: {exc}", file=sys.stderr)
        return EXIT_FAILED
    finally:
        warnings.showwarning = show
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
