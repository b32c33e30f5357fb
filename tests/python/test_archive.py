"""The run archive read by stock tools: the Python `mcap` reader with CRC
checks, a stock JSON Schema validator, and Rerun's `rerun mcap check`."""

import json
import pathlib
import shutil
import signal
import subprocess
import sys
import time

import jsonschema
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
from mcap.records import Message

from conftest import ROOT, small_config

TOPICS = {
    "/mesh", "/floating_beam", "/landing_beam", "/pressure", "/free_surface",
    "/gear", "/loads", "/modal", "/energy", "/summary",
}


def test_every_message_validates_against_its_embedded_schema(small_archive):
    counts = {}
    with open(small_archive, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        validators = {}
        for channel in summary.channels.values():
            schema = summary.schemas[channel.schema_id]
            assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
            doc = json.loads(schema.data)
            jsonschema.Draft202012Validator.check_schema(doc)
            validators[channel.topic] = jsonschema.Draft202012Validator(doc)
            # The schema in the file is the one in the repository.
            name = channel.topic.strip("/")
            assert schema.data == (ROOT / "schemas" / f"{name}.schema.json").read_bytes()
        for _, channel, message in reader.iter_messages():
            data = json.loads(message.data)
            validators[channel.topic].validate(data)
            assert message.log_time == message.publish_time == data["step"] * 5_000_000
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
        attachments = list(reader.iter_attachments())
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    assert set(counts) == TOPICS
    assert counts["/mesh"] == counts["/summary"] == 1
    assert all(counts[t] == 51 for t in TOPICS - {"/mesh", "/summary"})
    assert [a.name for a in attachments] == ["config.json"]
    config = json.loads(attachments[0].data)
    assert config["time"]["end"] == 0.25
    import hashlib
    assert metadata["landing-fsi"]["config_sha256"] == hashlib.sha256(attachments[0].data).hexdigest()


def test_rerun_mcap_check_reports_no_issues(small_archive):
    rerun = shutil.which("rerun", path=str(pathlib.Path(sys.executable).parent))
    assert rerun, "the pinned rerun-sdk provides the rerun CLI"
    out = subprocess.run([rerun, "mcap", "check", small_archive], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    rows = [line for line in out.stdout.splitlines() if line.strip().startswith(("ok", "warn", "error", "fail"))]
    assert len(rows) == len(TOPICS), out.stdout
    assert all(line.split()[0] == "ok" and line.rstrip().endswith("—") for line in rows), out.stdout


def test_killed_run_leaves_chunks_a_streaming_reader_recovers(binary, tmp_path):
    config = json.loads(small_config(tmp_path).read_text())
    config["water"]["free_surface_elements_per_side"] = 200
    config["touchdown"].update(vx=0.0, ax=0.0)
    config["time"]["end"] = 2000.0
    cfg = tmp_path / "long.json"
    cfg.write_text(json.dumps(config))
    out = tmp_path / "killed.mcap"
    proc = subprocess.Popen([binary, "run", cfg, "-o", out, "-q"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while not out.exists() or out.stat().st_size < 3_000_000:
        assert time.time() < deadline and proc.poll() is None, "the run did not start"
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    steps = []
    with open(out, "rb") as f:
        try:
            for record in StreamReader(f, skip_magic=False).records:
                if isinstance(record, Message):
                    steps.append(json.loads(record.data)["step"])
        except Exception:
            pass  # the cut: everything before it has been read
    assert len(steps) > 50
    # Whole steps, in order, from t = 0: nothing before the cut is lost.
    assert steps[0] == 0 and sorted(steps) == steps
