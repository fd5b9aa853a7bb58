"""What the Cyclone DDS peer checks share (tests/dds/*.py, the nodes' tests/dds/*.py): one
'PASS: name' / 'FAIL: name — detail' line per check, the closing 'N passed, M failed' line
with the exit code, and the time and orientation helpers of their messages.

    sys.path.insert(0, ".../tests/interop")
    from peer_checks import check, finish, results, secs, stamp, quat
"""
import math

from ros_types import Quaternion, Time

# Every check's outcome, in order (shared: `if not all(results)` sees every check so far).
results = []


def check(name, ok, detail=""):
    results.append(bool(ok))
    print(f"{'PASS' if ok else 'FAIL'}: {name}{' — ' + detail if detail else ''}", flush=True)


def finish():
    """Prints 'N passed, M failed'; the exit code (1 on any failure)."""
    passed = sum(results)
    failed = len(results) - passed
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


def secs(t):
    """builtin_interfaces/Time → s."""
    return t.sec + t.nanosec * 1e-9


def stamp(t):
    """s → builtin_interfaces/Time."""
    s = math.floor(t)
    return Time(int(s), int(round((t - s) * 1e9)) % 1_000_000_000)


def quat(yaw):
    """A rotation by `yaw` about z."""
    return Quaternion(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
