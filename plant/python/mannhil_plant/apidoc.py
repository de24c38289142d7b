"""The API reference of :mod:`mannhil_plant` as Markdown (docs/python-sdk.md), from its docstrings.

``python -m mannhil_plant.apidoc [--check] OUT.md`` writes the page to
``OUT.md``; with ``--check`` it writes nothing and exits 1 with a unified
diff when ``OUT.md`` differs from what it would write. The page has one
section per name of ``mannhil_plant.__all__``, in that order: its signature
with types, its docstring, a table of its fields or parameters, and one
subsection per public method or property.

The docstrings follow the Google style, parsed here:

- the text before the first section may use ``code``, the roles
  ``:class:`` ``:func:`` ``:meth:`` ``:attr:`` ``:mod:`` ``:data:`` (a
  leading ``~`` keeps the last name) and ``.. code-block:: python`` blocks;
- a line ``Args:``, ``Attributes:``, ``Returns:`` or ``Raises:`` starts a
  section; its entries are ``name: text`` one indent in, continued on lines
  indented further (``Returns:`` holds only text);
- ``Attributes:`` documents a class's fields (a dataclass's fields, or the
  annotated class attributes), ``Args:`` a function's parameters. Types and
  defaults come from the code, never from the docstring.
"""

import argparse
import dataclasses
import difflib
import inspect
import re
import sys
import textwrap
import types
import typing
from pathlib import Path
from typing import Dict, List, NamedTuple, Optional, Sequence, Tuple

import mannhil_plant

#: The docstring sections parsed; the others are text.
SECTIONS = ("Args", "Attributes", "Returns", "Raises")
#: A signature longer than this is written one parameter per line.
LINE = 88
#: How to regenerate the page, as its header says.
COMMAND = "cd plant/python && python -m mannhil_plant.apidoc ../../docs/python-sdk.md"

_ROLE = re.compile(r":(?:class|func|meth|attr|mod|data|exc):`(~?)([\w.]+)`")
_UNION_TYPES = (typing.Union, getattr(types, "UnionType", typing.Union))
_MISSING = dataclasses.MISSING
#: The typing names of the builtin generics (``List[str]``, as the annotations spell them).
_GENERIC = {list: "List", tuple: "Tuple", dict: "Dict", set: "Set"}


class Doc(NamedTuple):
    """A docstring split into its text and its sections."""

    #: The text before the first section (reST-ish).
    text: str
    #: ``Args``, ``Attributes`` and ``Raises``: each entry's name and text.
    entries: Dict[str, Dict[str, str]]
    #: The ``Returns`` text ('' without one).
    returns: str


class Field(NamedTuple):
    """One row of a field or parameter table."""

    #: The field's or parameter's name.
    name: str
    #: The annotation, or ``inspect.Parameter.empty``.
    annotation: object
    #: The default, or ``dataclasses.MISSING``.
    default: object


def parse_doc(doc: Optional[str]) -> Doc:
    """Splits ``doc`` (a raw docstring, or ``None``) into its text and sections."""
    text: List[str] = []
    blocks: Dict[str, List[str]] = {}
    current = text
    for line in inspect.cleandoc(doc or "").splitlines():
        if line.endswith(":") and line[:-1] in SECTIONS:
            current = blocks.setdefault(line[:-1], [])
        else:
            current.append(line)
    returns = " ".join(textwrap.dedent("\n".join(blocks.pop("Returns", []))).split())
    entries = {name: parse_entries(lines) for name, lines in blocks.items()}
    return Doc("\n".join(text).strip(), entries, returns)


def parse_entries(lines: List[str]) -> Dict[str, str]:
    """The ``name: text`` entries of a section's lines, continuation lines joined."""
    entries: Dict[str, str] = {}
    name = None
    for line in textwrap.dedent("\n".join(lines)).splitlines():
        if line[:1].strip():
            name, _, first = line.partition(":")
            entries[name.strip()] = first.strip()
        elif name is not None and line.strip():
            entries[name] = f"{entries[name]} {line.strip()}".strip()
    return entries


