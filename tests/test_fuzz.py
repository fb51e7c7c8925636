"""Property-based fuzz test of hostile input (issue 12): mutate the shipped scenarios and
sweeps (configs/*.yaml) and run the CLI on each mutant, as a user would:

* ``vtirun validate`` for a scenario, ``vtirun sweep --list`` for a sweep and ``vtirun
  bearer`` for the bearer study;
* mutations: values replaced by extremes (huge, tiny, negative, NaN/inf, wrong units, unit
  strings with huge exponents, very long strings and lists, deep nesting, NUL bytes, paths of
  devices, folders and system files), values scaled by powers of ten, keys deleted, renamed or
  duplicated, and the file's text itself mutated (alias bombs, nesting 10,000 deep, NUL and
  non-UTF-8 bytes, truncation, byte flips).

For every example: the exit code is 0, 1 or 2; no traceback; it finishes in time; nothing is
written next to the input; and a NaN or inf put into a number never validates (exit 0).

The CLI runs in a worker process that imports vtirun once (a fresh ``vtirun`` process costs
about 3 s of imports), through typer's CliRunner; the parent kills and restarts the worker
when an example does not answer within the hang guard, and counts a hang.

The default run tries FAST_EXAMPLES examples with a generous hang guard (60 s; no wall-clock
assertion). ``pytest -m slow tests/test_fuzz.py -s`` runs SLOW_EXAMPLES examples and asserts
the 10 s limit of the issue for each; both print ``fuzz: examples=N tracebacks=T hangs=H
nonfinite_exit0=K`` (visible with -s).
"""

from __future__ import annotations

import copy
import json
import math
import os
import selectors
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"
SHARED_DATA = ROOT.parent / "shared" / "data"

FAST_EXAMPLES = int(os.environ.get("VTIRUN_FUZZ_FAST", "60"))
SLOW_EXAMPLES = int(os.environ.get("VTIRUN_FUZZ_SLOW", "1000"))
HANG_GUARD_S = 60.0      # the worker is killed and the example counted as a hang beyond this
SLOW_LIMIT_S = 10.0      # the limit per example, asserted in the slow run

# ---------------------------------------------------------------------------------------------
# the worker: one process that imports vtirun once and runs CLI commands sent as JSON lines


def _worker_main() -> None:  # pragma: no cover - runs in the worker process
    import traceback

    from typer.testing import CliRunner

    from vtirun.cli import app

    reply = os.fdopen(os.dup(1), "w", buffering=1)
    runner = CliRunner()
    for line in sys.stdin:
        job = json.loads(line)
        os.chdir(job["cwd"])
        t0 = time.perf_counter()
        res = runner.invoke(app, job["args"], catch_exceptions=True)
        elapsed = time.perf_counter() - t0
        tb = None
        if res.exception is not None and not isinstance(res.exception, SystemExit):
            tb = "".join(traceback.format_exception(*res.exc_info))
        output = res.output
        reply.write(json.dumps({"exit": res.exit_code, "output": output[-4000:], "output_chars": len(output),
                                "traceback": tb, "elapsed": elapsed}) + "\n")


class Worker:
    """The CLI in a persistent subprocess, with a hang guard."""

    def __init__(self, env: dict[str, str]):
        self.env = env
        self.proc: subprocess.Popen | None = None
        self.restarts = 0

    def start(self) -> None:
        code = (f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
                "import test_fuzz; test_fuzz._worker_main()")
        self.proc = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.DEVNULL, text=True, env=self.env, cwd=str(ROOT))

    def stop(self) -> None:
        if self.proc is not None:
            self.proc.kill()  # the worker this test started, by its own handle
            self.proc.wait()
            self.proc = None

    def run(self, args: list[str], cwd: Path, timeout: float) -> dict:
        if self.proc is None or self.proc.poll() is not None:
            self.start()
            self.restarts += 1
        assert self.proc.stdin is not None and self.proc.stdout is not None
        t0 = time.perf_counter()
        self.proc.stdin.write(json.dumps({"args": args, "cwd": str(cwd)}) + "\n")
        self.proc.stdin.flush()
        sel = selectors.DefaultSelector()
        sel.register(self.proc.stdout, selectors.EVENT_READ)
        ready = sel.select(timeout)
        sel.close()
        if not ready:
            self.stop()
            return {"hang": True, "elapsed": time.perf_counter() - t0}
        line = self.proc.stdout.readline()
        if not line:  # the worker died (e.g. killed for memory)
            code = self.proc.wait()
            self.proc = None
            return {"died": code, "elapsed": time.perf_counter() - t0}
        return json.loads(line)


