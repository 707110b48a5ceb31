"""Time and peak memory of ``mdo-handling validate`` on large legitimate and hostile files.

Each file is generated into a temporary folder and validated by the CLI in its own process
(``mdo-handling validate FILE`` through ``python -c``), so the memory is
that process's maximum resident set size (``os.wait4``) and the time is its wall and CPU
time, import of the CLI included. The shapes:

* legitimate, about ``--mb`` MB each, that validate:

  - ``weight_sets``: a ``max_performance`` study naming that many trade-off weight sets
    (one mapping of four numbers per line) and selecting all of them;
  - ``market_brands``: a ``market_targets`` study listing every brand of a market file
    of that many brands (the market file holds most of the bytes);
  - ``comments``: the shipped ``brand_concepts`` study followed by comment lines;
  - ``description``: the same study with a free-text description of that size;
  - ``profiles``: the same study with ``--profiles`` extra profiles (each merged and
    validated, as every profile is);

* refused (exit 2):

  - ``duplicate_last``: a ``weight_sets`` study just under the size limit whose last line
    repeats a key (everything is parsed before the refusal: the largest refused file);
  - ``oversize``: a file over the size limit (refused before it is read);
  - ``billion_laughs``: 16 levels of nested aliases in 700 bytes.

Run: ``python benchmarks/bench_parse.py [--mb 10] [--profiles 2000] [--only NAME ...]``
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "studies"


def _shipped(name: str) -> str:
    """A shipped study with its referenced files made absolute (it is written elsewhere)."""
    text = (STUDIES / name).read_text(encoding="utf-8")
    for folder in ("market/", "published/", "vehicles/"):
        text = text.replace(f" {folder}", f" {STUDIES / folder}/")
    return text


def weight_sets(folder: Path, size: int, duplicate: bool = False) -> Path:
    """A max_performance study of ``size`` bytes of named weight sets."""
    line = "    set_{i}: {{sporty: 0.{d}, fun_to_drive: 0.1, comfort: 0.1, safety: 0.1}}\n"
    n = size // (len(line) + 10)
    sets = "".join(line.format(i=i, d=i % 10) for i in range(n))
    names = ", ".join(f"set_{i}" for i in range(n))
    text = _shipped("max_performance.yaml").replace(
        "  aspiration_percent: 500\n",
        f"  aspiration_percent: 500\n  weight_sets:\n{sets}  sets: [{names}]\n")
    text = text.replace("sets: [Sporty, Comfort]", "sets: [set_0, set_1]")
    if duplicate:
        text += "seed: 1\n"
    path = folder / ("duplicate_last.yaml" if duplicate else "weight_sets.yaml")
    path.write_text(text, encoding="utf-8")
    return path


def market_brands(folder: Path, size: int) -> Path:
    """A market_targets study of every brand of a market file of about ``size`` bytes."""
    line = "  Brand{i}: {{sporty: 4.{d}1, fun_to_drive: 4.63, comfort: 3.65, safety: 4.42}}\n"
    n = size // (len(line) + 12)
    market = folder / "market_brands_market.yaml"
    market.write_text(
        "schema_version: 1\nkind: market_data\nname: many brands\nreference_brand: Reference\n"
        "attributes: [sporty, fun_to_drive, comfort, safety]\nratings:\n"
        + "".join(line.format(i=i, d=i % 10) for i in range(n))
        + "  Reference: {sporty: 3.91, fun_to_drive: 4.25, comfort: 3.62, safety: 4.04}\n",
        encoding="utf-8")
    path = folder / "market_brands.yaml"
    path.write_text(
        "schema_version: 1\nkind: market_targets\nseed: 0\nmarket_targets:\n"
        f"  market: {market.name}\n  brands: [{', '.join(f'Brand{i}' for i in range(n))}]\n",
        encoding="utf-8")
    return path


def comments(folder: Path, size: int) -> Path:
    """The brand_concepts study followed by ``size`` bytes of comments."""
    line = "# a comment line of about eighty characters, " + "x" * 32 + "\n"
    path = folder / "comments.yaml"
    path.write_text(_shipped("brand_concepts.yaml") + line * (size // len(line)),
                    encoding="utf-8")
    return path


def description(folder: Path, size: int) -> Path:
    """The brand_concepts study with a description of ``size`` bytes."""
    words = "word " * (size // 5)
    path = folder / "description.yaml"
    path.write_text(_shipped("brand_concepts.yaml").replace(
        "description: >\n", f"description: >\n  {words}\n", 1), encoding="utf-8")
    return path


def profiles(folder: Path, count: int) -> Path:
    """The brand_concepts study with ``count`` extra profiles."""
    block = "  p{i}:\n    seed: {i}\n    design:\n      ga: {{pop_size: 8, max_generations: 3}}\n"
    path = folder / "profiles.yaml"
    path.write_text(_shipped("brand_concepts.yaml")
                    + "".join(block.format(i=i) for i in range(count)), encoding="utf-8")
    return path


def oversize(folder: Path, size: int) -> Path:
    """A file of ``size`` bytes (over the limit)."""
    path = folder / "oversize.yaml"
    with path.open("w", encoding="utf-8") as out:
        chunk = "# padding " + "x" * 69 + "\n"
        for _ in range(size // len(chunk) + 1):
            out.write(chunk)
    return path


def billion_laughs(folder: Path) -> Path:
    """16 levels of nested aliases (9 ** 16 nodes if expanded)."""
    lines = ["a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for i in range(1, 16):
        prev, cur = chr(96 + i), chr(97 + i)
        lines.append(f"{cur}: &{cur} [" + ", ".join([f"*{prev}"] * 9) + "]")
    path = folder / "billion_laughs.yaml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def measure(path: Path) -> tuple[int, float, float, float, str]:
    """Validate ``path`` in a new process: exit code, wall s, CPU s, max RSS MB, last line."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OPENMDAO_REPORTS": "0"}
    start = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-c", "import sys; from mdo_handling.cli import main; sys.exit(main())",
         "validate",
         str(path)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env, text=True)
    out = proc.stdout.read() if proc.stdout else ""
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - start
    proc.returncode = code = os.waitstatus_to_exitcode(status)
    last = out.strip().splitlines()[-1] if out.strip() else ""
    return (code, wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024,
            last)