def type_text(t: object) -> str:
    """An annotation as Python source would write it, with the module prefixes dropped."""
    if t is inspect.Parameter.empty:
        return ""
    if t is type(None):
        return "None"
    if t is Ellipsis:
        return "..."
    if t is typing.NoReturn:
        return "NoReturn"
    if isinstance(t, str):
        return t
    origin, args = typing.get_origin(t), typing.get_args(t)
    if origin in _UNION_TYPES:
        return union_text(args)
    if origin is not None:
        name = _GENERIC.get(origin) or class_text(origin)
        return f"{name}[{', '.join(type_text(a) for a in args)}]"
    return class_text(t)


def union_text(args: Tuple[object, ...]) -> str:
    """``Optional[X]`` or ``Union[X, Y]`` of a union's members."""
    kept = [a for a in args if a is not type(None)]
    inner = type_text(kept[0]) if len(kept) == 1 else f"Union[{', '.join(map(type_text, kept))}]"
    return f"Optional[{inner}]" if len(kept) < len(args) else inner


def class_text(cls: object) -> str:
    """A class's name; qualified by its module unless builtin, typing or this package's."""
    module, name = getattr(cls, "__module__", ""), getattr(cls, "__qualname__", repr(cls))
    if module in ("builtins", "typing", "collections.abc") or module.startswith("mannhil_plant"):
        return name
    return f"{module}.{name}"


def default_text(default: object) -> str:
    """A default value as the table shows it ('—' for none)."""
    return "—" if default is _MISSING else f"`{default!r}`"


def slug(title: str) -> str:
    """The anchor GitHub gives a Markdown heading ``title``."""
    return re.sub(r"[^\w\- ]", "", title.lower()).replace(" ", "-")


