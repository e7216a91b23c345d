#!/usr/bin/env python3
"""Peer check: read an MCAP recording of catenary-realtime with the PyPI `mcap` package.

Usage: read_mcap.py FILE TOPIC COUNT

Checks that TOPIC has a `jsonschema` schema and `json` messages, that every message
decodes as JSON, that there are exactly COUNT messages, that sequence numbers are
consecutive and log times strictly increasing. Prints a short summary; exits 1 on any
mismatch (each one printed), 2 on bad usage.
"""

import json
import sys

from mcap.reader import make_reader


def main(argv):
    if len(argv) != 4:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    path, topic, expected = argv[1], argv[2], int(argv[3])
    problems = []
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        if summary is None:
            print(f"{path}: no summary section", file=sys.stderr)
            return 1
        channels = [c for c in summary.channels.values() if c.topic == topic]
        if len(channels) != 1:
            topics = sorted(c.topic for c in summary.channels.values())
            print(f"{path}: {len(channels)} channels on {topic!r} (topics: {topics})", file=sys.stderr)
            return 1
        channel = channels[0]
        schema = summary.schemas.get(channel.schema_id)
        if schema is None:
            problems.append(f"channel {topic!r} has no schema")
        else:
            if schema.encoding != "jsonschema":
                problems.append(f"schema encoding {schema.encoding!r}, expected 'jsonschema'")
            try:
                json.loads(schema.data)
            except ValueError as e:
                problems.append(f"schema is not JSON: {e}")
        if channel.message_encoding != "json":
            problems.append(f"message encoding {channel.message_encoding!r}, expected 'json'")

        count = 0
        first = last = None
        prev_seq = prev_log = None
        for _schema, _channel, message in reader.iter_messages(topics=[topic], log_time_order=True):
            try:
                value = json.loads(message.data)
            except ValueError as e:
                problems.append(f"message {count}: not JSON: {e}")
                break
            if first is None:
                first = value
            last = value
            if prev_seq is not None and message.sequence != prev_seq + 1:
                problems.append(f"message {count}: sequence {message.sequence} after {prev_seq}")
            if prev_log is not None and message.log_time <= prev_log:
                problems.append(f"message {count}: log time {message.log_time} after {prev_log}")
            prev_seq, prev_log = message.sequence, message.log_time
            count += 1
        if count != expected:
            problems.append(f"{count} messages on {topic!r}, expected {expected}")
        metadata = sorted(m.name for m in reader.iter_metadata())

    print(f"{path}: topic {topic!r}: {count} messages, schema {schema.name if schema else None!r}, "
          f"metadata records {metadata}")
    print(f"  first: {json.dumps(first)}")
    print(f"  last:  {json.dumps(last)}")
    for p in problems:
        print(f"MISMATCH: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
