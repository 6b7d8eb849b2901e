"""The answer first: the head of report.md on the committed fixture run holds, per grain, the
% removed at the end with the experiment beside it, the AHI, the time to the target and the
kernels dehulled, each with its interval and its flags; compare and the report flag what the
run leaves of what validation checked, and the comparison tests against the interval."""

import re

import numpy as np
import pytest

from pp_paths import PAPER_DATA, RUN_SMALL
from tadd_post import cli, experiments, report
from tadd_post.runs import Run


def _row(head, grain):
    rows = [l for l in head if l.startswith(f"| {grain} |")]
    assert len(rows) == 1, f"no row of {grain} in the first 25 lines"
    return [c.strip() for c in rows[0].strip("|").split("|")]


def test_the_first_25_lines_of_the_report_hold_the_answers(run_copy):
    path = report.write_report(run_copy, experiments.load(PAPER_DATA))
    text = path.read_text()
    head = text.splitlines()[:25]
    header = _row(head, "grain")
    assert header[:6] == ["grain", "% removed at 240 s", "experiment", "AHI (s)",
                          "time to 8.5 % (s)", "% dehulled"]
    rem = Run(RUN_SMALL).removal()
    for grain, kernels in (("sorghum", 3), ("millet", 4)):
        cells = dict(zip(header, _row(head, grain)))
        d = rem[rem["grain"] == grain]
        mean = d.groupby("t_s")["pct_removed"].mean()
        # the % removed at the end: the cups' mean, +- an interval
        m = re.fullmatch(r"([0-9.]+) % \+- ([0-9.]+)", cells["% removed at 240 s"])
        assert m and float(m.group(1)) == pytest.approx(mean.loc[240.0], abs=0.006)
        assert float(m.group(2)) > 0
        # the AHI: the mean curve's crossing of 1 %, worked out here
        t, y = mean.index.to_numpy(float), mean.to_numpy(float)
        k = int(np.argmax(y >= 1.0))
        t1 = t[k - 1] + (1.0 - y[k - 1]) * (t[k] - t[k - 1]) / (y[k] - y[k - 1])
        m = re.fullmatch(r"([0-9.]+) s \+- ([0-9.]+)", cells["AHI (s)"])
        assert m and float(m.group(1)) == pytest.approx(t1, rel=1e-3)
        # the target is not reached by the fixture's 240 s: said so, never a straight line
        assert cells["time to 8.5 % (s)"].startswith("not reached")
        assert re.match(r"[0-9.]+ % at ", cells["% dehulled"])
        # its flag: kernels per cup far below what was validated, in the first 25 lines
        assert any(l.startswith(f"- {grain}: FLAG kernels per cup {kernels} kernels") for l in head)
    s_cells = dict(zip(header, _row(head, "sorghum")))
    assert "8.5 % (weighed" in s_cells["experiment"]
    # the options table at the end
    assert re.findall(r"^## (.+)$", text, re.M)[-1] == "Options of the run"
    assert "| option | value |" not in "\n".join(head)


def test_compare_and_the_report_flag_and_test_against_the_interval(run_copy, capsys):
    assert cli.main(["compare", str(run_copy)]) == 0
    out = capsys.readouterr().out
    assert "FLAG, sorghum: kernels per cup 3 kernels: outside the checked 63-120 kernels" in out
    path = report.write_report(run_copy, experiments.load(PAPER_DATA))
    text = path.read_text()
    cmp = text[text.index("## Comparison with the experiments"):
               text.index("## The TADD's answers")]
    assert "- FLAG, millet: kernels per cup 4 kernels" in cmp
    # the paper's values have no replicate scatter: every row tested by the interval
    rows = [l for l in cmp.splitlines() if l.startswith("| sorghum |") or l.startswith("| millet |")]
    assert rows and all("| interval |" in l for l in rows)
    assert all(("inside the 95 %" in l) != ("outside the 95 %" in l) for l in rows)


def test_the_first_lines_of_predicts_answer_hold_the_answers(tmp_path, capsys):
    """predict --reuse on the fixture run as its one seed: answer.txt leads with the answers."""
    import shutil
    out = tmp_path / "p"
    shutil.copytree(RUN_SMALL, out / "seed1")
    assert cli.main(["predict", "sorghum", "--reuse", "--out", str(out), "--seeds", "1",
                     "--time", "240", "--lab-ahi", "30+-2", "--full-dem"]) == 0
    head = (out / "answer.txt").read_text().splitlines()[:25]
    text = "\n".join(head)
    rem = Run(RUN_SMALL).removal()
    mean = rem[rem["grain"] == "sorghum"].groupby("t_s")["pct_removed"].mean()
    m = re.search(r"^% removed at 240 s: ([0-9.]+) % \+- ([0-9.]+) .*experiment: .*8\.5 % "
                  r"\(weighed", text, re.M)
    assert m and float(m.group(1)) == pytest.approx(mean.loc[240.0], abs=0.006)
    assert re.search(r"^AHI \(time to 1 %\) of the model: [0-9.]+ s \+- [0-9.]+$", text, re.M)
    assert re.search(r"^sorghum: the lab's AHI: 30 s \+- 2 s; the model's minus the lab's "
                     r"[+-][0-9.]+ s, (inside|outside) the 95 % interval", text, re.M)
    assert "time to 8.5 % removed: not reached (8.11 % at 240 s)" in text
    assert re.search(r"^kernels dehulled: [0-9.]+ % at ", text, re.M)
    assert "sorghum: FLAG kernels per cup 3 kernels: outside the checked 63-120" in text