# ---------------------------------------------------------------------------------------------
# the shipped inputs


def _needs_shared(text: str) -> bool:
    return "shared/data" in text


def shipped_configs() -> list[Path]:
    out = []
    for path in sorted(CONFIGS.glob("*.yaml")):
        text = path.read_text()
        if _needs_shared(text) and not SHARED_DATA.is_dir():
            continue  # these need ../shared/data, which a fresh clone has not
        doc = yaml.safe_load(text)
        if isinstance(doc, dict) and isinstance(doc.get("base"), str):
            if _needs_shared((CONFIGS / doc["base"]).read_text()) and not SHARED_DATA.is_dir():
                continue
        out.append(path)
    return out


def kind_of(doc: dict) -> str:
    if "variables" in doc and "objectives" in doc:
        return "optimise"
    if "axes" in doc:
        return "sweep"
    if "bearer" in doc:
        return "bearer"
    return "scenario"


def absolute_refs(node, folder: Path):
    """Relative file references (base, slices, file) made absolute, so the mutant can live elsewhere."""
    if isinstance(node, dict):
        for k, v in node.items():
            if k in ("base", "slices", "file") and isinstance(v, str) and not os.path.isabs(v):
                node[k] = str((folder / v).resolve())
            else:
                absolute_refs(v, folder)
    elif isinstance(node, list):
        for v in node:
            absolute_refs(v, folder)
    return node


_DOCS: dict[Path, dict] = {}


def shipped_doc(path: Path) -> dict:
    if path not in _DOCS:
        _DOCS[path] = absolute_refs(yaml.safe_load(path.read_text()), path.parent)
    return copy.deepcopy(_DOCS[path])


# ---------------------------------------------------------------------------------------------
# mutations

HUGE_STRING = "x" * 100_000
DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)  # libyaml's: mutants of a megabyte are written fast
EXTREMES = [
    1e308, -1e308, 1e20, -1e20, 1e12, 5e-324, 1e-300, 1e-20, -1.0, -1, 0, 0.0, 1, 2, 3,
    math.nan, math.inf, -math.inf, 10**400, 2**63, -(2**63), 10**20,
    True, False, None, "", " ", "nan", "inf", "-inf", ".nan", "NaN m", "inf kN/mm", "-inf m/s", "1e999 m",
    "1e308 kN/mm", "1e-320 m", "80 kg", "1 s", "3 rad/s", "100 %", "20 degC", "1 m/s**10**10**10",
    "1 m^99999999", "2 km**400", "1 ((((m))))**2", "1 m**-400", "1 m**(1/2)", "5 e", "1 1 m", "1e5000",
    HUGE_STRING, "1" * 5000, "9" * 400, "a\x00b", "/dev/zero", "/etc/passwd", "/tmp", "/nonexistent/x.txt",
    "\u221e", "1:0", "1:1e-300", "1:-20", "\u00e9\u00e8\u2603", "{", "*alias", "&anchor",
    [], {}, [1] * 20_000, ["335 kg"] * 12_000, [1e308] * 50, [math.nan, 1.0], {"a": 1}, {"value": math.nan},
    [[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]], {"table": {"x": [0, 1e308], "value": [1, 2]}},
]

SWEEP_VALUES = [
    {"start": 1, "stop": 2, "num": 10**9}, {"start": "1 m/s", "stop": "100 m/s", "step": "1e-300 m/s"},
    {"start": 0, "stop": 1e308, "step": 1e-308}, {"start": 1, "stop": 2, "num": 10**6, "spacing": "log"},
    {"start": -1, "stop": 1, "num": 5, "spacing": "log"}, {"start": "nan m", "stop": 1, "num": 3},
    "+".join(["1"] * 5000), "(" * 300 + "1" + ")" * 300, "-" * 3000 + "1", "2**2**2**2**2**2", "exp(1e308)",
    "__import__('os').system('true')", "sqrt(-1)", "min()", "1/0", "vehicle.speed" * 50,
    10**9, 10**12, -1, 2**70, "/dev/zero", "/tmp", "/etc/passwd", "/nonexistent.yaml",
]

