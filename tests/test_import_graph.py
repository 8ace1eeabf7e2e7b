"""The layering the architecture page draws, checked on the source: no import cycle inside a
package, `renderer` never imports `app`, `app` never imports GL."""
from __future__ import annotations

from support.import_graph import cycles, graph, modules


def test_no_import_cycle_inside_renderer_or_app():
    g = graph(("renderer", "app"))
    assert cycles(g) == []


def test_the_checker_finds_a_cycle():
    # The test above can fail: a two-module loop and a loop through a package are both found.
    assert cycles({"a": {"b"}, "b": {"a"}, "c": set()}) == [["a", "b"]]
    assert cycles({"p": {"p.x"}, "p.x": {"p.y"}, "p.y": {"p"}}) == [["p", "p.x", "p.y"]]


def test_renderer_never_imports_app():
    g = graph(("renderer", "app"))
    wrong = {m: sorted(d for d in deps if d.split(".")[0] == "app") for m, deps in g.items() if m.startswith("renderer")}
    assert {m: d for m, d in wrong.items() if d} == {}


def test_app_never_imports_gl():
    known = modules(("app",))
    wrong = [m for m, p in known.items() if "moderngl" in p.read_text(encoding="utf-8")]
    assert wrong == []
