"""The headline's arithmetic (bench/accuracy/headline.py): interleaving, time to an error,
the table's levels, the verdict, and its section of docs/accuracy.md kept by the full study."""
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench.accuracy import headline as ah  # noqa: E402
from bench.accuracy.report import kept_sections  # noqa: E402
from bench.peers.luxcore import available as luxcore_available  # noqa: E402


def rows(points, knob="samples"):
    return [{"knob": knob, "setting": str(i), "seconds": t, "rmse": e}
            for i, (t, e) in enumerate(points)]


def test_interleave_runs_each_list_in_order_and_side_by_side():
    w = [("samples", str(n), n, n) for n in (4, 1, 16)]
    c = [("cycles", str(n), n, n) for n in (1, 4, 16, 64)]
    order = ah.interleave(w, c)
    assert len(order) == 7
    assert [j[2] for k, j in order if k == "whitted"] == [1, 4, 16]
    assert [j[2] for k, j in order if k == "cycles"] == [1, 4, 16, 64]
    # the dearest of each list runs last of all, the cheapest first
    assert {order[-1][1][2], order[-2][1][2]} == {16, 64}
    assert {order[0][1][2], order[1][1][2]} == {1}


def test_interleave_places_luxcore_beside_the_others():
    w = [("samples", str(n), n, n) for n in (1, 4)]
    c = [("cycles", str(n), n, n) for n in (1, 4)]
    x = [("luxcore", str(n), 10 * n, n) for n in (4, 1)]
    order = ah.interleave(w, c, x)
    assert [j[3] for k, j in order if k == "luxcore"] == [1, 4]
    # each list's cheapest runs first, side by side, whatever its own list's scale
    assert {k for k, _ in order[:3]} == {"whitted", "cycles", "luxcore"}


def test_luxcore_times_and_floor_never_extrapolate():
    spec = ah.Headline((4, 4), 8, (1,), (), 4, (), (1,), levels=(0.05, 0.01, 0.0025))
    result = {"rows": rows([(1.0, 0.04), (4.0, 0.002)]),
              "cycles": rows([(2.0, 0.06), (40.0, 0.002)], "cycles"),
              "luxcore": rows([(1.0, 0.1), (3.0, 0.03), (9.0, 0.006)], "luxcore")}
    result["luxcore"][-1]["setting"] = "512"
    table = {t["level"]: t for t in ah.comparison(result, spec)}
    assert table["0.05"]["lux_ratio"] == pytest.approx(table["0.05"]["lux_s"]
                                                       / table["0.05"]["whitted_s"])
    assert table["0.0025"]["lux_s"] is None and table["0.0025"]["lux_ratio"] is None
    floor = ah.lux_floor(result, spec)
    assert floor["spp"] == 512 and floor["rmse"] == 0.006 and floor["below"] == [0.0025]
    assert not ah.peers_verdict(result)["met"]          # LuxCore never reaches 0.0025


def test_time_to_error_reads_the_pareto_front():
    # a slow point with a worse error is off the front and must not be used
    r = rows([(1.0, 0.04), (2.0, 0.02), (3.0, 0.05), (4.0, 0.01)])
    assert ah.time_to_error(r, 0.02) == pytest.approx(2.0)
    assert ah.time_to_error(r, 0.01) == pytest.approx(4.0)
    assert ah.time_to_error(r, 0.005) is None
    assert ah.time_to_error(r, 0.05) == pytest.approx(1.0)     # already below at the fastest


def test_comparison_levels_and_the_lowest_error_both_reach():
    spec = ah.Headline((4, 4), 8, (1,), (), 4, (), (1,), levels=(0.05, 0.01))
    result = {"rows": rows([(1.0, 0.04), (4.0, 0.008)]),
              "cycles": rows([(1.0, 0.1), (10.0, 0.03), (100.0, 0.009)], "cycles")}
    table = ah.comparison(result, spec)
    assert [t["rmse"] for t in table] == [0.05, 0.01, 0.009]
    assert "lowest both reach" in table[-1]["level"]
    assert all(t["ratio"] == pytest.approx(t["cycles_s"] / t["whitted_s"]) for t in table)