#: keys whose values are text even when they look like numbers (a case named "1")
TEXT_KEYS = {"name", "description", "labels", "path", "expr", "file", "slices", "base", "law"}

FILE_REFS = ["/dev/zero", "/tmp", "/etc/passwd", "/nonexistent/file.csv", "bad\x00name.csv", "@BAD_UTF8",
             "@NUL_TEXT", "@BIG", "@SELF", "@EMPTY"]


def all_paths(node, prefix=()):
    """Every key path (dict keys and list indices) of the document."""
    out = []
    if isinstance(node, dict):
        for k, v in node.items():
            out.append(prefix + (k,))
            out.extend(all_paths(v, prefix + (k,)))
    elif isinstance(node, list):
        for i, v in enumerate(node[:50]):
            out.append(prefix + (i,))
            out.extend(all_paths(v, prefix + (i,)))
    return out


def get_parent(doc, path):
    node = doc
    for k in path[:-1]:
        node = node[k]
    return node


def scaled(value, power: int):
    """A number or a quantity string with its number times 10**power (the unit kept)."""
    if isinstance(value, bool):
        return value
    if isinstance(value, (int, float)):
        return float(value) * 10.0**power if abs(power) < 300 else (1e300 if power > 0 else 1e-300) * (value or 1)
    if isinstance(value, str):
        head, _, unit = value.strip().partition(" ")
        try:
            number = float(head)
        except ValueError:
            return value
        return f"{number * 10.0**power:g} {unit}".strip()
    return value


def is_numeric(value) -> bool:
    if isinstance(value, bool):
        return False
    if isinstance(value, (int, float)):
        return True
    if isinstance(value, str):
        try:
            float(value.strip().split(" ")[0])
            return True
        except ValueError:
            return False
    return False


def is_nonfinite(value) -> bool:
    if isinstance(value, float):
        return not math.isfinite(value)
    if isinstance(value, str):
        head = value.strip().split(" ")[0].lower()
        return head in ("nan", "inf", "-inf", ".nan", ".inf", "-.inf", "1e999", "1e5000")
    return False


@dataclass
class Mutant:
    doc: dict
    kind: str
    notes: list[str] = field(default_factory=list)
    nonfinite: bool = False            # a NaN or inf replaced a number
    text_ops: list[tuple] = field(default_factory=list)
    base: dict | None = None           # a sweep's mutated base scenario, written beside it


