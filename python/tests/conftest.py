"""Shared fixtures: the command line whose numbers the Python results must equal."""

import csv
import json
import os
import pathlib
import subprocess
import tempfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

# Tests write only inside temporary directories: the GPU pipeline cache of the module (read
# when it is imported) and of the command line too.
os.environ.setdefault(
    "BRISTLE_CACHE_DIR", str(pathlib.Path(tempfile.gettempdir()) / "bristle-tests-pipeline-cache")
)


def _bristle_bin() -> pathlib.Path:
    env = os.environ.get("BRISTLE_BIN")
    if env:
        return pathlib.Path(env)
    return ROOT / "target" / "release" / "bristle"


@pytest.fixture(scope="session")
def cli():
    """Runs `bristle ARGS...` (BRISTLE_BIN, else target/release/bristle: `cargo build
    --release` first) and returns its standard output."""
    exe = _bristle_bin()
    if not exe.exists():
        pytest.fail(f"the command line {exe} is missing: run `cargo build --release` (or set BRISTLE_BIN)")

    def run(*args, ok=True):
        p = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
        if ok and p.returncode != 0:
            raise AssertionError(f"bristle {' '.join(map(str, args))} failed: {p.stderr}")
        return p

    return run


def read_csv(path):
    """A CSV as {column: [float or None]} (an empty field is None)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head, body = rows[0], rows[1:]
    cols = {h: [] for h in head}
    for r in body:
        for h, v in zip(head, r):
            if v == "":
                cols[h].append(None)
            else:
                try:
                    cols[h].append(float(v))
                except ValueError:
                    cols[h].append(v)
    return cols


def read_json(text):
    return json.loads(text)
