"""Interruption-safe, resumable runs: a real ``cablewec map`` subprocess killed by SIGTERM / SIGINT
leaves no partial output (an old file intact), and ``--resume`` then yields a file byte-identical to
an uninterrupted run. Also: resume refused for other inputs, interrupts in-process (during the
work and during the write), sweeps."""

import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

import cablewec.analyses.sweep as sweep_mod
import cablewec.analyses.wec_map as map_mod
from cablewec.cli import main
from cablewec.evaluation.runs import sidecar_path
from cablewec.io import csv_table
from tests.cases import EXAMPLES, ROOT

CROSSED = str(EXAMPLES / "planar_crossed.toml")
BIG = ["-g", "x=-0.8:0.8:40", "-g", "y=-0.8:0.8:40", "--solver", "highs"]  # ~2 s of HiGHS
SMALL = ["-g", "x=-0.5:0.5:6", "-g", "y=-0.5:0.5:5"]


def _leftovers(directory):
    return [p.name for p in directory.rglob("*") if ".tmp" in p.name]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted run's bytes."""
    out = tmp_path_factory.mktemp("ref") / "f.csv"
    assert main(["map", CROSSED, *BIG, "--out", str(out)]) == 0
    return out.read_bytes()


@pytest.mark.parametrize("sig, old", [(signal.SIGTERM, b"old file\n"), (signal.SIGINT, None)])
def test_killed_subprocess_then_resume_is_byte_identical(tmp_path, capsys, reference, sig, old):
    out = tmp_path / "f.csv"
    if old is not None:
        out.write_bytes(old)
    args = ["map", CROSSED, *BIG, "--out", str(out), "--resume", "--chunk", "40"]
    # SIGINT as a terminal delivers it: a suite started in the background by a non-interactive
    # shell has SIGINT ignored, which the child would inherit (and Python then keeps it ignored)
    proc = subprocess.Popen([sys.executable, "-m", "cablewec.cli", *args], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    side = sidecar_path(out)
    deadline = time.monotonic() + 60
    while len(list(side.glob("chunk_*.npz"))) < 3:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline
        time.sleep(0.02)
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, (proc.returncode, stdout, stderr)
    assert stderr.startswith("cablewec: interrupted; finished chunks are kept in ")
    assert stderr.count("\n") == 1 and "--resume" in stderr and stdout == ""
    if old is None:
        assert not out.exists()
    else:
        assert out.read_bytes() == old
    done = len(list(side.glob("chunk_*.npz")))
    assert 3 <= done < 40 and (side / "manifest.json").is_file()
    assert _leftovers(tmp_path) == []

    rc = main(args)
    text = capsys.readouterr().out
    assert rc == 0 and f"{done} chunks resumed" in text
    assert out.read_bytes() == reference
    assert not side.exists() and _leftovers(tmp_path) == []


class _Interrupt:
    """Replaces ``evaluate`` in a module: raises KeyboardInterrupt on call number ``at``."""

    def __init__(self, real, at):
        self.real, self.at, self.calls = real, at, 0

    def __call__(self, *a, **k):
        self.calls += 1
        if self.calls == self.at:
            raise KeyboardInterrupt
        return self.real(*a, **k)


def _interrupted_map(tmp_path, monkeypatch, capsys, robot=CROSSED, chunk="4"):
    out = tmp_path / "m.csv"
    fake = _Interrupt(map_mod.evaluate, 3)
    monkeypatch.setattr(map_mod, "evaluate", fake)
    rc = main(["map", robot, *SMALL, "--out", str(out), "--resume", "--chunk", chunk])
    monkeypatch.setattr(map_mod, "evaluate", fake.real)
    err = capsys.readouterr().err
    assert rc == 130 and err.startswith("cablewec: interrupted; ") and err.count("\n") == 1
    assert not out.exists()
    assert len(list(sidecar_path(out).glob("chunk_*.npz"))) == 2
    return out


def test_resume_in_process_identical_and_uses_checkpoint_chunk(tmp_path, monkeypatch, capsys):
    out = _interrupted_map(tmp_path, monkeypatch, capsys)
    ref = tmp_path / "ref.csv"
    assert main(["map", CROSSED, *SMALL, "--out", str(ref)]) == 0
    rc = main(["map", CROSSED, *SMALL, "--out", str(out), "--resume"])  # chunk from manifest
    assert rc == 0 and "2 chunks resumed" in capsys.readouterr().out
    assert out.read_bytes() == ref.read_bytes()
    assert not sidecar_path(out).exists()


@pytest.mark.parametrize("suffix", [".npz", ".mat", ".nc"])
def test_resumed_binary_outputs_are_byte_identical(tmp_path, monkeypatch, capsys, suffix):
    """NPZ, .mat and NetCDF record no time and nothing of the run: an interrupted map resumed
    gives the bytes of one run start to end."""
    out = tmp_path / f"m{suffix}"
    fake = _Interrupt(map_mod.evaluate, 3)
    monkeypatch.setattr(map_mod, "evaluate", fake)
    rc = main(["map", CROSSED, *SMALL, "--out", str(out), "--resume", "--chunk", "4"])
    monkeypatch.setattr(map_mod, "evaluate", fake.real)
    assert rc == 130 and not out.exists()
    ref = tmp_path / f"ref{suffix}"
    assert main(["map", CROSSED, *SMALL, "--out", str(ref)]) == 0
    assert main(["map", CROSSED, *SMALL, "--out", str(out), "--resume"]) == 0
    assert "2 chunks resumed" in capsys.readouterr().out
    assert out.read_bytes() == ref.read_bytes()


@pytest.mark.parametrize("change, what", [
    (["--bound", "f_o=-1:1"], "query differ"),
    (["--solver", "highs"], "solver differ"),
    (["--pose", "0,0,5"], "grid"),
    (["--tension", "5:90"], "query differ"),
])
def test_resume_with_other_inputs_is_refused(tmp_path, monkeypatch, capsys, change, what):
    out = _interrupted_map(tmp_path, monkeypatch, capsys)
    before = sorted(p.name for p in sidecar_path(out).iterdir())
    rc = main(["map", CROSSED, *SMALL, *change, "--out", str(out), "--resume"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1
    assert "different inputs" in err and what in err and "m.csv.partial" in err
    assert sorted(p.name for p in sidecar_path(out).iterdir()) == before
    assert not out.exists()


def test_resume_with_edited_robot_file_or_chunk_is_refused(tmp_path, monkeypatch, capsys):
    robot = tmp_path / "r.toml"
    shutil.copy(CROSSED, robot)
    out = _interrupted_map(tmp_path, monkeypatch, capsys, robot=str(robot))
    rc = main(["map", str(robot), *SMALL, "--out", str(out), "--resume", "--chunk", "5"])
    assert rc == 2 and "--chunk 4" in capsys.readouterr().err
    robot.write_text(robot.read_text().replace("max = 100.0", "max = 90.0"))
    rc = main(["map", str(robot), *SMALL, "--out", str(out), "--resume"])
    err = capsys.readouterr().err
    assert rc == 2 and "robot_file_sha256 differ" in err


def test_run_without_resume_leaves_a_checkpoint_alone(tmp_path, monkeypatch, capsys):
    out = _interrupted_map(tmp_path, monkeypatch, capsys)
    rc = main(["map", CROSSED, *SMALL, "--out", str(out)])
    cap = capsys.readouterr()
    assert rc == 0 and "--resume to continue it" in cap.err
    assert out.exists() and sidecar_path(out).is_dir()


def test_interrupt_during_the_write_keeps_old_file_and_checkpoint(tmp_path, monkeypatch, capsys):
    out = tmp_path / "m.csv"
    out.write_text("old\n")
    ref = tmp_path / "ref.csv"
    assert main(["map", CROSSED, *SMALL, "--out", str(ref)]) == 0

    def boom(arr):
        raise KeyboardInterrupt

    monkeypatch.setattr(csv_table, "_csv_cells", boom)
    rc = main(["map", CROSSED, *SMALL, "--out", str(out), "--resume", "--chunk", "8"])
    monkeypatch.undo()
    assert rc == 130 and out.read_text() == "old\n" and _leftovers(tmp_path) == []
    assert len(list(sidecar_path(out).glob("chunk_*.npz"))) == 4  # all 30 poses done
    capsys.readouterr()
    calls = _Interrupt(map_mod.evaluate, 0)
    monkeypatch.setattr(map_mod, "evaluate", calls)
    assert main(["map", CROSSED, *SMALL, "--out", str(out), "--resume"]) == 0
    assert calls.calls == 0  # nothing recomputed
    assert out.read_bytes() == ref.read_bytes() and not sidecar_path(out).exists()


def test_interrupted_sweep_keeps_old_file(tmp_path, monkeypatch, capsys):
    out = tmp_path / "s.csv"
    out.write_text("old\n")
    monkeypatch.setattr(sweep_mod, "evaluate", _Interrupt(sweep_mod.evaluate, 1))
    rc = main(["sweep", CROSSED, "--pose", "0,0", "--step", "10", "--out", str(out)])
    assert rc == 130 and capsys.readouterr().err == "cablewec: interrupted\n"
    assert out.read_text() == "old\n" and _leftovers(tmp_path) == []


def test_sigterm_handler_is_restored():
    from cablewec.cli.progress import sigterm_as_interrupt

    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(KeyboardInterrupt), sigterm_as_interrupt():
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5)
    assert signal.getsignal(signal.SIGTERM) == before


def test_no_python_code_runs_inside_numpy_for_the_query_codes():
    """numpy looks up ``__array_ufunc__`` on the type of a non-builtin scalar and drops what the
    lookup raises, a KeyboardInterrupt too; an IntEnum's lookup runs ``EnumType.__getattr__``
    (Python), so a Ctrl-C landing there during ``kind == Kind.FIXED`` (HiGHS's answer check,
    per LP) was lost. The codes are builtin ints: no frame of the enum module runs inside those
    numpy calls. The same check fails on an IntEnum (shown first, so that this test can fail)."""
    import enum
    import sys

    import numpy as np

    from cablewec.analyses.certify import Verdict
    from cablewec.model.query import Kind

    def frames_during(fn):
        seen = []

        def prof(frame, event, arg):
            if event == "call" and frame.f_code.co_filename.endswith("enum.py"):
                seen.append(frame.f_code.co_name)

        sys.setprofile(prof)
        try:
            fn()
        finally:
            sys.setprofile(None)
        return seen

    Old = enum.IntEnum("Old", {"FIXED": 1})
    kind = np.array([0, 1, 2, 1], dtype=np.int8)
    assert "__getattr__" in frames_during(lambda: kind == Old.FIXED)
    for code in (Kind.OBJECTIVE, Kind.FIXED, Kind.BOUNDED, Kind.FREE, Verdict.UNDECIDED,
                 Verdict.PROVEN, Verdict.REFUTED):
        assert type(code) is int
        assert frames_during(lambda c=code: (kind == c) | (kind != c)) == []
        assert frames_during(lambda c=code: np.full(3, c, dtype=np.int8)) == []
