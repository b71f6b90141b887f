#!/usr/bin/env python3
"""Read declutter recordings with the official Python MCAP reader (an independent client).

Usage: python3 tests/clients/check_mcap.py FILE.mcap [FILE.mcap ...]

Needs `pip install mcap==1.6.0 mcap-protobuf-support==0.6.0`. For every file it validates
every CRC (stream read), checks the channels, schemas and encodings, decodes every message
with the schemas stored in the file (protobuf FileDescriptorSets, JSON), checks the summary's
message counts against what was read, that log times never go backwards per topic, and that
the metadata and attachments are there. It also replays every entity topic under a viewer's
seek rule — at every message time, between them and past the end, the last message at or
before that time taken alone must show exactly the entities that playing from the start
shows — and checks that the last /scene and /gripper messages come after the last event
(the final state held), and that every object on /scene and /gripper is drawn as the solid of
its shape in the scene.json attachment (a disc a cylinder of its diameter, a box a cube of its
size, a polygon a triangle list of its prism), with a unit orientation. /progress is checked the same way: after a seek anywhere, its last
message alone counts every event so far, carries the latest 20 with their Log texts and
times, and A and B as /metrics says. Exits 1 with one line per problem.
"""

import json
import sys

from mcap.decoder import DecoderFactory as _Base
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory

EXPECTED = {
    "/table": ("protobuf", "foxglove.SceneUpdate", "protobuf"),
    "/tf": ("protobuf", "foxglove.FrameTransforms", "protobuf"),
    "/scene": ("protobuf", "foxglove.SceneUpdate", "protobuf"),
    "/gripper": ("protobuf", "foxglove.SceneUpdate", "protobuf"),
    "/plan": ("protobuf", "foxglove.SceneUpdate", "protobuf"),
    "/events": ("protobuf", "foxglove.Log", "protobuf"),
    "/metrics": ("json", "declutter.Metrics", "jsonschema"),
    "/progress": ("json", "declutter.Progress", "jsonschema"),
    "/digest": ("json", "declutter.StateDigest", "jsonschema"),
}
RECENT_EVENTS = 20
METADATA_KEYS = {"planner", "scene", "seed", "declutter_version", "config", "metrics",
                 "digest_format", "digest_every"}


ENTITY_TOPICS = ("/table", "/scene", "/gripper", "/plan")
DELETE_ALL = 1


def apply(state, update):
    """Apply a SceneUpdate the way a viewer does: deletions, then entities replace by id."""
    for d in update.deletions:
        if d.type == DELETE_ALL:
            state.clear()
        else:
            state.pop(d.id, None)
    for e in update.entities:
        state[e.id] = e.SerializeToString(deterministic=True)


def solid_problems(path, scene, updates):
    """Each drawn object's solid is its shape's, of the right size, with a unit quaternion."""
    shapes = {o["id"]: o.get("shape") or {"disc": {"radius": o["radius"]}} for o in scene["objects"]}
    problems = []
    for topic in ("/scene", "/gripper"):
        for _t, update in updates[topic]:
            for e in update.entities:
                if not e.id.startswith("object/"):
                    continue
                oid = e.id[len("object/"):]
                kind, spec = next(iter(shapes[oid].items()))
                solids = {"disc": list(e.cylinders), "box": list(e.cubes),
                          "polygon": list(e.triangles)}
                drawn = [k for k, v in solids.items() if v]
                if drawn != [kind] or len(solids[kind]) != 1:
                    problems.append(f"{path}: {e.id} ({kind}) drawn as {drawn}")
                    return problems
                solid = solids[kind][0]
                q = solid.pose.orientation
                if abs(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w - 1.0) > 1e-9:
                    problems.append(f"{path}: {e.id} orientation {q} is not a unit quaternion")
                if kind == "disc" and abs(solid.size.x - 2 * spec["radius"]) > 1e-12:
                    problems.append(f"{path}: {e.id} cylinder {solid.size.x} wide, not {2 * spec['radius']}")
                if kind == "box" and (abs(solid.size.x - spec["size"][0]) > 1e-12
                                      or abs(solid.size.y - spec["size"][1]) > 1e-12):
                    problems.append(f"{path}: {e.id} cube {solid.size} for a box {spec['size']}")
                if kind == "polygon":
                    n = len(spec["vertices"])
                    if len(solid.points) != 3 * (n - 2) + 6 * n:
                        problems.append(f"{path}: {e.id} prism of {len(solid.points)} points for {n} vertices")
    return problems


