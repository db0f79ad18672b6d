"""``simbench compare``: the paired difference of two methods' verdicts in one run."""

import json

from simbench.cli import main


def _run(tmp_path):
    """A two-case run: A misgrades obstacle 2 of case 1 as SAFE (false-safe) and flags a
    false detection in case 2; B grades everything right."""
    def v(graded, fd):
        fs = sum(p > t for _, t, p in graded)
        fa = sum(p < t for _, t, p in graded)
        return {"verdict": {"top": {"graded": graded, "false_safe": fs, "false_alarm": fa,
                                    "false_detections": fd,
                                    "costs": {"false_safe": 5.0, "false_alarm": 1.0}}}}
    cases = {"c1": {"label": "one", "metrics": {"A": v([[1, 0, 0], [2, 1, 2]], 0),
                                                "B": v([[1, 0, 0], [2, 1, 1]], 0)}},
             "c2": {"label": "two", "metrics": {"A": v([[1, 2, 2]], 1), "B": v([[1, 2, 2]], 0)}}}
    (tmp_path / "metrics.json").write_text(json.dumps({"metrics": {"cases": cases}}))
    return tmp_path


def test_compare_prints_the_paired_cost_and_each_error(tmp_path, capsys):
    run = _run(tmp_path)
    assert main(["compare", str(run), "A", "B", "--json", str(tmp_path / "c.json")]) == 0
    out = capsys.readouterr().out
    assert "paired over 2 cases" in out and "cost per case 3.000 vs 0.000" in out
    got = json.loads((tmp_path / "c.json").read_text())
    assert got["cost"]["difference"] == 3.0   # (5 + 0) and (0 + 1) over 2 cases
    assert got["errors"]["false_safe"]["only_a"] == 1 and got["errors"]["false_alarm"]["only_a"] == 0


def test_compare_names_what_is_missing_in_one_line(tmp_path, capsys):
    run = _run(tmp_path)
    assert main(["compare", str(run), "A", "C"]) == 2
    err = capsys.readouterr().err.strip()
    assert "'C'" in err and "A, B" in err and len(err.splitlines()) == 1
    assert main(["compare", str(run), "A", "B", "--assessor", "paper"]) == 2
    assert main(["compare", str(tmp_path / "nothing"), "A", "B"]) == 2
