"""Sphinx directives that read pinadapt itself, so that its reference pages cannot go stale.

- ``.. pinadapt-api:: pinadapt.control`` documents a package or module: its docstring and the
  names of its ``__all__``; a package without ``__all__`` is documented module by module
  (each module's ``__all__``, or the public names it defines). Each object is documented
  once, at its *home* (the deepest package whose ``__all__`` lists it, else the module that
  defines it); the other places that export it link there, and a cross-reference to any of
  its import paths resolves to it.
- ``pinadapt-names`` lists the top-level ``pinadapt.__all__`` with links to their homes.
- ``pinadapt-cli`` is the command-line reference, from ``pinadapt.cli.main.build_parser()``.
- ``pinadapt-laws`` lists the adaptation laws with their options.
- ``pinadapt-settings`` is the table of settings (``pinadapt.settings.SETTINGS``): TOML keys
  of ``pinadapt run`` configs and sweep files, their flags, defaults and units.

Every public package and top-level module must have its page ``api/<name>.rst``; a missing
one is a warning (an error with ``-W``).
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import json
import os
import pkgutil
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cache
from types import ModuleType
from typing import Any

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.application import Sphinx
from sphinx.pycode import ModuleAnalyzer, PycodeError
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles

LOG = logging.getLogger(__name__)
#: Packages documented elsewhere than in the API pages (the command line: its reference).
NOT_IN_API = ("pinadapt.cli",)
#: Width of the usage lines in the command-line reference [characters].
USAGE_WIDTH = 92


# ---------------------------------------------------------------------------------------------
# Where each public object lives


@dataclass(frozen=True)
class Home:
    """A module documented in the API pages and the names documented under it."""

    module: str
    names: tuple[str, ...]
    listed: bool  # the names come from an __all__ (else: what the module defines)


def _public(name: str) -> bool:
    return not any(part.startswith("_") for part in name.split("."))


@cache
def packages() -> tuple[str, ...]:
    """The public packages and top-level modules of pinadapt that the API pages document."""
    import pinadapt

    found = []
    for info in pkgutil.walk_packages(pinadapt.__path__, "pinadapt."):
        if not _public(info.name) or info.name.startswith(tuple(f"{n}." for n in NOT_IN_API)):
            continue
        if info.name in NOT_IN_API:
            continue
        if info.ispkg or info.name.count(".") == 1:
            found.append(info.name)
    return tuple(sorted(found))


def _submodules(package: str) -> list[str]:
    module = importlib.import_module(package)
    if not hasattr(module, "__path__"):
        return []
    return [
        f"{package}.{info.name}"
        for info in pkgutil.iter_modules(module.__path__)
        if not info.ispkg and _public(info.name)
    ]


@cache
def _attribute_docs(module: str) -> dict[str, list[str]]:
    """The ``#:`` comments of a module's attributes."""
    try:
        analyzer = ModuleAnalyzer.for_module(module)
        return {name: doc for (scope, name), doc in analyzer.find_attr_docs().items() if not scope}
    except PycodeError:
        return {}


def _defined(module: ModuleType) -> tuple[str, ...]:
    """The public names ``module`` defines: classes, functions, documented attributes."""
    names = []
    for name, obj in vars(module).items():
        if name.startswith("_") or inspect.ismodule(obj):
            continue
        if inspect.isclass(obj) or inspect.isfunction(obj):
            if getattr(obj, "__module__", None) == module.__name__:
                names.append(name)
        elif name in _attribute_docs(module.__name__):
            names.append(name)
    return tuple(names)


def _home(module_name: str, *, fallback: bool) -> Home:
    module = importlib.import_module(module_name)
    listed = getattr(module, "__all__", None)
    if listed is not None:
        names = tuple(n for n in listed if not inspect.ismodule(getattr(module, n)))
        return Home(module_name, names, True)
    return Home(module_name, _defined(module) if fallback else (), False)


@cache
def homes() -> dict[str, list[Home]]:
    """Per API page (package or top-level module), the homes documented on it."""
    out: dict[str, list[Home]] = {}
    for package in packages():
        home = _home(package, fallback=True)
        out[package] = [home]
        if not home.listed:
            out[package] += [_home(m, fallback=True) for m in _submodules(package)]
    return out


def _key(name: str, obj: Any) -> tuple[str, int]:
    return name, id(obj)


