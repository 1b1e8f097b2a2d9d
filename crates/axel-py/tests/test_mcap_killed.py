"""A recording killed with SIGKILL reads back with the reference MCAP reader (the ``mcap``
package, the one Foxglove's own tools build on), both through ``make_reader`` on the file
and through ``NonSeekingReader`` on the stream, up to the last flushed chunk.

Before the recorder buffered its chunks, the last chunk of a killed file carried a
placeholder length (2^64 - 1) and these readers yielded no message at all."""

import json
import os
import pathlib
import signal
import subprocess
import time

import pytest

from conftest import peer
from test_hw import axel_cli

def cli_or_skip() -> str:
    cli = axel_cli()
    if cli is None:
        if os.environ.get("CI") == "true":
            pytest.fail("no axel program in CI (scripts/test's cargo test builds target/debug/axel)")
        pytest.skip("no target/debug/axel (run `cargo build`)")
    return cli


# Growths of the file closer than this are one flush's writes (FLUSH_EVERY is 0.5 s).
SAME_FLUSH_S = 0.1


def killed_recording(tmp_path: pathlib.Path, run_s: float) -> tuple[pathlib.Path, int]:
    """Starts a real-time `axel hw sim --record`, kills it with SIGKILL `run_s` seconds
    after its file appeared; returns the file and how many times it grew (flushes seen).

    One flush writes a chunk of some 600 kB and its message indexes, which a poll can see
    half done (the file's size grows as the writes land): growths less than `SAME_FLUSH_S`
    apart count as one flush (flushes come every 0.5 s)."""
    path = tmp_path / "killed.mcap"
    child = subprocess.Popen(
        [cli_or_skip(), "hw", "sim", "--realtime", "--seconds", "600", "--quiet", "--record", str(path)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 30.0
        while not path.exists():
            assert child.poll() is None, "the recorder ended before writing its file"
            assert time.monotonic() < deadline, "the recorder wrote no file in 30 s"
            time.sleep(0.01)
        created, size, growths, last_growth = time.monotonic(), -1, 0, -1.0
        while (t := time.monotonic()) - created < run_s:
            now = path.stat().st_size
            if now != size:
                growths += t - last_growth >= SAME_FLUSH_S
                last_growth = t
            size = now
            time.sleep(0.01)
        child.send_signal(signal.SIGKILL)
    finally:
        child.kill()
        child.wait()
    return path, growths


def test_a_killed_recording_reads_back_with_the_reference_reader(tmp_path):
    mcap_reader = peer("mcap.reader")
    mcap_records = peer("mcap.records")
    mcap_stream = peer("mcap.stream_reader")
    path, growths = killed_recording(tmp_path, run_s=4.0)
    assert growths >= 3, f"the recorder flushed {growths} times in 4 s (every 0.5 s nominal)"

    # Both reference readers, with their defaults (time order, summary looked for).
    with open(path, "rb") as f:
        seeking = [(c.topic, m.log_time) for _, c, m in mcap_reader.make_reader(f).iter_messages()]
    with open(path, "rb") as f:
        streamed = [
            (c.topic, m.log_time) for _, c, m in mcap_reader.NonSeekingReader(f).iter_messages()
        ]
    assert seeking, "the reference reader found no message in the killed file"
    assert streamed == seeking

    # Every message the file's complete chunks hold, counted from the writer's own message
    # index records (written after each chunk, apart from its content), is read back.
    with open(path, "rb") as f:
        records = list(mcap_stream.StreamReader(f, emit_chunks=True, validate_crcs=True).records)
    chunks = [r for r in records if isinstance(r, mcap_records.Chunk)]
    indexed = sum(
        len(r.records) for r in records if isinstance(r, mcap_records.MessageIndex)
    )
    assert len(chunks) >= growths - 1, f"{len(chunks)} chunks after {growths} flushes"
    assert indexed == len(seeking)
    assert isinstance(records[-1], mcap_records.Footer) and records[-1].summary_start == 0

    # Our own tolerant reader (the mcap crate's stream, `axel hw log`) sees the same and
    # knows the file was not closed.
    log = json.loads(
        subprocess.run(
            [cli_or_skip(), "hw", "log", "--json", str(path)], check=True, capture_output=True
        ).stdout
    )
    assert log["complete"] is False
    assert sum(t["count"] for t in log["topics"]) == len(seeking)
    telemetry = [t for topic, t in seeking if topic == "/axel/telemetry"]
    assert telemetry == sorted(telemetry) and len(telemetry) > 10