class Page:
    """The rendering of one package's public names, knowing which of them have sections."""

    def __init__(self, package: types.ModuleType) -> None:
        self.package = package
        self.names = list(package.__all__)
        self.titles = {t for name in self.names for t in section_titles(name, getattr(package, name))}

    def inline(self, text: str) -> str:
        """reST roles and literals as Markdown; a role naming a section (or a field of one) links to it."""
        def role(match: "re.Match[str]") -> str:
            target = match.group(2).removeprefix(self.package.__name__ + ".")
            shown = target.rsplit(".", 1)[-1] if match.group(1) else target
            section = self.section_of(target)
            return f"[`{shown}`](#{slug(section)})" if section else f"`{shown}`"

        return re.sub(r"``(.+?)``", r"`\1`", _ROLE.sub(role, text))

    def section_of(self, target: str) -> Optional[str]:
        """The section ``target`` is documented in: its own, its class's, or none."""
        owner = target.rsplit(".", 1)[0]
        return target if target in self.titles else owner if owner in self.titles else None

    def prose(self, text: str) -> str:
        """Docstring text as Markdown, its ``.. code-block::`` blocks fenced."""
        out: List[str] = []
        lines = text.splitlines()
        i = 0
        while i < len(lines):
            block = re.match(r"\.\. code-block::\s*(\w*)", lines[i])
            if block is None:
                out.append(self.inline(lines[i]))
                i += 1
                continue
            code, i = indented_block(lines, i + 1)
            out += [f"```{block.group(1)}", *code, "```"]
        return "\n".join(out).strip()

    def cell(self, text: str) -> str:
        """Docstring text for one table cell."""
        return self.inline(text).replace("|", "\\|")

    def render(self) -> str:
        """The whole page."""
        parts = [self.header()] + [self.section(n, getattr(self.package, n)) for n in self.names]
        return "\n\n".join(p for p in parts if p).rstrip() + "\n"

    def header(self) -> str:
        """The title, the note that the page is generated, the package's docstring and the contents."""
        pkg = self.package.__name__
        overview = parse_doc(self.package.__doc__).text.partition("\n\n")[2]
        lines = [
            "# Python SDK API reference",
            "",
            f"<!-- Generated from the docstrings of {pkg} by `{COMMAND}`;"
            " edit the docstrings, not this page. -->",
            "",
            self.prose(overview),
            "",
            f"The public API of the `{pkg}` package (`from {pkg} import …`), generated from its"
            " docstrings. The wire protocol under it is [protocol.md](protocol.md); the"
            " package's guide is [plant/python/README.md](../plant/python/README.md).",
            "",
        ]
        for name in self.names:
            summary = first_paragraph(getattr(self.package, name))
            lines.append(f"- [`{name}`](#{slug(name)}): {self.inline(summary)}")
        return "\n".join(lines)

    def section(self, name: str, obj: object) -> str:
        """The section of one public name."""
        if inspect.isclass(obj):
            return self.class_section(name, obj)
        return self.function_section(f"## `{name}`", name, obj)

    def class_section(self, name: str, cls: type) -> str:
        """A class: its statement, docstring, field table and members."""
        doc = parse_doc(cls.__doc__)
        parts = [f"## `{name}`", code_block(class_statement(name, cls)), self.prose(doc.text)]
        fields = class_fields(cls)
        if fields:
            kind = "field" if dataclasses.is_dataclass(cls) else "attribute"
            parts.append(self.table(kind, fields, doc.entries.get("Attributes", {})))
        for member, value in public_members(cls):
            title = f"### `{name}.{member}`"
            if isinstance(value, property):
                parts.append(self.property_section(title, member, value))
            else:
                parts.append(self.function_section(title, member, value))
        return "\n\n".join(p for p in parts if p)

    def property_section(self, title: str, name: str, prop: property) -> str:
        """A property: its getter's signature and docstring."""
        sig = "@property\n" + signature_text(name, prop.fget)
        return "\n\n".join([title, code_block(sig), self.prose(parse_doc(prop.__doc__).text)])

    def function_section(self, title: str, name: str, func: object) -> str:
        """A function or method: signature, docstring, parameters, returns, raises."""
        doc = parse_doc(func.__doc__)
        parts = [title, code_block(signature_text(name, func)), self.prose(doc.text)]
        params = function_params(func)
        if params:
            parts.append(self.table("parameter", params, doc.entries.get("Args", {})))
        if doc.returns:
            ret = type_text(inspect.signature(func).return_annotation)
            parts.append(f"**Returns** `{ret}`: {self.inline(doc.returns)}")
        raises = doc.entries.get("Raises", {})
        if raises:
            items = "\n".join(f"- `{exc}`: {self.inline(text)}" for exc, text in raises.items())
            parts.append("**Raises**\n\n" + items)
        return "\n\n".join(p for p in parts if p)

    def table(self, kind: str, fields: Sequence[Field], docs: Dict[str, str]) -> str:
        """A Markdown table of ``fields``: name, type, default, meaning."""
        rows = [f"| {kind} | type | default | meaning |", "|---|---|---|---|"]
        for f in fields:
            annotation = type_text(f.annotation)
            shown = f"`{annotation}`" if annotation else ""
            rows.append(f"| `{f.name}` | {shown} | {default_text(f.default)} "
                        f"| {self.cell(docs.get(f.name, ''))} |")
        return "\n".join(rows)


def indented_block(lines: List[str], i: int) -> Tuple[List[str], int]:
    """The indented (or blank) lines from ``lines[i]`` on, dedented; and the index after them."""
    start = i
    while i < len(lines) and (not lines[i].strip() or lines[i][:1].isspace()):
        i += 1
    return textwrap.dedent("\n".join(lines[start:i])).strip("\n").splitlines(), i


def first_paragraph(obj: object) -> str:
    """The summary of ``obj``'s docstring: its first paragraph on one line."""
    return " ".join(parse_doc(obj.__doc__).text.split("\n\n")[0].split())


def code_block(code: str) -> str:
    """``code`` as a fenced Python block."""
    return f"```python\n{code}\n```"


def section_titles(name: str, obj: object) -> List[str]:
    """The names of the sections ``obj`` gets: its own and its members' (``Class.member``)."""
    members = public_members(obj) if inspect.isclass(obj) else []
    return [name] + [f"{name}.{member}" for member, _ in members]


def public_members(cls: type) -> List[Tuple[str, object]]:
    """The public methods and properties ``cls`` itself defines, in their order."""
    return [(name, value) for name, value in vars(cls).items()
            if not name.startswith("_") and (inspect.isfunction(value) or isinstance(value, property))]


