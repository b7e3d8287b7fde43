"""The pages that run the dynamic model compile it first under a status box, when it is pending."""

from pathlib import Path
from types import SimpleNamespace

import pytest
from streamlit.testing.v1 import AppTest

from brakecalc.dynamic import compile as compilation
from warm_up import COMPILED_LABEL  # app/, put on sys.path by conftest.py

PAGES = Path(__file__).resolve().parents[2] / "app" / "app_pages"


@pytest.fixture
def kernels(monkeypatch) -> SimpleNamespace:
    """The compilation state as the test sets it (``pending``), and the warm-ups done."""
    state = SimpleNamespace(pending=True, warm_ups=0)

    def warm_up():
        state.warm_ups += 1
        state.pending = False
        return True

    monkeypatch.setattr(compilation, "compilation_pending", lambda: state.pending)
    monkeypatch.setattr(compilation, "warm_up", warm_up)
    return state


def page(name: str) -> AppTest:
    return AppTest.from_file(str(PAGES / f"{name}.py"), default_timeout=120)


def button(at: AppTest, label: str):
    return next(b for b in at.button if b.label == label)


def compile_boxes(at: AppTest) -> list:
    return [s for s in at.status if s.label == COMPILED_LABEL]


def test_simulate_page_compiles_once_under_a_status_box(kernels):
    at = page("simulate").run()
    assert not at.exception and not at.error
    assert kernels.warm_ups == 1
    (box,) = compile_boxes(at)
    assert box.state == "complete"
    at.run()
    assert kernels.warm_ups == 1 and not compile_boxes(at)


def test_simulate_page_with_the_static_model_does_not_compile(kernels):
    kernels.pending = False
    at = page("simulate").run()
    next(r for r in at.radio if r.label == "Model").set_value("static")
    kernels.pending = True
    button(at, "Simulate").click().run()
    assert not at.exception and not at.error
    assert kernels.warm_ups == 0 and not compile_boxes(at)


def test_compare_page_compiles_before_comparing_with_the_dynamic_model(kernels):
    at = page("compare").run()
    assert kernels.warm_ups == 0  # no record yet, nothing to run
    button(at, "Use the sample data").click().run()
    assert not at.exception and not at.error
    assert kernels.warm_ups == 1 and compile_boxes(at)


def test_diagnose_page_compiles_when_the_diagnosis_starts(kernels):
    at = page("diagnose").run()
    button(at, "Use the sample data").click().run()
    assert kernels.warm_ups == 0  # the page waits for the button
    next(n for n in at.number_input if n.label == "Max steps").set_value(0)
    button(at.run(), "Run diagnosis").click().run(timeout=120)
    assert not at.exception and not at.error
    assert kernels.warm_ups == 1 and compile_boxes(at)
