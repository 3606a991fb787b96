"""Test helper: the bad-input contract every ``ngf`` command keeps.

Exit status 2; the message names the field (and, where given, the value or the allowed
range); its last line is the one-line error (argparse prints its usage before it); no
traceback; nothing written; found by validation alone (within seconds).
"""

import time

from ngf import cli


def run(argv) -> int:
    """``cli.main`` with argparse's SystemExit turned into its exit status."""
    try:
        return cli.main(argv)
    except SystemExit as exc:
        return exc.code


def assert_bad_input(capsys, argv, words, out=None) -> str:
    """Run ``ngf ARGV`` and check the contract (``out``: its ``--out``, which must not exist
    afterwards); returns stderr."""
    start = time.perf_counter()
    assert run(argv) == 2
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err + captured.out
    missing = [w for w in words if w not in captured.err]
    assert not missing, (missing, captured.err)
    assert "error:" in captured.err.strip().splitlines()[-1]
    assert time.perf_counter() - start < 5  # validation only
    if out is not None:
        assert not out.exists()
    return captured.err
