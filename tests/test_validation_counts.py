"""brakecalc.validation.counts: verdicts, counts per kind and chapter, changes, the README block.

The small results are built by hand; the README test holds the block to the generated form and
to the suite's own row counts, never to the model's pass counts.
"""

import re
from pathlib import Path

import pytest

from brakecalc.validation import RowResult, ValidationResult, load_suite, unevaluated
from brakecalc.validation import counts

README = Path(__file__).resolve().parents[1] / "README.md"


def row(id, source="measured", value=10.0, model=None, band=None, trend="", base="",
        flag="", section="6.2.3", expressible=True, status="evaluated"):
    r = RowResult(id, "s", source, "dynamic", "full", "pressure_primary_bar@pedal_force_N=50",
                  value, "bar", "±10 %", expressible, flag, trend, base,
                  model_value=model, status=status, section=section)
    if model is not None and value:
        r.deviation_percent = 100.0 * (model - value) / value
    r.within_band = band
    return r


def test_verdicts():
    assert counts.verdict(row("a", model=10.5, band=True)) == "pass"
    assert counts.verdict(row("a", model=12.0, band=False)) == "fail"
    assert counts.verdict(row("a", model=12.0, band=False, flag="contradiction")) \
        == "flagged: fail"
    assert counts.verdict(row("a", expressible=False, status="not expressible")) \
        == "not expressible"
    assert counts.verdict(row("a", status="dynamic: not reached")) == "not reached"
    assert counts.verdict(row("a", status="dynamic run failed: x")) == "run failed"
    within_but_wrong_way = row("b", model=10.5, band=True, trend="+", base="a")
    within_but_wrong_way.trend_right = False
    assert counts.verdict(within_but_wrong_way) == "fail"
    assert counts.verdict(row("a", status="not run")) == "not run"


@pytest.mark.parametrize("section, chapter", [("4.5.4", "chapter 4"), ("6.10.1.2", "chapter 6"),
                                              ("App C-2", "appendix C"), ("App A", "appendix A")])
def test_chapter_of(section, chapter):
    assert counts.chapter_of(section) == chapter


def test_changes_and_counts_by_hand():
    # thesis 50 → 40 bar (−10); model 60 → 52 (−8): right way, 80 % of the change
    base = row("base", value=50.0, model=60.0, band=False)
    less = row("less", value=40.0, model=52.0, band=False, trend="-", base="base")
    less.trend_right = True
    # thesis 50 → 45 (−5); model 60 → 59 (−1): right way, 20 %
    some = row("some", value=45.0, model=59.0, band=False, trend="-", base="base",
               source="amesim", section="App C-3")
    some.trend_right = True
    near = row("near", value=20.0, model=21.0, band=True, source="amesim", section="App C-3")
    dark = row("dark", source="statement", expressible=False, status="not expressible",
               section="App A")
    result = ValidationResult([base, less, some, near, dark])
    changes = counts.change_table(result).set_index("result")
    assert changes.loc["less", "thesis_change"] == pytest.approx(-10.0)
    assert changes.loc["less", "model_change"] == pytest.approx(-8.0)
    assert changes.loc["less", "magnitude_share"] == pytest.approx(0.8)
    assert changes.loc["less", "reaches_70_percent"]
    assert changes.loc["some", "magnitude_share"] == pytest.approx(0.2)
    assert not changes.loc["some", "reaches_70_percent"]
    kinds = counts.kind_table(result).set_index("kind")
    assert kinds.loc["measured", ["rows", "passed", "with_value", "within_10_percent",
                                  "trends_right", "changes_reaching_70_percent"]].tolist() \
        == [2, 0, 2, 0, 1, 1]
    # near: 21 against 20 is +5 %, within ±10 %; some: 59 against 45 is +31 %
    assert kinds.loc["amesim", ["rows", "passed", "within_10_percent",
                                "changes_with_values"]].tolist() == [2, 1, 1, 1]
    assert kinds.loc["statement", "not_expressible"] == 1
    assert kinds.loc["all", "rows"] == 5
    chapters = counts.chapter_table(result)
    assert chapters["chapter"].tolist() == ["chapter 6", "appendix A", "appendix C", "all"]
    studies = counts.study_change_table(result).set_index("kind")
    # measured: 'less' reaches 80 %; amesim: 'some' only 20 %
    assert studies.loc["measured", ["changes", "direction_right", "reaching_70_percent"]] \
        .tolist() == [1, 1, 1]
    assert studies["reproduced"].to_dict() == {"measured": True, "amesim": False}
    assert studies.loc["amesim", "share_min"] == pytest.approx(0.2)
    some.trend_right = False  # the wrong way: not reproduced whatever the share
    less.trend_right = False
    assert counts.study_change_table(result).set_index("kind")["reproduced"].to_dict() \
        == {"measured": False, "amesim": False}
    less.trend_right = some.trend_right = True
    cells = counts.formatted(counts.kind_table(result), "kind").set_index("kind")
    assert cells.loc["amesim", "within ±10 %"] == "1 / 2 (50 %)"
    assert cells.loc["fea", "pass"] == "–"


# ---- the README block ---------------------------------------------------------------------

SHARE = r"(\d+ / \d+ \(\d+ %\)|–)"
CELLS = {"rows": r"\d+", "not expressible": r"\d+", "evaluated": r"\d+", "pass": SHARE,
         "within ±10 %": SHARE, "trends right / wrong": r"\d+ / \d+", "changes ≥ 70 %": SHARE,
         "flagged": r"\d+"}
HEADLINE = (r"\d+ thesis results in \d+ stud(y|ies): measured within ±10 % " + SHARE
            + r"; trends right \d+, wrong \d+; AMESim studies reproduced \(direction and "
            r"≥ 70 % of each change\) " + SHARE + r"; \d+ of the \d+ stud(y|ies) not expressible"
            r"( \(.+\))?\.")


def block(text: str) -> list[str]:
    start, end = text.index(counts.MARKDOWN_START), text.index(counts.MARKDOWN_END)
    return text[start:end + len(counts.MARKDOWN_END)].splitlines()


def tables(lines: list[str]) -> list[list[list[str]]]:
    found, current = [], None
    for line in lines:
        if line.startswith("|"):
            if current is None:
                current = []
                found.append(current)
            if not line.startswith("|---"):
                current.append([c.strip().strip("*") for c in line.strip("|").split("|")])
        else:
            current = None
    return found


def test_the_readme_summary_has_the_generated_form_and_the_suite_s_rows():
    suite = load_suite()
    readme = block(README.read_text(encoding="utf-8"))
    generated = block(counts.summary_markdown(unevaluated(suite)))
    assert len(readme) == len(generated)
    assert re.fullmatch(HEADLINE, readme[2]), readme[2]
    ours, theirs = tables(readme), tables(generated)
    assert len(ours) == len(theirs) == 2
    for mine, skeleton in zip(ours, theirs):
        assert mine[0] == skeleton[0]  # the header
        assert [r[0] for r in mine] == [r[0] for r in skeleton]  # kinds, chapters, all
        for line in mine[1:]:
            for title, cell in zip(mine[0][1:], line[1:]):
                assert re.fullmatch(CELLS[title], cell), (line[0], title, cell)
        # facts of the suite, whatever the model: rows and rows not expressible
        for line, expected in zip(mine[1:], skeleton[1:]):
            assert line[1:3] == expected[1:3], line[0]