def mutate_doc(data, m: Mutant, doc: dict, pool: list) -> None:
    paths = all_paths(doc)
    if not paths:
        return
    path = data.draw(st.sampled_from(paths), label="path")
    parent = get_parent(doc, path)
    key = path[-1]
    old = parent[key]
    op = data.draw(st.sampled_from(["replace", "replace", "replace", "scale", "negate", "delete", "rename",
                                    "duplicate_into_list", "file_ref"]), label="op")
    shown = ".".join(map(str, path))[:80]
    if op in ("replace", "file_ref"):
        new = data.draw(st.sampled_from(pool if op == "replace" else FILE_REFS), label="value")
        if op == "file_ref" and m.kind == "scenario":  # hostile files where the scenario reads files
            target = data.draw(st.sampled_from(["excitation", "wheel", "slices"]), label="file key")
            if target == "excitation":
                doc["excitation"] = {"kind": "measured", "file": new, "columns": {"left": "z"}}
            elif target == "wheel":
                doc.setdefault("contact", {})["model"] = "profiles"
                doc["contact"]["wheel"] = {"file": new}
            else:
                doc.setdefault("contact", {})["model"] = "profiles"
                doc["contact"]["crossing"] = {"slices": new, "position": "16 m"}
            m.notes.append(f"{target} file = {str(new)[:40]!r}")
            return
        if op == "file_ref" and m.kind == "sweep":
            doc["base"] = new
            m.notes.append(f"base = {str(new)[:40]!r}")
            return
        parent[key] = copy.deepcopy(new)
        if is_numeric(old) and is_nonfinite(new) and key not in TEXT_KEYS:
            m.nonfinite = True
        m.notes.append(f"{shown} = {repr(new)[:60]}")
    elif op == "scale":
        power = data.draw(st.sampled_from([-300, -30, -12, -6, -3, -1, 1, 3, 6, 12, 30, 300]), label="power")
        parent[key] = scaled(old, power)
        m.notes.append(f"{shown} x 1e{power}")
    elif op == "negate":
        parent[key] = scaled(old, 0) if not is_numeric(old) else (
            -old if isinstance(old, (int, float)) and not isinstance(old, bool) else "-" + old.strip().lstrip("-+"))
        m.notes.append(f"{shown} negated")
    elif op == "delete":
        if isinstance(parent, dict):
            del parent[key]
        else:
            parent.pop(key)
        m.notes.append(f"{shown} deleted")
    elif op == "rename" and isinstance(parent, dict):
        how = data.draw(st.sampled_from(["typo", "upper", "long", "empty"]), label="rename")
        new_key = {"typo": str(key)[::-1] + "x", "upper": str(key).upper(), "long": "k" * 5000,
                   "empty": ""}[how]
        parent[new_key] = parent.pop(key)
        m.notes.append(f"{shown} renamed ({how})")
    elif op == "duplicate_into_list":
        many = 12_000 if not isinstance(old, (dict, list)) else 50  # keeps the mutant's YAML below ~1 MB
        parent[key] = [copy.deepcopy(old)] * data.draw(st.sampled_from([2, many]), label="copies")
        m.notes.append(f"{shown} as a list of copies")


TEXT_OPS = ["alias_bomb", "aliases", "deep_flow", "deep_block", "nul", "non_utf8", "truncate", "duplicate_line",
            "flip", "bom", "crlf", "tab"]


