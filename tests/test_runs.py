"""Checkpoint directories (issue 22 A): a ``FILE.partial`` is only ever one cablewec made (its
manifest, written as it is created, is the marker). One that is not -- holding a user's files, a
symbolic link, a plain file, a directory without the manifest -- is refused with one line (exit
2) and left exactly as it was; a finished run deletes only the files it wrote."""

from __future__ import annotations

import os

import pytest

import cablewec.analyses.wec_map as map_mod
from cablewec._base.errors import CablewecError
from cablewec.cli import main
from cablewec.evaluation import runs
from cablewec.evaluation.runs import Checkpoint, sidecar_path
from tests.cases import EXAMPLES

CROSSED = str(EXAMPLES / "planar_crossed.toml")
GRID = ["-g", "x=-1:1:41", "-g", "y=-1:1:41"]
OPTIMISE = [str(EXAMPLES / "planar_straight.toml"),
            str(EXAMPLES / "tasks" / "planar_topology.toml")]


def _tree(directory):
    """Every entry below ``directory`` with its bytes (files) or target (links)."""
    out = {}
    for root, dirs, files in os.walk(directory):
        for name in dirs + files:
            p = os.path.join(root, name)
            rel = os.path.relpath(p, directory)
            if os.path.islink(p):
                out[rel] = ("link", os.readlink(p))
            elif os.path.isfile(p):
                with open(p, "rb") as f:
                    out[rel] = f.read()
            else:
                out[rel] = "dir"
    return out


def _refused(capsys, args, path):
    rc = main([str(a) for a in args])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"cablewec: error: {path}: ")
    assert "remove it" in err and "--out" in err  # what to do
    return err


@pytest.mark.parametrize("command", ["map", "optimise"])
def test_resume_refuses_a_partial_holding_the_users_files(tmp_path, capsys, command):
    out = tmp_path / ("out.csv" if command == "map" else "best.toml")
    side = sidecar_path(out)
    side.mkdir()
    (side / "mine.txt").write_text("my notes\n")
    (side / "manifest.json").write_text("{}")  # even beside a manifest
    before = _tree(tmp_path)
    args = (["map", CROSSED, *GRID] if command == "map"
            else ["optimise", *OPTIMISE, "--no-progress"]) + ["--out", out, "--resume"]
    err = _refused(capsys, args, side)
    assert "did not write" in err and "mine.txt" in err
    assert _tree(tmp_path) == before  # nothing added, nothing removed, no output written


def test_resume_refuses_a_partial_that_is_a_symbolic_link(tmp_path, capsys):
    out = tmp_path / "out.csv"
    target = tmp_path / "elsewhere"
    target.mkdir()
    (target / "keep.txt").write_text("x")
    os.symlink(target, sidecar_path(out))
    before = _tree(tmp_path)
    err = _refused(capsys, ["map", CROSSED, *GRID, "--out", out, "--resume"], sidecar_path(out))
    assert "symbolic link" in err
    assert _tree(tmp_path) == before and sorted(os.listdir(target)) == ["keep.txt"]
    # a dangling link is not followed either (nothing is created where it points)
    os.unlink(sidecar_path(out))
    os.symlink(tmp_path / "nowhere", sidecar_path(out))
    _refused(capsys, ["map", CROSSED, *GRID, "--out", out, "--resume"], sidecar_path(out))
    assert not (tmp_path / "nowhere").exists()


@pytest.mark.parametrize("make", ["file", "empty directory", "chunks without a manifest"])
def test_resume_refuses_other_partials(tmp_path, capsys, make):
    out = tmp_path / "out.csv"
    side = sidecar_path(out)
    if make == "file":
        side.write_text("a file of that name\n")
    else:
        side.mkdir()
        if make != "empty directory":
            (side / "chunk_000000.npz").write_bytes(b"not mine")
    before = _tree(tmp_path)
    _refused(capsys, ["map", CROSSED, *GRID, "--out", out, "--resume"], side)
    assert _tree(tmp_path) == before and side.exists()


