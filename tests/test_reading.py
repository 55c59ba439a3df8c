"""Bounded input reads (issue 22 B): every input file (robot and task TOML, poses CSV, CASPR XML)
is read through :func:`cablewec._base.reading.read_input_bytes`, never more than the limit plus one
byte: ``/dev/zero``, a huge sparse file and a FIFO without a writer are refused (or read as
empty) at once with one line naming the file, exit 2 -- they used to be read until the kernel
killed the process, or to wait forever."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time

import pytest

from cablewec._base import reading
from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError
from cablewec._base.reading import read_input_bytes
from tests.cases import EXAMPLES

CROSSED = str(EXAMPLES / "planar_crossed.toml")
TASK = str(EXAMPLES / "tasks" / "planar_crossed.toml")
posix = pytest.mark.skipif(os.name != "posix", reason="POSIX devices and FIFOs")


def run_limited(args, *, timeout=60.0):
    """``cablewec ARGS`` in a process limited to 1 GiB of address space: a whole read of
    /dev/zero or of a 100 GB file fails there (MemoryError) instead of taking the machine."""
    code = ("import resource, sys\n"
            "resource.setrlimit(resource.RLIMIT_AS, (2**30, 2**30))\n"
            "from cablewec.cli import main\n"
            f"sys.exit(main({[str(a) for a in args]!r}))\n")
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=timeout)


def _one_line(r, path):
    assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, r.stderr[-2000:]
    assert r.stderr.startswith(f"cablewec: error: {path}: ")
    return r.stderr


def _sparse(path, size=100 * 2**30):
    with open(path, "wb") as f:
        f.truncate(size)
    return path


def _commands(bad, tmp_path):
    return {
        "caspr bodies": ["import", "caspr", bad, bad, "--out", tmp_path / "r.toml"],
        "robot": ["wec", bad, "--pose", "0,0", "--direction", "+x"],
        "task": ["check", CROSSED, bad],
        "poses": ["map", CROSSED, "--poses", bad],
    }


WHAT = {"caspr bodies": "a CASPR bodies file", "robot": "a robot file", "task": "a task file",
        "poses": "a poses file"}


@posix
@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
@pytest.mark.parametrize("kind", list(WHAT))
def test_dev_zero_is_refused_at_once(tmp_path, kind):
    t0 = time.monotonic()
    r = run_limited(_commands("/dev/zero", tmp_path)[kind])
    err = _one_line(r, "/dev/zero")
    assert f"larger than 64 MB, the most cablewec reads of {WHAT[kind]}" in err
    assert time.monotonic() - t0 < 30
    assert not (tmp_path / "r.toml").exists()


@posix
@pytest.mark.parametrize("kind", list(WHAT))
def test_an_oversized_sparse_file_is_refused_before_it_is_read(tmp_path, kind):
    big = _sparse(tmp_path / "big.dat")
    r = run_limited(_commands(big, tmp_path)[kind])
    assert "larger than 64 MB" in _one_line(r, big)


@posix
def test_a_fifo_without_a_writer_does_not_hang(tmp_path):
    fifo = tmp_path / "robot.toml"
    os.mkfifo(fifo)
    r = run_limited(["wec", fifo, "--pose", "0,0", "--direction", "+x"], timeout=60)
    _one_line(r, fifo)  # read as empty: no model
    xml = tmp_path / "bodies.xml"
    os.mkfifo(xml)
    r = run_limited(["import", "caspr", xml, xml, "--out", tmp_path / "r.toml"], timeout=60)
    assert "not well-formed XML" in _one_line(r, xml)


@posix
def test_a_pipe_that_is_written_is_read_whole(tmp_path):
    """Process substitution (``cablewec wec <(...)``) still works: a FIFO whose writer sends
    the file in pieces, with pauses."""
    fifo = tmp_path / "robot.toml"
    os.mkfifo(fifo)
    data = open(CROSSED, "rb").read()  # noqa: SIM115

    def write():
        with open(fifo, "wb", buffering=0) as f:
            for i in range(0, len(data), 100):
                f.write(data[i:i + 100])
                time.sleep(0.01)

    th = threading.Thread(target=write)
    th.start()
    try:
        assert read_input_bytes(fifo, "a robot file") == data
    finally:
        th.join(10)


@posix
def test_reads_stop_one_byte_past_the_limit(tmp_path, monkeypatch):
    rd, wr = os.pipe()
    written = [0]
    stop = threading.Event()

    def flood():  # an endless writer, as /dev/zero
        try:
            while not stop.is_set():
                written[0] += os.write(wr, b"x" * 4096)
        except OSError:
            pass

    th = threading.Thread(target=flood, daemon=True)
    th.start()
    path = f"/dev/fd/{rd}"
    try:
        with pytest.raises(CablewecError, match=r"larger than 10000 bytes, the most cablewec "
                                                r"reads of a robot file; refused"):
            read_input_bytes(path, "a robot file", limit=10000)
    finally:
        stop.set()
        os.close(rd)  # the writer gets EPIPE
        th.join(10)
        os.close(wr)
    ok = tmp_path / "ok.txt"
    ok.write_bytes(b"y" * 10000)
    assert read_input_bytes(ok, "a robot file", limit=10000) == b"y" * 10000
    ok.write_bytes(b"y" * 10001)
    with pytest.raises(CablewecError, match="larger than 10000 bytes"):
        read_input_bytes(ok, "a robot file", limit=10000)
    assert tol.MAX_INPUT_BYTES == 64 * 2**20


@posix
def test_a_writer_that_sends_nothing_is_not_waited_for_forever(tmp_path, monkeypatch):
    monkeypatch.setattr(reading, "IDLE_SECONDS", 0.3)
    fifo = tmp_path / "poses.csv"
    os.mkfifo(fifo)
    holder = {}
    opened = threading.Event()

    def hold():
        holder["f"] = open(fifo, "wb")  # noqa: SIM115  (opens once the reader has)
        opened.set()

    th = threading.Thread(target=hold, daemon=True)
    th.start()
    # the reader's non-blocking open lets the writer's open finish; then nothing is sent
    fd = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    try:
        assert opened.wait(10)
        with pytest.raises(CablewecError, match=r"poses.csv: sent nothing for 0.3 s"):
            read_input_bytes(fifo, "a poses file")
    finally:
        os.close(fd)
        holder["f"].close()
        th.join(10)


def test_missing_and_directory_inputs_keep_their_messages(tmp_path):
    with pytest.raises(CablewecError, match="no such file"):
        read_input_bytes(tmp_path / "nope.toml", "a robot file")
    with pytest.raises(CablewecError, match="is a directory, not a robot file"):
        read_input_bytes(tmp_path, "a robot file")