@cache
def canonical() -> dict[tuple[str, int], str]:
    """Each documented object's one documented name, keyed by (name, id of the object)."""
    ranked: list[tuple[tuple[int, int], Home]] = []
    for page in homes().values():
        for home in page:
            depth = home.module.count(".")
            ranked.append(((0 if home.listed else 1, -depth), home))
    ranked.sort(key=lambda item: item[0])
    found: dict[tuple[str, int], str] = {}
    for rank, home in ranked:
        module = importlib.import_module(home.module)
        for name in home.names:
            obj = getattr(module, name)
            defined_here = getattr(obj, "__module__", home.module) == home.module
            key = _key(name, obj)
            if key not in found or (rank[0] == 1 and defined_here and not _listed(found[key])):
                found[key] = f"{home.module}.{name}"
    return found


def _listed(qualified: str) -> bool:
    module = qualified.rsplit(".", 1)[0]
    return any(h.listed and h.module == module for page in homes().values() for h in page)


def _resolve(target: str) -> tuple[str, Any] | None:
    """The object an import path names, with its last name (``None`` if it does not import)."""
    parts = target.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj: Any = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for name in parts[cut:]:
            if not hasattr(obj, name):
                return None
            obj = getattr(obj, name)
        return parts[-1], obj
    return None


def home_of(target: str) -> str | None:
    """The documented name of what the import path ``target`` names (``None``: not documented).

    A member (``pinadapt.x.Class.method``) maps to the member of its class's home.
    """
    parts = target.split(".")
    for cut in range(len(parts), 1, -1):
        found = _resolve(".".join(parts[:cut]))
        if found is None:
            continue
        name = canonical().get(_key(*found))
        if name is not None:
            return ".".join([name, *parts[cut:]])
    return None


# ---------------------------------------------------------------------------------------------
# The API pages


def _directive_for(name: str, obj: Any) -> list[str]:
    if inspect.isclass(obj):
        return [f".. autoclass:: {name}", "   :members:"]
    if callable(obj):
        return [f".. autofunction:: {name}"]
    module, short = name.rsplit(".", 1)
    return [f".. py:data:: {short}", f"   :module: {module}"]


def _data_doc(module: str, name: str, obj: Any) -> list[str]:
    """The ``#:`` comment of a re-exported attribute, from the module that assigns it."""
    candidates = [module] + [m for m in _submodules(module)]
    for candidate in candidates:
        loaded = importlib.import_module(candidate)
        if getattr(loaded, name, None) is obj and name in _attribute_docs(candidate):
            return _attribute_docs(candidate)[name]
    for loaded_name, loaded in list(sys.modules.items()):
        if loaded_name.startswith("pinadapt") and getattr(loaded, name, None) is obj:
            docs = _attribute_docs(loaded_name)
            if name in docs:
                return docs[name]
    return []


def _objects(home: Home) -> Iterator[str]:
    module = importlib.import_module(home.module)
    also = []
    for name in home.names:
        obj = getattr(module, name)
        qualified = f"{home.module}.{name}"
        where = canonical().get(_key(name, obj))
        if where != qualified:
            also.append(f":py:obj:`{name} <{where}>`" if where else f"``{name}``")
            continue
        yield from _directive_for(qualified, obj)
        if not (inspect.isclass(obj) or callable(obj)):
            yield ""
            yield from (f"   {line}" for line in _data_doc(home.module, name, obj))
        yield ""
    if also:
        yield f"Also exported here: {', '.join(also)}."
        yield ""


def _api_lines(page: str) -> Iterator[str]:
    first, *rest = homes()[page]
    yield f".. automodule:: {first.module}"
    yield ""
    yield from _objects(first)
    if first.listed:  # the modules' own docstrings (a module shadowed by a name: left out)
        rest = [
            Home(m, (), False) for m in _submodules(page) if m.rsplit(".", 1)[1] not in first.names
        ]
        if rest:
            yield "Modules"
            yield "-------"
            yield ""
    for home in rest:
        title = f"``{home.module}``"
        yield title
        yield "~" * len(title) if first.listed else "-" * len(title)
        yield ""
        yield f".. automodule:: {home.module}"
        yield ""
        yield from _objects(home)