def test_the_answers_give_brokens_and_fines_when_breakage_is_on(run_copy):
    """With breakage.txt (-var breakage 1), the head gives each grain's brokens and fines at the
    end: the mean of its cups +- the 95 % interval of that mean (Student's t of 3 cups),
    worked out here."""
    from scipy import stats
    info = run_copy / "run_info.txt"
    info.write_text(info.read_text() + "breakage 1\n")
    broken = {1: 10.0, 2: 20.0, 3: 30.0, 4: 1.0, 5: 2.0, 6: 6.0}
    fines = {1: 0.1, 2: 0.2, 3: 0.3, 4: 0.0, 5: 0.1, 6: 0.2}
    cols = ["TimeStep", "v_t_dehull", "v_fines_all", "v_fines_pct_all"]
    for k in range(1, 7):
        cols += [f"v_{q}_cup{k}" for q in ("broken", "broken_pct", "fines", "fines_pct",
                                           "fractures")]
    rows = []
    for step, t, f in ((14000, 0.0, 0.0), (20000, 240.0, 1.0)):
        row = [step, t, 0.0, 0.0]
        for k in range(1, 7):
            row += [1, f * broken[k], 1e-6, f * fines[k], 1]
        rows.append(" ".join(f"{v:g}" for v in row))
    (run_copy / "breakage.txt").write_text("# Time-averaged data for fix breakage\n# "
                                           + " ".join(cols) + "\n" + "\n".join(rows) + "\n")
    text = report.write_report(run_copy, experiments.load(PAPER_DATA)).read_text()
    head = text.splitlines()[:25]
    header = _row(head, "grain")
    assert "brokens, fines" in header
    for grain, cups in (("sorghum", (1, 2, 3)), ("millet", (4, 5, 6))):
        cell = dict(zip(header, _row(head, grain)))["brokens, fines"]
        b, f = np.array([broken[k] for k in cups]), np.array([fines[k] for k in cups])
        hb = stats.t.ppf(0.975, 2) * b.std(ddof=1) / np.sqrt(3)
        hf = stats.t.ppf(0.975, 2) * f.std(ddof=1) / np.sqrt(3)
        assert cell.startswith(f"brokens {b.mean():.3g} % +- {hb:.2g}, fines {f.mean():.3g} % "
                               f"+- {hf:.2g}"), cell
    assert "FLAG breakage on" in "\n".join(head)


def test_compare_flags_the_modulus_the_run_used_its_disk_speed_and_the_coat(run_copy, capsys):
    """After calibrate --ahi a cup's modulus is its fitted one (run_info shear_modulus_cupK): the
    flag reads it, not the preset's; a disk speed off 1500 rpm and a removal past the checked
    point of the coat (sorghum 8.3 % + 0.2 pp) are flagged too, each widening by its rule."""
    import math
    info = run_copy / "run_info.txt"
    text = info.read_text().replace("rpm 1500", "rpm 1000")
    info.write_text(text + "".join(f"shear_modulus_cup{k} 1.426e9\n" for k in (1, 2, 3))
                    + "hull_cup1 0.05\nhull_cup2 0.05\nhull_cup3 0.05\n")
    assert cli.main(["compare", str(run_copy)]) == 0
    out = capsys.readouterr().out
    n = math.log2(1426 / 1000)
    assert (f"FLAG, sorghum: modulus of rigidity used 1426 MPa: outside the checked 900-1000 "
            f"MPa; the discrepancy widened by {n:.2g} discrepancies") in out
    assert "FLAG, millet: modulus of rigidity used" not in out     # its preset's 900 MPa
    assert f"FLAG, millet: disk speed 1000 rpm: outside the checked 1500 rpm; the discrepancy " \
           f"widened by {math.log2(1.5):.2g}" in out
    # sorghum's cups hold a 5 % coat here: 8.11 % at the end is past 5 % + 0.2 pp
    assert "FLAG, sorghum: removal 8.11 %: outside 5.2 %" in out