def main() -> None:
    """Generate the files, validate each, print a table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mb", type=float, default=10.0, help="size of the legitimate files")
    parser.add_argument("--profiles", type=int, default=2000, help="extra profiles")
    parser.add_argument("--only", nargs="*", help="names of the shapes to run")
    args = parser.parse_args()
    from mdo_handling.documents import LIMITS

    size = int(args.mb * 1e6)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        makers = {
            "weight_sets": lambda: weight_sets(folder, size),
            "market_brands": lambda: market_brands(folder, size),
            "comments": lambda: comments(folder, size),
            "description": lambda: description(folder, size),
            "profiles": lambda: profiles(folder, args.profiles),
            "duplicate_last": lambda: weight_sets(folder, LIMITS.max_bytes - 2**20, True),
            "oversize": lambda: oversize(folder, LIMITS.max_bytes + 8 * 2**20),
            "billion_laughs": lambda: billion_laughs(folder),
        }
        print(f"{'shape':16} {'MB':>7} {'exit':>4} {'wall s':>7} {'CPU s':>6} "
              f"{'max RSS MB':>10}  last line")
        for name, make in makers.items():
            if args.only and name not in args.only:
                continue
            path = make()
            mb = sum(p.stat().st_size for p in folder.glob(f"{path.stem}*.yaml")) / 1e6
            code, wall, cpu, rss, last = measure(path)
            print(f"{name:16} {mb:7.2f} {code:4d} {wall:7.2f} {cpu:6.2f} {rss:10.0f}  "
                  f"{last[:90]}", flush=True)
            for p in folder.glob("*.yaml"):
                p.unlink()


if __name__ == "__main__":
    main()
