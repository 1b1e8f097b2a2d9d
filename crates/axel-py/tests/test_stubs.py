"""The type stubs describe the built module (mypy.stubtest), so editors and type checkers
see what is really there."""

import pathlib
import subprocess
import sys

from conftest import peer

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / "python"
ALLOWLIST = pathlib.Path(__file__).resolve().parents[1] / "stubtest-allowlist.txt"


def test_stubs_match_the_compiled_module():
    peer("mypy")  # skips locally when missing; with CI=true a missing mypy fails
    result = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "axel._axel", "--concise", "--allowlist", str(ALLOWLIST)],
        capture_output=True,
        text=True,
        cwd=PACKAGE,
    )
    assert result.returncode == 0, result.stdout + result.stderr