def mutate_text(raw: bytes, ops: list[tuple]) -> bytes:
    for op, arg in ops:
        if op == "alias_bomb":
            lines = ["lol0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
            lines += [f"lol{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, arg)]
            raw = ("\n".join(lines) + "\n").encode() + raw
        elif op == "aliases":  # legal anchors and aliases: a key repeated by reference
            raw = raw.replace(b"name:", b"xname: &nm", 1) + b"\nname: *nm\n"
        elif op == "deep_flow":
            raw += f"\ndeep: {'[' * arg}{']' * arg}\n".encode()
        elif op == "deep_block":
            raw += b"\ndeep:\n" + b"".join(b"  " * i + b"- \n" for i in range(1, arg))
        elif op == "nul":
            pos = arg % (len(raw) + 1)
            raw = raw[:pos] + b"\x00" + raw[pos:]
        elif op == "non_utf8":
            pos = arg % (len(raw) + 1)
            raw = raw[:pos] + b"\xff\xfe\xc3\x28" + raw[pos:]
        elif op == "truncate":
            raw = raw[: arg % (len(raw) + 1)]
        elif op == "duplicate_line":
            lines = raw.split(b"\n")
            i = arg % len(lines)
            raw = b"\n".join(lines[: i + 1] + lines[i:])
        elif op == "flip" and raw:
            pos = arg % len(raw)
            raw = raw[:pos] + bytes([raw[pos] ^ (1 << (arg % 8))]) + raw[pos + 1:]
        elif op == "bom":
            raw = b"\xef\xbb\xbf" + raw
        elif op == "crlf":
            raw = raw.replace(b"\n", b"\r\n")
        elif op == "tab":
            raw = raw.replace(b"  ", b"\t", 1)
    return raw


def draw_mutant(data, configs: list[Path]) -> tuple[Path, Mutant]:
    path = data.draw(st.sampled_from(configs), label="config")
    doc = shipped_doc(path)
    m = Mutant(doc, kind_of(doc))
    pool = EXTREMES + (SWEEP_VALUES if m.kind == "sweep" else [])
    for _ in range(data.draw(st.integers(0, 3), label="mutations")):
        mutate_doc(data, m, m.doc, pool)
    if m.kind == "sweep" and isinstance(m.doc.get("base"), str) and data.draw(st.integers(0, 3)) == 0:
        base_path = Path(m.doc["base"])
        if base_path.is_file() and base_path.parent == CONFIGS:
            m.base = shipped_doc(base_path)
            bm = Mutant(m.base, "scenario")
            for _ in range(data.draw(st.integers(1, 2), label="base mutations")):
                mutate_doc(data, bm, m.base, EXTREMES)
            m.nonfinite |= bm.nonfinite
            m.notes.append("base: " + "; ".join(bm.notes))
    if data.draw(st.integers(0, 3), label="text?") == 0:
        op = data.draw(st.sampled_from(TEXT_OPS), label="text op")
        arg = {"alias_bomb": data.draw(st.sampled_from([3, 9])), "deep_flow": data.draw(st.sampled_from([50, 1000, 10_000])),
               "deep_block": data.draw(st.sampled_from([100, 1000]))}.get(op, data.draw(st.integers(0, 10**6)))
        m.text_ops.append((op, arg))
        m.notes.append(f"text: {op} {arg}")
    return path, m


def write_inputs(folder: Path, shared: Path, path: Path, m: Mutant) -> Path:
    def dump(doc) -> bytes:
        text = yaml.dump(doc, Dumper=DUMPER, sort_keys=False, allow_unicode=True, width=120)
        return text.encode("utf-8")

    def resolve(doc):  # the @ placeholders of FILE_REFS
        refs = {"@BAD_UTF8": shared / "bad_utf8.csv", "@NUL_TEXT": shared / "nul.txt", "@BIG": shared / "big.txt",
                "@SELF": folder / path.name, "@EMPTY": shared / "empty.txt"}
        if isinstance(doc, dict):
            return {k: resolve(v) for k, v in doc.items()}
        if isinstance(doc, list):
            return [resolve(v) for v in doc]
        return str(refs[doc]) if isinstance(doc, str) and doc in refs else doc

    doc = resolve(m.doc)
    if m.base is not None:
        base_file = folder / ("base_" + Path(doc["base"]).name)
        base_file.write_bytes(dump(resolve(m.base)))
        doc["base"] = str(base_file)
    target = folder / path.name
    target.write_bytes(mutate_text(dump(doc), m.text_ops))
    return target


def command(kind: str, target: Path) -> list[str]:
    if kind == "sweep":
        return ["sweep", str(target), "--list"]
    if kind == "bearer":
        return ["bearer", str(target)]
    if kind == "optimise":
        return ["optimise", str(target), "--check"]
    return ["validate", str(target)]


# ---------------------------------------------------------------------------------------------
# the campaign


@dataclass
class Stats:
    examples: int = 0
    tracebacks: int = 0
    hangs: int = 0
    died: int = 0
    bad_exit: int = 0
    too_slow: int = 0
    nonfinite_exit0: int = 0
    leftovers: int = 0
    exits: dict = field(default_factory=dict)
    slowest: float = 0.0
    failures: list = field(default_factory=list)

    def line(self) -> str:
        return (f"fuzz: examples={self.examples} tracebacks={self.tracebacks} hangs={self.hangs} "
                f"nonfinite_exit0={self.nonfinite_exit0}")

    def details(self) -> str:
        return (f"exits={dict(sorted(self.exits.items()))} died={self.died} bad_exit={self.bad_exit} "
                f"over_{SLOW_LIMIT_S:g}s={self.too_slow} leftovers={self.leftovers} slowest={self.slowest:.1f}s")


@pytest.fixture(scope="module")
def campaign_env(tmp_path_factory, request):
    """A private contact-table cache, hostile data files shared by the examples, a worker;
    warmed up on the shipped scenarios when the slow run will time each example."""
    root = tmp_path_factory.mktemp("fuzz")
    shared = root / "files"
    shared.mkdir()
    (shared / "bad_utf8.csv").write_bytes(b"x,z\n0,0\n1,\xff\xfe\n")
    (shared / "nul.txt").write_bytes(b"0 0\n1 1\x00\n2 2\n")
    (shared / "empty.txt").write_bytes(b"")
    with open(shared / "big.txt", "wb") as fh:  # larger than the default file_mb limit
        fh.truncate(33_000_000)
    env = {k: v for k, v in os.environ.items() if k != "VTIRUN_LIMITS"}
    env["VTIRUN_CACHE"] = str(root / "cache")
    worker = Worker(env)
    worker.start()
    # warm up: imports, compiled code and the tables of the shipped 3-D scenarios (not counted)
    slow = any(item.get_closest_marker("slow") for item in request.session.items)
    for path in shipped_configs() if slow else [CONFIGS / "plain_line_60E1.yaml"]:
        doc = yaml.safe_load(path.read_text())
        worker.run(command(kind_of(doc), path), CONFIGS, timeout=300)
    yield root, shared, worker
    worker.stop()


def run_campaign(campaign_env, n_examples: int, limit_s: float | None, derandomize: bool) -> Stats:
    root, shared, worker = campaign_env
    configs = shipped_configs()
    stats = Stats()

    @settings(max_examples=n_examples, deadline=None, database=None, derandomize=derandomize,
              phases=[Phase.generate], suppress_health_check=list(HealthCheck))
    @given(st.data())
    def one(data):
        path, m = draw_mutant(data, configs)
        folder = Path(tempfile.mkdtemp(dir=root, prefix="ex"))
        target = write_inputs(folder, shared, path, m)
        before = {p.name for p in folder.iterdir()}
        res = worker.run(command(m.kind, target), folder, timeout=HANG_GUARD_S)
        stats.examples += 1
        stats.slowest = max(stats.slowest, res["elapsed"])
        what = f"{path.name}: {'; '.join(m.notes) or 'unchanged'}"
        problem = None
        if res.get("hang"):
            stats.hangs += 1
            problem = f"no answer within {HANG_GUARD_S:g} s"
        elif "died" in res:
            stats.died += 1
            problem = f"the worker died (exit {res['died']})"
        else:
            code = res["exit"]
            stats.exits[code] = stats.exits.get(code, 0) + 1
            if res["traceback"] or "Traceback (most recent call last)" in res["output"]:
                stats.tracebacks += 1
                problem = "traceback:\n" + (res["traceback"] or res["output"])[-3000:]
            elif code not in (0, 1, 2):
                stats.bad_exit += 1
                problem = f"exit {code}: {res['output'][-500:]}"
            elif code == 0 and m.nonfinite:
                stats.nonfinite_exit0 += 1
                problem = "a NaN/inf number was accepted"
            elif limit_s is not None and res["elapsed"] > limit_s:
                stats.too_slow += 1
                problem = f"took {res['elapsed']:.1f} s (limit {limit_s:g} s): {res['output'][-300:]}"
            elif res["output_chars"] > 20_000:
                problem = f"an answer of {res['output_chars']} characters"
            after = {p.name for p in folder.iterdir()}
            if after != before:
                stats.leftovers += 1
                problem = problem or f"files left beside the input: {sorted(after - before)}"
        if problem:
            stats.failures.append(f"{what}\n  -> {problem}")
        shutil.rmtree(folder, ignore_errors=True)

    one()
    return stats


def report(stats: Stats) -> None:
    print("\n" + stats.line() + "\n" + stats.details())
    for failure in stats.failures[:20]:
        print("FAILED EXAMPLE:", failure)


def test_fuzz_fast(campaign_env):
    """The default run: FAST_EXAMPLES examples, the same every run, with the hang guard only."""
    stats = run_campaign(campaign_env, FAST_EXAMPLES, None, derandomize=True)
    report(stats)
    assert stats.examples >= FAST_EXAMPLES // 2
    assert not stats.failures, "\n".join(stats.failures[:10])


@pytest.mark.slow
def test_fuzz_slow(campaign_env):
    """SLOW_EXAMPLES random examples, each within the issue's 10 s."""
    stats = run_campaign(campaign_env, SLOW_EXAMPLES, SLOW_LIMIT_S, derandomize=False)
    report(stats)
    assert stats.examples >= SLOW_EXAMPLES
    assert not stats.failures, "\n".join(stats.failures[:10])