def test_a_partial_that_is_not_a_checkpoint_gets_no_resume_note(tmp_path, capsys):
    out = tmp_path / "out.csv"
    sidecar_path(out).mkdir()
    (sidecar_path(out) / "mine.txt").write_text("x")
    assert main(["map", CROSSED, *GRID, "--out", str(out)]) == 0
    assert "--resume to continue" not in capsys.readouterr().err
    assert (sidecar_path(out) / "mine.txt").read_text() == "x"


class _Interrupt:
    def __init__(self, real, at):
        self.real, self.at, self.calls = real, at, 0

    def __call__(self, *a, **k):
        self.calls += 1
        if self.calls == self.at:
            raise KeyboardInterrupt
        return self.real(*a, **k)


def test_normal_resume_still_works_and_cleans_up_after_itself(tmp_path, monkeypatch, capsys):
    out, ref = tmp_path / "m.csv", tmp_path / "ref.csv"
    assert main(["map", CROSSED, *GRID, "--out", str(ref)]) == 0
    fake = _Interrupt(map_mod.evaluate, 3)
    monkeypatch.setattr(map_mod, "evaluate", fake)
    args = ["map", CROSSED, *GRID, "--out", str(out), "--resume", "--chunk", "200"]
    assert main(args) == 130
    monkeypatch.setattr(map_mod, "evaluate", fake.real)
    side = sidecar_path(out)
    assert sorted(os.listdir(side)) == ["chunk_000000.npz", "chunk_000001.npz", "lock",
                                        "manifest.json"]
    capsys.readouterr()
    assert main(args) == 0
    assert "2 chunks resumed" in capsys.readouterr().out
    assert out.read_bytes() == ref.read_bytes()
    assert sorted(os.listdir(tmp_path)) == ["m.csv", "ref.csv"]  # the directory is gone too


def test_optimise_resume_cleans_up_after_itself(tmp_path, capsys):
    out = tmp_path / "best.toml"
    assert main(["optimise", *OPTIMISE, "--no-progress", "--out", str(out), "--resume"]) == 0
    assert not os.path.lexists(sidecar_path(out))
    assert sorted(os.listdir(tmp_path)) == ["best.compare.png", "best.convergence.png",
                                            "best.history.csv", "best.toml"]


def test_remove_deletes_only_what_cablewec_wrote(tmp_path):
    out = tmp_path / "r.npz"
    ck = Checkpoint.open(out, inputs={"a": 1}, total=10, chunk_size=5, default_chunk=5)
    ck.save(0, {"v": [1.0] * 5})
    (ck.directory / "added meanwhile.txt").write_text("mine")
    (ck.directory / "chunk_000009.npz").mkdir()  # a directory of a chunk's name is not one
    ck.remove()
    assert sorted(os.listdir(ck.directory)) == ["added meanwhile.txt", "chunk_000009.npz"]
    assert (ck.directory / "added meanwhile.txt").read_text() == "mine"
    # and that directory, no longer a checkpoint (no manifest), is not resumed into
    with pytest.raises(CablewecError, match="not a checkpoint directory cablewec made"):
        Checkpoint.open(out, inputs={"a": 1}, total=10, chunk_size=5, default_chunk=5)


def test_a_new_checkpoint_has_its_manifest_from_the_start_and_stale_creations_go(tmp_path):
    out = tmp_path / "r.npz"
    dead = tmp_path / f".r.npz.partial.{2**22 + 7}.abcd.tmp"  # above any pid_max: not running
    dead.mkdir()
    (dead / "manifest.json").write_text("{}")
    (dead / "lock").write_text("")
    seen = []
    real = runs._lock_directory

    def spy(directory):
        seen.append(sorted(os.listdir(directory)))
        return real(directory)

    runs._lock_directory = spy
    try:
        ck = Checkpoint.open(out, inputs={"a": 1}, total=10, chunk_size=5, default_chunk=5)
    finally:
        runs._lock_directory = real
    # locked before it had its final name, which it got with its manifest in it
    assert seen == [[]] and sorted(os.listdir(ck.directory)) == ["lock", "manifest.json"]
    assert not dead.exists()
    assert sorted(os.listdir(tmp_path)) == ["r.npz.partial"]
    ck.remove()