class ApiDirective(SphinxDirective):
    """``.. pinadapt-api:: MODULE``: a package's or module's reference (see the module)."""

    required_arguments = 1

    def run(self) -> list[nodes.Node]:
        page = self.arguments[0]
        if page not in homes():
            raise self.error(f"{page!r} is not an API page; pages: {', '.join(homes())}")
        lines = list(_api_lines(page))
        if os.environ.get("PINADAPT_DOCS_DUMP"):  # the generated reST, to debug a page
            with open(os.path.join(os.environ["PINADAPT_DOCS_DUMP"], f"{page}.rst"), "w") as f:
                f.write("\n".join(lines))
        return _parse(self, lines)


def _parse(directive: SphinxDirective, lines: list[str]) -> list[nodes.Node]:
    """The nodes of generated reST ``lines`` (titles allowed), in a reST page."""
    node = nodes.section()
    node.document = directive.state.document
    source = StringList(lines, source=directive.get_source_info()[0])
    nested_parse_with_titles(directive.state, source, node)
    return list(node.children)


class NamesDirective(SphinxDirective):
    """``.. pinadapt-names::``: ``pinadapt.__all__``, each name linked to its home."""

    def run(self) -> list[nodes.Node]:
        import pinadapt

        lines = [".. list-table::", "   :header-rows: 1", "   :widths: 30 70", ""]
        lines += ["   * - name", "     - what it is"]
        for name in pinadapt.__all__:
            obj = getattr(pinadapt, name)
            if inspect.ismodule(obj):
                where, summary = obj.__name__, _summary(obj)
                lines += [f"   * - :py:mod:`{name} <{where}>`", f"     - {summary}"]
                continue
            where = canonical().get(_key(name, obj))
            link = f":py:obj:`{name} <{where}>`" if where else f"``{name}``"
            lines += [f"   * - {link}", f"     - {_summary(obj)}"]
        return _parse(self, lines)


def _summary(obj: Any) -> str:
    """The first paragraph of an object's docstring, on one line."""
    documented = inspect.isclass(obj) or callable(obj) or inspect.ismodule(obj)
    doc = inspect.getdoc(obj) if documented else None
    return doc.split("\n\n", 1)[0].replace("\n", " ") if doc else ""


def _missing_reference(app: Sphinx, env: Any, node: nodes.Element, contnode: nodes.Node) -> Any:
    """A reference to any import path of a documented object links to its home.

    A name that is not a full path is tried in the module (and class) it is written in, as
    the code there would find it.
    """
    if node.get("refdomain") != "py":
        return None
    target = node.get("reftarget", "").lstrip(".~")
    module, cls = node.get("py:module"), node.get("py:class")
    candidates = [target] if target.startswith("pinadapt.") else []
    if module and module.startswith("pinadapt") and not target.startswith("pinadapt."):
        candidates += [f"{module}.{cls}.{target}"] if cls else []
        candidates.append(f"{module}.{target}")
    for candidate in candidates:
        where = home_of(candidate)
        if where is not None and where != node.get("reftarget"):
            domain = env.get_domain("py")
            found = domain.resolve_xref(env, node["refdoc"], app.builder, node["reftype"],
                                        where, node, contnode)  # fmt: skip
            if found is not None:
                return found
    return None


def _check_pages(app: Sphinx, env: Any) -> list[str]:
    for page in homes():
        if f"api/{page}" not in env.found_docs:
            LOG.warning("the API has no page for %s: add docs/api/%s.rst", page, page)
    return []


def _skip_member(app: Sphinx, what: str, name: str, obj: Any, skip: bool, options: Any) -> Any:
    """Leave out the fields' accessors of named tuples ("Alias for field number 0")."""
    doc = getattr(obj, "__doc__", None) or ""
    if doc.startswith("Alias for field number"):
        return True
    return None


# ---------------------------------------------------------------------------------------------
# The command line


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _helps(parser: argparse.ArgumentParser) -> dict[str, str]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return {a.dest: a.help or "" for a in action._choices_actions}
    return {}


def _flag(action: argparse.Action, formatter: argparse.HelpFormatter) -> str:
    if not action.option_strings:
        return formatter._metavar_formatter(action, action.dest)(1)[0]
    return formatter._format_action_invocation(action)


def _usage(parser: argparse.ArgumentParser) -> str:
    saved = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = str(USAGE_WIDTH)
    try:
        return parser.format_usage().strip()
    finally:
        if saved is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = saved


