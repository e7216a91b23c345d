"""cantools peer of the CAN codec test (bridges/tests/can_cantools.rs).

Reads a JSON request on stdin:
  {"dbc": PATH,
   "ours": [{"id": int, "data": hex, "expected": {signal: value}}],   # frames our codec encoded
   "encode": [{"name": message, "values": {signal: value}}]}          # for cantools to encode
Decodes every "ours" frame with cantools from the DBC and checks each
signal against the expected physical value within half its resolution;
encodes every "encode" message with cantools. Writes a JSON answer on
stdout: {"layout": [...], "encoded": [{"id", "data", "fd"}], "checked": n}.
Exits 1 with the mismatches on stderr when a decoded value is off.
"""
import json
import sys

import cantools


def main():
    req = json.load(sys.stdin)
    db = cantools.database.load_file(req["dbc"])
    bad = []
    checked = 0
    for f in req["ours"]:
        msg = db.get_message_by_frame_id(f["id"])
        got = msg.decode(bytes.fromhex(f["data"]), decode_choices=False, scaling=True)
        for name, want in f["expected"].items():
            sig = msg.get_signal_by_name(name)
            tol = abs(sig.scale) / 2 + 1e-9
            checked += 1
            if abs(got[name] - want) > tol:
                bad.append(f"{msg.name}.{name}: cantools {got[name]} vs expected {want} (tol {tol})")
    encoded = []
    for e in req["encode"]:
        msg = db.get_message_by_name(e["name"])
        data = msg.encode(e["values"], scaling=True, strict=True)
        encoded.append({"id": msg.frame_id, "data": data.hex(), "fd": bool(msg.is_fd)})
    layout = [
        {
            "name": m.name,
            "id": m.frame_id,
            "length": m.length,
            "fd": bool(m.is_fd),
            "signals": [
                [s.name, s.start, s.length, s.is_signed, float(s.scale), float(s.offset)]
                for s in m.signals
            ],
        }
        for m in db.messages
    ]
    json.dump({"layout": layout, "encoded": encoded, "checked": checked}, sys.stdout)
    if bad:
        print("\n".join(bad), file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
