"""bench/accuracy/prediction.py in its quick form: every part runs, writes its JSON, plot
and section, and the report's counts come from the rows (the figures are the full run's)."""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench.accuracy.prediction import estimate_table, report_lines, share  # noqa: E402


def test_quick_run_writes_every_part():
    run = subprocess.run([sys.executable, "bench/accuracy/prediction.py", "--quick"], cwd=ROOT,
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    out = ROOT / "out" / "prediction-quick"
    result = json.loads((out / "prediction.json").read_text())
    assert len(result["time"]) == 4 and len(result["target"]) == 6
    assert all(r["predicted"] > 0 and r["measured"] > 0 for r in result["time"])
    assert all(r["samples"] >= 1 and r["measured"] > 0 for r in result["target"])
    assert (out / "images" / "prediction.png").stat().st_size > 10_000
    assert "<!-- begin prediction -->" in (out / "accuracy.md").read_text()


def test_report_counts_what_meets_each_target():
    rows = [{"ratio": 1.1}, {"ratio": 1.6}, {"ratio": 0.6}]
    assert share(rows, lambda r: 0.7 <= r["ratio"] <= 1.3) == "1/3"
    result = {"date": "d", "costs": "defaults",
              "time": [dict(scene="s", size="1x1", predicted=1.0, measured=1.0, ratio=1.0)],
              "target": [dict(scene="s", target=0.05, measured=0.1, ratio=2.0, samples=4)],
              "budget": [dict(scene="s", budget=1.0, refused="too short")],
              "estimate": [dict(scene="s", samples=4, measured=0.1, estimated=0.1)]}
    text = "\n".join(report_lines(result, "p.png"))
    assert "within ±30 %: 1/1" in text and "0.5–1.3 E: 0/1" in text
    assert "refused as shorter than one sample: 1" in text


def test_quick_estimate_rerun_measures_part_4_alone_one_sample_included():
    run = subprocess.run([sys.executable, "bench/accuracy/prediction.py", "--quick",
                          "--estimate"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    out = ROOT / "out" / "prediction-quick"
    result = json.loads((out / "prediction.json").read_text())
    rows = result["estimate"]
    assert len(rows) == 6 and result["estimate_date"]
    for r in rows:
        assert r["estimated"] is not None and r["estimated"] > 0 and r["measured"] > 0
        assert (r["probe_samples"] > 0) == (r["samples"] == 1)
    text = (out / "accuracy.md").read_text()
    assert "| scene | samples | measured RMSE | estimated_rmse |" in text
    assert "with `--estimate`" in text and "error probes" in text


def test_estimate_table_names_a_missing_estimate():
    rows = [dict(scene="s", samples=1, measured=0.1, estimated=None),
            dict(scene="s", samples=4, measured=0.1, estimated=0.12)]
    assert estimate_table(rows)[-2:] == ["| s | 1 | 0.1000 | none | – |",
                                         "| s | 4 | 0.1000 | 0.1200 | 1.20 |"]