def test_verdict_needs_three_times_at_every_error_down_to_001():
    fast = {"rows": rows([(1.0, 0.06), (2.0, 0.005)]),
            "cycles": rows([(3.5, 0.06), (7.0, 0.005)], "cycles")}
    assert ah.verdict(fast)["met"] and ah.verdict(fast)["min_ratio"] == pytest.approx(3.5)
    slow = {"rows": rows([(1.0, 0.06), (2.0, 0.005)]),
            "cycles": rows([(3.5, 0.06), (5.0, 0.005)], "cycles")}
    assert not ah.verdict(slow)["met"]
    short = {"rows": rows([(1.0, 0.06), (2.0, 0.02)]),         # never reaches 0.01
             "cycles": rows([(30.0, 0.06), (70.0, 0.005)], "cycles")}
    assert not ah.verdict(short)["met"]


def test_the_section_goes_above_the_160x90_headline_and_the_full_study_keeps_it(tmp_path,
                                                                                monkeypatch):
    doc = tmp_path / "accuracy.md"
    doc.write_text("# What accuracy costs in time\n\nintro\n\n## Whitted against Cycles\n\nold\n")
    ah.place_section(doc, ["## Headline", "", "first"])
    ah.place_section(doc, ["## Headline", "", "second"])
    text = doc.read_text()
    assert text.count("<!-- begin accuracy-demo-640 -->") == 1
    assert "second" in text and "first" not in text
    assert text.index("## Headline") < text.index("## Whitted against Cycles")
    kept = kept_sections(doc)
    assert len(kept) == 1 and kept[0].startswith("<!-- begin accuracy-demo-640 -->")
    assert kept[0].endswith("<!-- end accuracy-demo-640 -->")


def test_agreement_is_cycles_at_its_most_samples_against_the_reference():
    result = {"cycles": [{"setting": "16", "rmse": 0.03}, {"setting": "1024", "rmse": 0.004},
                         {"setting": "1", "rmse": 0.2}]}
    assert ah.agreement(result) == {"cycles_samples": 1024, "rmse": 0.004, "agree": True}
    result["cycles"][1]["rmse"] = 0.0567          # the stall issue 25 measured
    assert not ah.agreement(result)["agree"]


def test_the_quick_headline_computes_the_same_light_in_both_renderers():
    """The headline's quick form end to end (Blender and Cycles, about a minute): it fails
    when Cycles at 1024 samples stays further than RMSE 0.005 from Whitted's reference."""
    import json
    import subprocess
    done = subprocess.run([sys.executable, str(ROOT / "bench" / "accuracy" / "study.py"),
                           "--headline", "--quick"], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    doc = json.loads((ROOT / "out" / "accuracy-headline-quick" / "accuracy-demo-640.json")
                     .read_text())
    assert doc["agreement"]["cycles_samples"] == 1024
    assert doc["agreement"]["rmse"] <= ah.AGREEMENT_RMSE
    if not luxcore_available():
        pytest.skip("pyluxcore is not installed: LuxCore's part of the headline not checked "
                    "(Whitted and Cycles were)")
    # LuxCore was checked against Cycles before it was timed, then timed at every setting
    check = doc["luxcore_check"]
    assert check["passed"], check
    assert check["rmse"] <= ah.QUICK_HEADLINE.luxcore_check_rmse
    assert [r["setting"] for r in sorted(doc["luxcore"], key=lambda r: int(r["setting"]))] == [
        str(n) for n in ah.QUICK_HEADLINE.luxcore_samples]
    assert all(r["spp"] >= int(r["setting"]) and r["seconds"] > 0 for r in doc["luxcore"])
    # more samples, less noise: LuxCore's error falls along its series, down to its floor
    errs = [r["rmse"] for r in sorted(doc["luxcore"], key=lambda r: int(r["setting"]))]
    assert errs[-1] < errs[0] / 2
    assert doc["luxcore_floor"]["rmse"] == pytest.approx(errs[-1])
    text = (ROOT / "out" / "accuracy-headline-quick" / "accuracy.md").read_text()
    assert "Checked against Cycles before any timing" in text and "LuxCore's error floor" in text