def _table(
    rows: list[list[str]], header: list[str], widths: list[int], literal: tuple[int, ...] = (0,)
) -> nodes.table:
    """A table of text ``rows`` under ``header``; the ``literal`` columns in code font."""
    table = nodes.table()
    group = nodes.tgroup(cols=len(header))
    table += group
    for width in widths:
        group += nodes.colspec(colwidth=width)
    head, body = nodes.thead(), nodes.tbody()
    group += head
    group += body
    for target, cells in ((head, [header]), (body, rows)):
        for cells_row in cells:
            row = nodes.row()
            for i, text in enumerate(cells_row):
                entry = nodes.entry()
                code = i in literal and target is body and text
                entry += nodes.paragraph(
                    "", "", nodes.literal(text, text) if code else nodes.Text(text)
                )
                row += entry
            target += row
    return table


def _command_section(
    document: nodes.document, name: str, parser: argparse.ArgumentParser, help_text: str
) -> nodes.section:
    title = f"pinadapt {name}".strip()
    section = nodes.section(ids=[nodes.make_id(f"command {title}")], names=[title])
    section += nodes.title(title, title)
    text = parser.description or help_text
    if text:
        section += nodes.paragraph(text, text)
    usage = _usage(parser)
    section += nodes.literal_block(usage, usage, language="text")
    formatter = parser._get_formatter()
    for group in parser._action_groups:
        rows = [
            [_flag(action, formatter), formatter._expand_help(action)]
            for action in group._group_actions
            if action.help != argparse.SUPPRESS
            and not isinstance(action, argparse._SubParsersAction)
        ]
        if rows:
            title = group.title or "arguments"
            section += nodes.rubric(title, title)
            section += _table(rows, ["argument", "what it does"], [35, 65])
    document.note_implicit_target(section)
    return section


class CliDirective(SphinxDirective):
    """``pinadapt-cli``: every command of ``pinadapt`` with its usage and arguments."""

    def run(self) -> list[nodes.Node]:
        from pinadapt.cli.main import build_parser

        parser = build_parser()
        document = self.state.document
        out = [_command_section(document, "", parser, "")]
        helps = _helps(parser)
        for name, sub in _subparsers(parser).items():
            out.append(_command_section(document, name, sub, helps.get(name, "")))
        return out


class SettingsDirective(SphinxDirective):
    """``pinadapt-settings``: the table of settings (TOML keys, flags, defaults, units)."""

    def run(self) -> list[nodes.Node]:
        from pinadapt.settings import KIND_NAMES, NUMBER, SETTINGS

        rows = []
        for name, row in SETTINGS.items():
            kind = KIND_NAMES.get(row.kind) or ("a number" if row.kind == NUMBER else "a value")
            flag = row.option if row.flag is not None and row.commands else ""
            default = "" if row.default is None else json.dumps(row.default, ensure_ascii=False)
            if default and row.unit:
                default += f" {row.unit}"
            where = f"; flag of {', '.join(row.commands)}" if flag else ""
            rows.append([name, flag, default, f"{row.help} ({kind}{where})"])
        header = ["key", "flag", "default", "what it sets"]
        return [_table(rows, header, [18, 18, 12, 52], literal=(0, 1, 2))]


class LawsDirective(SphinxDirective):
    """``pinadapt-laws``: each adaptation law of ``LAWS`` with its class and options."""

    def run(self) -> list[nodes.Node]:
        from pinadapt.control.adaptation import LAWS, law_class

        lines = [".. list-table::", "   :header-rows: 1", "   :widths: 15 25 60", ""]
        lines += ["   * - ``--law``", "     - class", "     - options (``--law-option``)"]
        for name in LAWS:
            cls = law_class(name)
            where = canonical().get(_key(cls.__name__, cls)) or f"{cls.__module__}.{cls.__name__}"
            options = ", ".join(f"``{o}``" for o in cls.options) or "none"
            lines += [f"   * - ``{name}``", f"     - :py:class:`{cls.__name__} <{where}>`",
                      f"     - {options}"]  # fmt: skip
        return _parse(self, lines)


def setup(app: Sphinx) -> dict[str, Any]:
    app.add_directive("pinadapt-api", ApiDirective)
    app.add_directive("pinadapt-names", NamesDirective)
    app.add_directive("pinadapt-cli", CliDirective)
    app.add_directive("pinadapt-settings", SettingsDirective)
    app.add_directive("pinadapt-laws", LawsDirective)
    app.connect("missing-reference", _missing_reference)
    app.connect("env-updated", _check_pages)
    app.connect("autodoc-skip-member", _skip_member)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