def class_statement(name: str, cls: type) -> str:
    """``class Name(Base):``, after its ``@dataclass`` decorator if it has one."""
    bases = [class_text(b) for b in cls.__bases__ if b is not object]
    line = f"class {name}({', '.join(bases)}):" if bases else f"class {name}:"
    if not dataclasses.is_dataclass(cls):
        return line
    frozen = cls.__dataclass_params__.frozen
    return ("@dataclass(frozen=True)\n" if frozen else "@dataclass\n") + line


def class_fields(cls: type) -> List[Field]:
    """A dataclass's fields, or the annotated attributes ``cls`` itself declares."""
    if dataclasses.is_dataclass(cls):
        return [Field(f.name, f.type, field_default(f)) for f in dataclasses.fields(cls)]
    return [Field(n, t, vars(cls).get(n, _MISSING)) for n, t in own_annotations(cls).items()]


def own_annotations(cls: type) -> Dict[str, object]:
    """The annotations ``cls`` itself declares (``inspect.get_annotations`` from Python 3.10)."""
    get = getattr(inspect, "get_annotations", None)
    return get(cls) if get else dict(vars(cls).get("__annotations__", {}))


def field_default(f: dataclasses.Field) -> object:
    """A dataclass field's default (``MISSING`` if required)."""
    if f.default_factory is not _MISSING:
        return f.default_factory()
    return f.default


def function_params(func: object) -> List[Field]:
    """A function's parameters, ``self`` left out."""
    params = inspect.signature(func).parameters.values()
    return [Field(p.name, p.annotation, _MISSING if p.default is p.empty else p.default)
            for p in params if p.name != "self"]


def signature_text(name: str, func: object) -> str:
    """``def name(params) -> ret``, one parameter per line when it is long."""
    sig = inspect.signature(func)
    params = [param_text(p) for p in sig.parameters.values()]
    kinds = [p.kind for p in sig.parameters.values()]
    if inspect.Parameter.KEYWORD_ONLY in kinds and inspect.Parameter.VAR_POSITIONAL not in kinds:
        params.insert(kinds.index(inspect.Parameter.KEYWORD_ONLY), "*")
    ret = type_text(sig.return_annotation)
    arrow = f" -> {ret}" if ret else ""
    one_line = f"def {name}({', '.join(params)}){arrow}"
    if len(one_line) <= LINE:
        return one_line
    return f"def {name}(\n" + "".join(f"    {p},\n" for p in params) + f"){arrow}"


def param_text(p: inspect.Parameter) -> str:
    """One parameter as a signature writes it: ``name: type = default``."""
    star = {p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "")
    annotation = type_text(p.annotation)
    text = f"{star}{p.name}: {annotation}" if annotation else f"{star}{p.name}"
    if p.default is p.empty:
        return text
    return f"{text} = {p.default!r}" if annotation else f"{text}={p.default!r}"


def render() -> str:
    """The page docs/python-sdk.md: the reference of ``mannhil_plant``."""
    return Page(mannhil_plant).render()


def check(path: Path, page: str) -> int:
    """0 if ``path`` holds ``page``; else prints a unified diff to it and returns 1."""
    old = path.read_text(encoding="utf-8") if path.exists() else ""
    if old == page:
        return 0
    diff = difflib.unified_diff(old.splitlines(keepends=True), page.splitlines(keepends=True),
                                fromfile=str(path), tofile=f"{path} (rendered)")
    sys.stdout.writelines(diff)
    print(f"{path} is stale: run `{COMMAND}`", file=sys.stderr)
    return 1


def main(argv: Optional[List[str]] = None) -> int:
    """The command line: writes the page, or with ``--check`` compares it; returns the exit status."""
    parser = argparse.ArgumentParser(prog="python -m mannhil_plant.apidoc",
                                     description="Renders the mannhil_plant API reference as Markdown.")
    parser.add_argument("--check", action="store_true",
                        help="write nothing; exit 1 with a diff if OUT differs from the rendering")
    parser.add_argument("out", type=Path, metavar="OUT.md")
    args = parser.parse_args(argv)
    page = render()
    if args.check:
        return check(args.out, page)
    with open(args.out, "w", encoding="utf-8", newline="\n") as out:
        out.write(page)
    return 0


if __name__ == "__main__":
    sys.exit(main())