def seek_problems(path, updates):
    """Compare, per entity topic, playback from the start with the last message alone."""
    problems = []
    times = sorted({t for msgs in updates.values() for t, _ in msgs})
    seeks = sorted(set(times) | {(a + b) // 2 for a, b in zip(times, times[1:])}
                   | {times[-1] + 1_000_000_000} if times else set())
    for topic in ENTITY_TOPICS:
        msgs = updates.get(topic, [])
        played, nxt = {}, 0
        for t in seeks:
            while nxt < len(msgs) and msgs[nxt][0] <= t:
                apply(played, msgs[nxt][1])
                nxt += 1
            alone = {}
            if nxt:
                apply(alone, msgs[nxt - 1][1])
            if played != alone:
                problems.append(f"{path}: {topic} after a seek to {t} ns shows "
                                f"{sorted(alone)} instead of {sorted(played)}")
                break
    return problems


def progress_problems(path, events, progress, metrics):
    """After a seek to any time, the last /progress message alone tells the episode so far:
    every event up to then counted, the latest 20 with their times and Log texts, and the
    counts of the last /metrics message; the episode's end is held (done, after the last
    event)."""
    problems = []
    times = sorted({t for t, _ in events} | {t for t, _ in progress})
    seeks = sorted(set(times) | {(a + b) // 2 for a, b in zip(times, times[1:])})
    for t in seeks:
        shown = [m for mt, m in progress if mt <= t]
        if not shown:
            problems.append(f"{path}: no /progress message at or before {t} ns")
            break
        p = shown[-1]
        happened = [e for et, e in events if et <= t]
        want = [(e.timestamp.seconds * 10**9 + e.timestamp.nanos, e.message)
                for e in happened[-RECENT_EVENTS:]]
        got = [(round(x["t"] * 1e9), x["text"]) for x in p["recent_events"]]
        if p["events_total"] != len(happened) or got != want:
            problems.append(f"{path}: /progress after a seek to {t} ns shows "
                            f"{p['events_total']} events {got[-2:]} instead of "
                            f"{len(happened)} {want[-2:]}")
            break
        m = [x for mt, x in metrics if mt <= t][-1]
        if (p["A"], p["B"]) != (m["A"], m["B"]):
            problems.append(f"{path}: /progress at {t} ns has A, B = {p['A']}, {p['B']}; "
                            f"/metrics {m['A']}, {m['B']}")
            break
        if sum(p["b_by_stage"].values()) != p["B"]:
            problems.append(f"{path}: /progress at {t} ns: B by stage {p['b_by_stage']} != B")
            break
    last_t, last = progress[-1]
    if not last["done"] or last_t <= max(t for t, _ in events):
        problems.append(f"{path}: the final state is not held after the last event")
    return problems


class JsonDecoderFactory(_Base):
    def decoder_for(self, message_encoding, schema):
        if message_encoding == "json":
            return lambda data: json.loads(data)
        return None


def check(path):
    problems = []
    with open(path, "rb") as f:
        records = sum(1 for _ in StreamReader(f, validate_crcs=True).records)
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[ProtobufDecoderFactory(), JsonDecoderFactory()])
        summary = reader.get_summary()
        if summary is None or summary.statistics is None:
            return [f"{path}: no summary or statistics"]
        topics = {}
        for ch in summary.channels.values():
            schema = summary.schemas.get(ch.schema_id)
            topics[ch.topic] = (ch.message_encoding, schema.name if schema else None,
                                schema.encoding if schema else None)
        if topics != EXPECTED:
            problems.append(f"{path}: channels {topics} != {EXPECTED}")
        counts, last_time, scene_entities = {}, {}, 0
        final_metrics = None
        events, progress, metrics = [], [], []
        updates = {t: [] for t in ENTITY_TOPICS}
        for _schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
            topic = channel.topic
            counts[channel.id] = counts.get(channel.id, 0) + 1
            if message.log_time < last_time.get(topic, 0):
                problems.append(f"{path}: {topic} log_time goes backwards at {message.log_time}")
            last_time[topic] = message.log_time
            if topic in ENTITY_TOPICS:
                updates[topic].append((message.log_time, decoded))
                for e in decoded.entities:
                    if e.frame_id != "table":
                        problems.append(f"{path}: entity {e.id} in frame {e.frame_id!r}")
            if topic == "/scene":
                scene_entities += len(decoded.entities)
            elif topic == "/metrics":
                final_metrics = decoded
                metrics.append((message.log_time, decoded))
            elif topic == "/events":
                events.append((message.log_time, decoded))
            elif topic == "/progress":
                progress.append((message.log_time, decoded))
        if counts != dict(summary.statistics.channel_message_counts):
            problems.append(f"{path}: counts read {counts} != summary "
                            f"{dict(summary.statistics.channel_message_counts)}")
        if scene_entities == 0:
            problems.append(f"{path}: /scene draws nothing")
        for topic in ENTITY_TOPICS:
            updates[topic].sort(key=lambda m: m[0])
        problems += seek_problems(path, updates)
        problems += progress_problems(path, events, progress, metrics)
        end = last_time.get("/events", 0)
        for topic in ("/scene", "/gripper"):
            if last_time.get(topic, -1) < end:
                problems.append(f"{path}: the last {topic} message ({last_time.get(topic)}) "
                                f"comes before the last event ({end})")
        if not final_metrics or not {"t", "A", "B", "A_plus_B"} <= final_metrics.keys():
            problems.append(f"{path}: last /metrics message {final_metrics!r}")
        metadata = list(reader.iter_metadata())
        if [m.name for m in metadata] != ["declutter"] or set(metadata[0].metadata) != METADATA_KEYS:
            problems.append(f"{path}: metadata {[(m.name, sorted(m.metadata)) for m in metadata]}")
        else:
            recorded = json.loads(metadata[0].metadata["metrics"])
            if final_metrics and (recorded["relocated"], recorded["collisions"]) != (
                final_metrics["A"], final_metrics["B"]):
                problems.append(f"{path}: final /metrics {final_metrics} != metadata {recorded}")
        attachments = {a.name: a.data for a in reader.iter_attachments()}
        names = sorted(attachments)
        if names != ["plan.json", "scene.json"]:
            problems.append(f"{path}: attachments {names}")
        else:
            problems += solid_problems(path, json.loads(attachments["scene.json"]), updates)
        if not problems:
            n = sum(counts.values())
            seeks = sum(len(m) for m in updates.values())
            print(f"{path}: ok ({records} records, {n} messages, {scene_entities} scene entities, "
                  f"seek rule held on {len(ENTITY_TOPICS)} entity topics, {seeks} updates, "
                  f"/progress whole after every seek over {len(events)} events)")
    return problems


def main():
    if len(sys.argv) < 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    problems = []
    for path in sys.argv[1:]:
        try:
            problems += check(path)
        except Exception as e:  # a reader error is a finding, not a crash
            problems.append(f"{path}: {type(e).__name__}: {e}")
    for p in problems:
        print(p, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
