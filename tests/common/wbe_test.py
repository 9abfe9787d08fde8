"""What the Python tests that drive wbe processes share (tests/dds, tests/pipeline).

    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
    from wbe_test import fail
"""

import sys


def fail(message, *procs):
    """Kills those of `procs` (subprocess.Popen, or None) still running, prints "FAIL: message"
    on stderr and exits with status 1."""
    for p in procs:
        if p is not None and p.poll() is None:
            p.kill()
    print("FAIL: " + message, file=sys.stderr)
    sys.exit(1)
