"""bench/performance/startup.py's report: each figure against its target."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from bench.performance.startup import report  # noqa: E402


def figures(cold, ready, predicted, no_predict):
    process = lambda wall: {"wall_s": wall, "cpu_s": wall * 0.9, "best_wall_s": wall}  # noqa: E731
    return {"date": "2026-12-24", "load_before": "load 1", "load_after": "load 2",
            "compile": {"cold_s": cold, "cold_cpu_s": cold, "warm_check_s": 0.4,
                        "ready_and_32x18_s": ready, "cold_in_process_s": cold},
            "process": {"predicted": process(predicted), "no_predict": process(no_predict),
                        "sys_exit": process(1.1), "os_exit": process(0.7)}}


def test_each_row_says_met_only_within_its_target():
    rows = {line.split("|")[1].strip(): line for line in
            report(figures(41.0, 0.25, 0.9, 0.55)) if line.startswith("| ")}
    assert rows["first compile, the add-on's background process, empty cache"].endswith(
        "| not met |")
    assert rows["a process ready from the cache and through a 32x18 render"].endswith("| met |")
    assert rows["`python -m core render` 64x36, whole process"].endswith("| not met |")
    assert rows["the same with `--no-predict`"].endswith("| met |")


def test_another_checkout_s_process_rows_sit_beside_this_one_s():
    m = figures(41.0, 0.25, 0.9, 0.55)
    m["against"] = "abc1234"
    m["process"] |= {"against_predicted": {"wall_s": 1.25, "cpu_s": 1.1, "best_wall_s": 1.2},
                     "against_no_predict": {"wall_s": 1.05, "cpu_s": 1.0, "best_wall_s": 1.0}}
    lines = report(m)
    assert any("`abc1234`" in line for line in lines)
    assert "| with the prediction | 0.90 | 1.25 |" in lines
    assert "| `--no-predict` | 0.55 | 1.05 |" in lines
    assert not any("abc1234" in line for line in report(figures(41.0, 0.25, 0.9, 0.55)))


def test_processes_alternate_between_the_checkouts(monkeypatch):
    from bench.performance import startup
    order = []
    monkeypatch.setattr(startup, "timed", lambda cmd, cwd=None: order.append(cmd) or (1.0, 1.0))
    out = startup.alternating({"a": ("A", None), "b": ("B", None)}, runs=3)
    assert order == ["A", "B"] * 3
    assert out["a"]["wall_s"] == out["b"]["wall_s"] == 1.0
