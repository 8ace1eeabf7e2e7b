"""The documentation's generated parts, written at build time (mkdocs.yml `hooks:`).

A page asks for a part with a marker on a line of its own, `<!-- generate: NAME [ARGUMENT] -->`;
on_page_markdown replaces it. What is generated comes from the code or from files that commands
write, so it cannot drift from them:

* `scene-reference`: every model of the scene, from the OpenAPI document the service serves
  (default settings): fields, types, bounds, defaults, descriptions.
* `settings`: the settings of app/settings.py (environment variable, default, bounds, meaning).
* `metrics`: the Prometheus metrics app/metrics.py registers.
* `gallery`: every preset with its picture in docs/gallery/ (`make gallery` renders them).
* `bench NAME`: the results file bench/NAME/run.py writes (bench/results/NAME.md; a `-` in NAME is a `_`
  in the package's folder name).
* `curves`: what `python -m bench.curves.run` wrote to bench/results/curves/: per axis its plot and table.
  The plots are added to the site as results/curves/NAME.png (on_files), not copied into docs/.
* `report`: what `shaded report --out docs/results/report` wrote.
* `hostile FAMILY`: the hostile-input results a real-server test file writes (docs/results/hostile-FAMILY.json).

An unknown marker, a setting without a description, a preset without its picture or a schema
construct this module cannot describe fails the build (mkdocs build --strict sees the error).
"""
from __future__ import annotations

import json
import math
import re
import sys
from pathlib import Path
from typing import Any, Callable

from mkdocs.exceptions import PluginError

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
BENCH_RESULTS = ROOT / "bench" / "results"
REPORT_DIR = DOCS / "results" / "report"

MARKER = re.compile(r"^<!-- generate: ([a-z-]+)(?: ([\w.-]+))? -->$", re.M)


# --- formatting -----------------------------------------------------------------------------

_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _num(x: float | int) -> str:
    """A bound or default as a reader writes it: 10¹⁵ and 10⁻¹², not 1e+15."""
    if isinstance(x, bool):
        return str(x).lower()
    if x and not isinstance(x, int):
        exp = math.log10(abs(x))
        if exp.is_integer() and abs(exp) >= 4:
            return ("-" if x < 0 else "") + "10" + str(int(exp)).translate(_SUPERSCRIPT)
    if isinstance(x, int) or float(x).is_integer() and abs(x) < 1e6:
        return str(int(x))
    return f"{x:g}"


def _code(value: Any) -> str:
    text = json.dumps(value, ensure_ascii=False, separators=(", ", ": "))
    return f"`{text}`"


