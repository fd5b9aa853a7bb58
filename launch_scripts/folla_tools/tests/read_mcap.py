"""Reads an MCAP file written by folla_record with the Python ``mcap-ros2-support`` reader and
prints what it found as one JSON object on stdout.

    .venv/bin/python launch_scripts/folla_tools/tests/read_mcap.py FILE.mcap

Every message of every channel is decoded (``iter_decoded_messages``); the file must also have
a summary section whose statistics agree with what was decoded. Output:

    {"profile": "ros2", "library": "...", "chunks": N, "message_count": N,
     "channels": {topic: {"schema": "pkg/msg/T", "schema_encoding": "ros2msg",
                          "message_encoding": "cdr"}},
     "topics": {topic: {"count": N, "first": {...}, "last": {...},
                        "log_times": [...], "publish_times": [...]}}}

``first``/``last`` are the decoded messages as JSON (sequences longer than 8 become
``{"len": n, "head": [first 8], "sum": s}``); ``log_times``/``publish_times`` hold at most the
first 20 values (ns). Exit 0 when everything decoded, 1 (with ``BAD ...`` on stderr) when a
message does not decode or the summary disagrees, 2 on usage errors.
"""
import json
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

LONG = 8
TIMES = 20


def to_json(v):
    """A decoded ROS message (dynamic class with __slots__) as plain JSON data."""
    if isinstance(v, (bool, int, float, str)) or v is None:
        return v
    if isinstance(v, (bytes, bytearray)):
        v = list(v)
    if isinstance(v, (list, tuple)) or hasattr(v, "tolist"):
        items = list(v.tolist() if hasattr(v, "tolist") else v)
        if len(items) > LONG:
            out = {"len": len(items), "head": [to_json(x) for x in items[:LONG]]}
            if all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in items):
                out["sum"] = float(sum(items))
            return out
        return [to_json(x) for x in items]
    slots = getattr(v, "__slots__", None)
    if slots:
        return {k: to_json(getattr(v, k)) for k in slots}
    if hasattr(v, "__dict__"):
        return {k: to_json(x) for k, x in vars(v).items() if not k.startswith("_")}
    return repr(v)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    path = sys.argv[1]
    topics = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        summary = reader.get_summary()
        if summary is None or summary.statistics is None:
            print("BAD no summary section with statistics", file=sys.stderr)
            return 1
        channels = {
            c.topic: {
                "schema": summary.schemas[c.schema_id].name,
                "schema_encoding": summary.schemas[c.schema_id].encoding,
                "message_encoding": c.message_encoding,
            }
            for c in summary.channels.values()
        }
        try:
            for _schema, channel, message, ros_msg in reader.iter_decoded_messages():
                t = topics.setdefault(
                    channel.topic,
                    {"count": 0, "first": None, "last": None, "log_times": [], "publish_times": []},
                )
                j = to_json(ros_msg)
                if t["count"] == 0:
                    t["first"] = j
                t["last"] = j
                t["count"] += 1
                if len(t["log_times"]) < TIMES:
                    t["log_times"].append(message.log_time)
                    t["publish_times"].append(message.publish_time)
        except Exception as e:  # noqa: BLE001 - any failure to decode is the finding
            print(f"BAD decoding failed: {type(e).__name__}: {e}", file=sys.stderr)
            return 1
        decoded = sum(t["count"] for t in topics.values())
        stats = summary.statistics
        if stats.message_count != decoded:
            print(f"BAD statistics say {stats.message_count} messages, decoded {decoded}",
                  file=sys.stderr)
            return 1
        by_id = {c.id: c.topic for c in summary.channels.values()}
        for cid, n in stats.channel_message_counts.items():
            got = topics.get(by_id.get(cid), {}).get("count", 0)
            if n != got:
                print(f"BAD channel {by_id.get(cid)}: statistics {n}, decoded {got}",
                      file=sys.stderr)
                return 1
        out = {
            "profile": header.profile,
            "library": header.library,
            "chunks": len(summary.chunk_indexes),
            "message_count": decoded,
            "channels": channels,
            "topics": topics,
        }
    json.dump(out, sys.stdout)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