def _cell(text: str) -> str:
    """Text safe inside a Markdown table cell."""
    return text.replace("|", "\\|").replace("\n", " ")


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(" --- " for _ in header) + "|"]
    lines += ["| " + " | ".join(_cell(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


# --- the scene reference --------------------------------------------------------------------

def _served_schemas() -> dict:
    """components/schemas of the OpenAPI document the service serves with its default settings."""
    from app.main import create_app
    from app.settings import Settings

    # model_construct: the defaults as written in Settings, not whatever SHADED_* the build sees.
    return create_app(Settings.model_construct()).openapi()["components"]["schemas"]


def _ref_name(ref: str) -> str:
    return ref.rsplit("/", 1)[-1]


def _anchor(name: str) -> str:
    return f"[{name}](#{name.lower()})"


class _Describe:
    """Types and bounds of JSON-schema fragments in words, leaving out the magnitude bound
    that every number shares (stated once at the top of the page)."""

    def __init__(self, magnitude: float):
        self.magnitude = magnitude

    def bounds(self, s: dict) -> str:
        out = []
        low = s.get("minimum") if s.get("minimum") != -self.magnitude else None
        high = s.get("maximum") if s.get("maximum") != self.magnitude else None
        if low is not None and high is not None:
            out.append(f"{_num(low)} … {_num(high)}")
        else:
            lower = f"≥ {_num(low)}" if low is not None else (
                f"> {_num(s['exclusiveMinimum'])}" if "exclusiveMinimum" in s else None)
            upper = f"≤ {_num(high)}" if high is not None else (
                f"< {_num(s['exclusiveMaximum'])}" if "exclusiveMaximum" in s else None)
            out += [", ".join(b for b in (lower, upper) if b)] if lower or upper else []
        if "maxLength" in s:
            out.append(f"at most {s['maxLength']} characters")
        if "pattern" in s:
            out.append(f"matching `{s['pattern']}`")
        return " ".join(out)

    def _nested(self, s: dict) -> str:
        """An item's type, in parentheses where it is itself a choice or a list."""
        text = self.type(s)
        return f"({text})" if " or " in text or " × " in text else text

    def type(self, s: dict) -> str:
        if "$ref" in s:
            return _anchor(_ref_name(s["$ref"]))
        if "allOf" in s and len(s["allOf"]) == 1:
            return self.type(s["allOf"][0])
        if "const" in s:
            return _code(s["const"])
        if "enum" in s:
            return " · ".join(_code(v) for v in s["enum"])
        for key in ("oneOf", "anyOf"):
            if key in s:
                alts = [a for a in s[key] if a.get("type") != "null"]
                # A number or a triple of the same (colours, scale): one number means all three.
                if (len(alts) == 2 and alts[1].get("type") == "array"
                        and alts[1].get("prefixItems") == [alts[0]] * 3):
                    if alts[0].get("type") == "number" and alts[0].get("minimum") == 0:
                        return "[colour](#colours)"
                    return f"3 × {self.type(alts[0])} (one number: all three)"
                text = " or ".join(self.type(a) for a in alts)
                if "discriminator" in s:
                    text += f" (chosen by `{s['discriminator']['propertyName']}`)"
                return text
        t = s.get("type")
        if t == "array":
            if "prefixItems" in s:
                items = [self._nested(i) for i in s["prefixItems"]]
                if len(set(items)) == 1:
                    return f"{len(items)} × {items[0]}"
                return "[" + ", ".join(items) + "]"
            text = f"list of {self._nested(s['items'])}" if "items" in s else "list"
            n = []
            if s.get("minItems"):
                n.append(f"at least {s['minItems']}")
            if "maxItems" in s:
                n.append(f"at most {s['maxItems']}")
            return text + (f" ({', '.join(n)})" if n else "")
        if t in ("number", "integer", "string", "boolean", "object"):
            b = self.bounds(s)
            return t + (f" {b}" if b else "")
        raise PluginError(f"scene reference: cannot describe the schema fragment {json.dumps(s)[:200]}")


def _model_classes() -> dict[str, type]:
    """Every pydantic model reachable from Scene's field types, by name."""
    import typing

    from pydantic import BaseModel

    from renderer.scene import Scene

    found: dict[str, type] = {}

    def visit(tp) -> None:
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            if tp.__name__ in found:
                return
            found[tp.__name__] = tp
            for f in tp.model_fields.values():
                visit(f.annotation)
            for sub in tp.__subclasses__():
                visit(sub)
            return
        for a in typing.get_args(tp):
            visit(a)

    visit(Scene)
    return found


def _default(model: str, name: str, prop: dict, required: bool, classes: dict[str, type]) -> str:
    if "default" in prop:
        return "absent" if prop["default"] is None else _code(prop["default"])
    if required:
        return "**required**"
    # A default made by a factory is not in the schema: ask the model. Schema-only models
    # (the alternatives of a oneOf) share their fields, descriptions and all, with a model class.
    from pydantic import BaseModel

    field = None
    if model in classes and name in classes[model].model_fields:
        field = classes[model].model_fields[name]
    else:
        for cls in classes.values():
            f = cls.model_fields.get(name)
            if f is not None and f.description == prop.get("description"):
                field = f
                break
    if field is None:
        raise PluginError(f"scene reference: no model says what {model}.{name} defaults to")
    value = field.get_default(call_default_factory=True)
    if isinstance(value, BaseModel):
        if value == type(value)():
            return f"its own defaults"
        return _code(value.model_dump(mode="json", exclude_defaults=True))
    if isinstance(value, list):
        if not value:
            return "`[]`"
        return ", ".join(
            f"one {type(v).__name__} {_code(v.model_dump(mode='json', exclude_defaults=True))}"
            if isinstance(v, BaseModel) else _code(v) for v in value)
    return _code(value)


def scene_reference(_arg: str | None = None) -> str:
    from renderer.scene.types import MAX_MAGNITUDE, MIN_SIZE

    schemas = _served_schemas()
    classes = _model_classes()
    describe = _Describe(MAX_MAGNITUDE)

    # Breadth-first from Scene, in field order: the page reads from the top level down.
    order: list[str] = []
    used_in: dict[str, list[str]] = {}

    def refs(s: Any) -> list[str]:
        out: list[str] = []
        if isinstance(s, dict):
            if "$ref" in s:
                out.append(_ref_name(s["$ref"]))
            for k, v in s.items():
                if k != "discriminator":
                    out += refs(v)
        elif isinstance(s, list):
            for v in s:
                out += refs(v)
        return out

    queue = ["Scene"]
    while queue:
        name = queue.pop(0)
        if name in order:
            continue
        order.append(name)
        for r in dict.fromkeys(refs(schemas[name])):
            used_in.setdefault(r, [])
            if name not in used_in[r]:
                used_in[r].append(name)
            queue.append(r)

    parts = [
        "Every number is a JSON number (never a string or a boolean), finite, and at most "
        f"{_num(MAX_MAGNITUDE)} in magnitude; sizes (radii, extents, `camera.height`, `near`, `far`, procedural "
        f"`scale`) are at least {_num(MIN_SIZE)}. The bounds below are the others. Unknown fields are refused. "
        "The limits that are settings (image size, lights, objects, segments) are shown at their defaults; "
        "a server's own `/openapi.json` states its own.",
        "",
        "Models: " + " · ".join(_anchor(n) for n in order),
        "",
        "## Colours",
        "",
        "A *colour* (colours and intensities alike) is linear RGB: 3 × number ≥ 0, or one number for all "
        "three (`0.5` is `[0.5, 0.5, 0.5]`).",
    ]
    for name in order:
        s = schemas[name]
        parts += ["", f"## {name}", ""]
        if s.get("description"):
            parts += [s["description"], ""]
        if used_in.get(name):
            parts += ["Used in " + ", ".join(_anchor(u) for u in used_in[name]) + ".", ""]
        alts = s.get("oneOf") or s.get("anyOf")
        if alts and "properties" not in s:
            parts.append("One of:")
            parts.append("")
            for a in alts:
                target = schemas[_ref_name(a["$ref"])] if "$ref" in a else a
                req = ", ".join(f"`{r}`" for r in target.get("required", []))
                parts.append(f"* {describe.type(a)}" + (f": needs {req}" if req else ""))
            continue
        props = s.get("properties", {})
        if not props:
            raise PluginError(f"scene reference: {name} has neither fields nor alternatives")
        required = set(s.get("required", []))
        if alts:
            parts += ["Exactly one of these forms:", ""]
            for a in alts:
                parts.append("* needs " + ", ".join(f"`{r}`" for r in a.get("required", [])))
            parts.append("")
        rows = []
        # The required fields (a light's `type`, an object's `shape`) first, then the others in order.
        for field in sorted(props, key=lambda f: f not in required):
            prop = props[field]
            meaning = prop.get("description") or (
                schemas[_ref_name(prop["$ref"])].get("description", "") if "$ref" in prop else "")
            rows.append([f"`{field}`", describe.type(prop), _default(name, field, prop, field in required, classes),
                         meaning])
        parts.append(_table(["field", "type", "default", "meaning"], rows))
    return "\n".join(parts)


# --- settings and metrics -------------------------------------------------------------------

def _field_bounds(field) -> str:
    import annotated_types as at

    words = {at.Ge: ("≥", "ge"), at.Gt: (">", "gt"), at.Le: ("≤", "le"), at.Lt: ("<", "lt")}
    found = {}
    for m in field.metadata:
        for cls, (sym, attr) in words.items():
            if isinstance(m, cls):
                found[sym] = _num(getattr(m, attr))
    if "≥" in found and "≤" in found:
        return f"{found.pop('≥')} … {found.pop('≤')}"
    return " ".join(f"{sym} {v}" for sym, v in found.items())


def settings_rows() -> list[tuple[str, str, str, str]]:
    """(environment variable, default, bounds or choices, meaning) of every setting, in source order."""
    import typing

    from app.settings import Settings

    prefix = Settings.model_config.get("env_prefix", "")
    rows = []
    for name, field in Settings.model_fields.items():
        if not field.description:
            raise PluginError(f"setting {name} has no description: every setting says what it does")
        choices = typing.get_args(field.annotation) if typing.get_origin(field.annotation) is typing.Literal else ()
        bounds = " · ".join(f"`{c}`" for c in choices) if choices else _field_bounds(field)
        rows.append(((prefix + name).upper(), str(field.default), bounds, field.description))
    return rows


def settings(_arg: str | None = None) -> str:
    return _table(["variable", "default", "bounds", "meaning"],
                  [[f"`{env}`", "absent" if default == "None" else f"`{default}`", bounds, meaning]
                   for env, default, bounds, meaning in settings_rows()])


def metrics(_arg: str | None = None) -> str:
    from prometheus_client.metrics import MetricWrapperBase

    import app.metrics as m

    rows = []
    for obj in vars(m).values():
        if isinstance(obj, MetricWrapperBase):
            (described,) = obj.describe()
            name = described.name + ("_total" if described.type == "counter" else "")
            labels = ", ".join(obj._labelnames)
            rows.append([f"`{name}`", described.type, labels, described.documentation])
    if not rows:
        raise PluginError("app/metrics.py registers no metric")
    return _table(["metric", "type", "labels", "what"], rows)


# --- files that commands write --------------------------------------------------------------

def gallery(_arg: str | None = None) -> str:
    from app.routes.presets import load_presets

    parts = []
    for name, preset in load_presets().items():
        image = DOCS / "gallery" / f"{name}.png"
        if not image.is_file():
            raise PluginError(f"gallery: {image.relative_to(ROOT)} is missing: run `make gallery`")
        sweep = preset.get("sweep")
        note = (f" Top to bottom: `{sweep['path']}` = {', '.join(_code(v) for v in sweep['values'])}."
                if sweep else "")
        parts += [f"## {preset['title']}", "",
                  f"![{preset['title']}](gallery/{name}.png){{ loading=lazy width=\"480\" }}", "",
                  f"`{name}` — {preset['description']}{note}", ""]
    return "\n".join(parts)


def _absent(what: str, command: str) -> str:
    return f'!!! note "Not measured in this build"\n    {what} is written by `{command}`; run it to see the results here.\n'


def _results_text(text: str) -> str:
    """A results file with its title lines (`# bench/NAME — machine, commit …`) as sentences
    and any other heading one level under the page's section."""
    out = []
    for line in text.strip().splitlines():
        title = re.match(r"^# (bench/.+?) — (.*)$", line)
        if title:
            out.append(f"*{title.group(1)}, measured on {title.group(2)}.*")
        elif line.startswith("#"):
            out.append("####" + line.lstrip("#").rstrip())
        else:
            out.append(line)
    return "\n".join(out)


def bench(name: str | None) -> str:
    if not name or not (ROOT / "bench" / name.replace("-", "_") / "run.py").is_file():
        raise PluginError(f"bench: no benchmark bench/{name}/run.py")
    path = BENCH_RESULTS / f"{name}.md"
    if not path.is_file():
        return _absent(f"`bench/results/{name}.md`", f"make bench-{name}")
    return _results_text(path.read_text(encoding="utf-8"))


CURVES = BENCH_RESULTS / "curves"


def curves(_arg: str | None = None) -> str:
    """Each axis of bench/results/curves/curves.json: a heading, its plot, its table and fits."""
    summary_path = CURVES / "curves.json"
    if not summary_path.is_file():
        return _absent("`bench/results/curves/`", "make bench-curves")
    summary = json.loads(summary_path.read_text(encoding="utf-8"))
    rows = []
    for axis in summary["axes"].values():
        curves = [(n, c) for n, c in axis["series"].items()] + ([("raw floor", axis["floor"])] if axis["floor"] else [])
        for n, c in curves:
            f = c["fit"]
            rows.append([axis["title"], n, f"x<sup>{f['exponent']:.2f}</sup>", f"{f['x_from']:,.0f} … {f['x_to']:,.0f}",
                         f"{f['floor_ms']:.2f}"])
    parts = []
    for name in summary["axes"]:
        md, png = CURVES / f"{name}.md", CURVES / f"{name}.png"
        if not md.is_file() or not png.is_file():
            raise PluginError(f"curves: {md.name} or {png.name} is missing beside curves.json: run `make bench-curves`")
        title, _, body = md.read_text(encoding="utf-8").strip().partition("\n")
        parts.append((name, title, body))
    # Every axis file starts with the same title line (machine, commit): said once, above the summary.
    out = [_results_text(parts[0][1]), "",
           _table(["axis", "curve", "cost grows as", "fitted over x =", "fixed floor (ms)"], rows), ""]
    for name, _, body in parts:
        axis = summary["axes"][name]
        out += [f"### {axis['title']}", "", f"![{axis['title']}: cost per frame, log-log](results/curves/{name}.png)",
                "", _results_text(body), ""]
    return "\n".join(out)


def report(_arg: str | None = None) -> str:
    md, png = REPORT_DIR / "report.md", REPORT_DIR / "report.png"
    if not md.is_file() or not png.is_file():
        return _absent("`docs/results/report/`", "shaded report --out docs/results/report")
    out = ["![Error against run time, per scene; the Pareto front dashed](results/report/report.png)", ""]
    for line in md.read_text(encoding="utf-8").splitlines():
        if line.startswith("shaded report"):
            out += [f"*{line}.*", ""]
        elif line.startswith("  "):          # a fitted slope
            out.append(f"* {line.strip()}")
        elif line.startswith("fitted convergence slopes"):
            out += ["", "**Fitted convergence slopes** (log error against log setting):", ""]
        elif line and not line.startswith("|") and not line.startswith("wrote "):
            out += ["", f"**{line.strip()}**", ""]
        elif not line.startswith("wrote "):
            out.append(line)
    return "\n".join(out)


def hostile(family: str | None = None) -> str:
    """The table `tests/test_hostile_FAMILY.py` writes to docs/results/hostile-FAMILY.json."""
    if family is None:
        raise PluginError("hostile: name the family, e.g. `generate: hostile http`")
    path = DOCS / "results" / f"hostile-{family}.json"
    if not path.is_file():
        return _absent(f"`docs/results/hostile-{family}.json`", f"python -m pytest tests/test_hostile_{family}.py")
    data = json.loads(path.read_text(encoding="utf-8"))
    intro = []
    if isinstance(data, dict):
        intro = [f"*{k}: {v}*" for k, v in data.items() if not isinstance(v, (list, dict))]
        data = next((v for v in data.values() if isinstance(v, list)), None)
    if not isinstance(data, list) or not all(isinstance(r, dict) for r in data):
        raise PluginError(f"hostile: {path.name} holds no list of result rows")
    keys = list(dict.fromkeys(k for r in data for k in r))
    rows = [[_num(r[k]) if isinstance(r.get(k), (int, float)) else str(r.get(k, "")) for k in keys] for r in data]
    pod = DOCS / "results" / "pod-hostile.json"
    if pod.is_file() and "attack" in keys:
        # The container test's column (tests/test_ops_container.py): six copies of the row's body at
        # once against the pod as deployed. A connection attack, or a row measured under other
        # settings, is no body to send six of: "—".
        six = {r["attack"]: r["six_at_once"] for r in json.loads(pod.read_text(encoding="utf-8"))["results"]}
        keys.append("six at once in the pod")
        for r, cells in zip(data, rows):
            cells.append(six.get(str(r.get("attack")), "—"))
        intro.append("*six at once in the pod: six copies of the row's body sent at once to the image run as "
                     "deploy/kubernetes.yaml runs it (its memory limit, environment and hardening), from "
                     "`docs/results/pod-hostile.json`; — where the row is no single body under the default "
                     "settings*")
    return "\n\n".join(intro + [_table(keys, rows)])


def modules(_arg: str | None = None) -> str:
    """Every module of the two packages with its docstring's first paragraph, as a table per package."""
    import ast

    out = []
    for pkg in ("app", "renderer"):
        rows = []
        for path in sorted((ROOT / pkg).rglob("*.py")):
            doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8")))
            if not doc:
                raise PluginError(f"modules: {path.relative_to(ROOT)} has no docstring")
            rows.append([f"`{path.relative_to(ROOT).as_posix()}`", _cell(" ".join(doc.strip().split("\n\n")[0].split()))])
        out.append(_table(["module", "what it holds"], rows))
    return "\n\n".join(out)


GENERATORS: dict[str, Callable[[str | None], str]] = {
    "scene-reference": scene_reference, "settings": settings, "metrics": metrics, "gallery": gallery,
    "bench": bench, "curves": curves, "report": report, "hostile": hostile, "modules": modules,
}


def on_files(files, config):
    """The cost curves' plots (bench/results/curves/*.png) served as results/curves/NAME.png."""
    from mkdocs.structure.files import File

    for png in sorted(CURVES.glob("*.png")):
        files.append(File(f"results/curves/{png.name}", src_dir=str(BENCH_RESULTS.parent),
                          dest_dir=config["site_dir"], use_directory_urls=config["use_directory_urls"]))
    return files


def on_page_markdown(markdown: str, page, config, files) -> str:
    # The checkout's own code is documented, whichever shaded is installed. (Here, not at import:
    # mkdocs restores sys.path after loading a hook.)
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))

    def replace(m: re.Match) -> str:
        name, arg = m.group(1), m.group(2)
        if name not in GENERATORS:
            raise PluginError(f"{page.file.src_path}: unknown marker `generate: {name}`")
        return GENERATORS[name](arg)

    return MARKER.sub(replace, markdown)
