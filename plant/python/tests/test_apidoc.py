"""The API reference: every public name, method, field and parameter documented,
and docs/python-sdk.md as the generator renders it (so it cannot go stale)."""

import argparse
import contextlib
import inspect
import io
import tempfile
import typing
import unittest
from pathlib import Path

import mannhil_plant
from mannhil_plant import apidoc

#: The committed page, found from this file: plant/python/tests → the repository root.
PAGE = Path(__file__).resolve().parents[3] / "docs" / "python-sdk.md"
#: The classes whose fields the reference tables.
FIELD_CLASSES = (mannhil_plant.RunParams, mannhil_plant.Outputs, mannhil_plant.Simulator)


def public_objects():
    """Every public name with its object."""
    return [(name, getattr(mannhil_plant, name)) for name in mannhil_plant.__all__]


def functions():
    """Every public function and method, with its title on the page."""
    found = []
    for name, obj in public_objects():
        if inspect.isclass(obj):
            found += [(f"{name}.{m}", f) for m, f in apidoc.public_members(obj)
                      if inspect.isfunction(f)]
        else:
            found.append((name, obj))
    return found


class Reference(unittest.TestCase):
    """What the page documents."""

    @classmethod
    def setUpClass(cls):
        cls.page = apidoc.render()

    def test_every_public_name_has_a_docstring_and_a_section(self):
        for name, obj in public_objects():
            self.assertTrue(apidoc.parse_doc(obj.__doc__).text, name)
            self.assertIn(f"\n## `{name}`\n", self.page, name)

    def test_every_public_method_and_property_is_documented_in_its_section(self):
        for name, obj in public_objects():
            if not inspect.isclass(obj):
                continue
            for member, value in apidoc.public_members(obj):
                self.assertTrue(apidoc.parse_doc(value.__doc__).text, f"{name}.{member}")
                self.assertIn(f"\n### `{name}.{member}`\n", self.page, f"{name}.{member}")

    def test_every_field_is_documented_and_every_documented_field_exists(self):
        for cls in FIELD_CLASSES:
            fields = {f.name for f in apidoc.class_fields(cls)}
            docs = apidoc.parse_doc(cls.__doc__).entries.get("Attributes", {})
            self.assertTrue(fields, cls.__name__)
            self.assertEqual(set(docs), fields, cls.__name__)
            for name in fields:
                self.assertTrue(docs[name], f"{cls.__name__}.{name}")
                self.assertIn(f"| `{name}` |", self.page, f"{cls.__name__}.{name}")

    def test_every_parameter_and_return_value_is_documented(self):
        for title, func in functions():
            doc = apidoc.parse_doc(func.__doc__)
            params = {p.name for p in apidoc.function_params(func)}
            self.assertEqual(set(doc.entries.get("Args", {})), params, title)
            self.assertTrue(all(doc.entries.get("Args", {}).values()), title)
            returned = inspect.signature(func).return_annotation
            if returned not in (None, inspect.Signature.empty, typing.NoReturn):
                self.assertTrue(doc.returns, f"{title} returns {returned}")

    def test_the_committed_page_is_the_rendering(self):
        self.assertTrue(PAGE.exists(), PAGE)
        self.assertEqual(PAGE.read_text(encoding="utf-8"), self.page,
                         f"docs/python-sdk.md is stale: run `{apidoc.COMMAND}`")


class Generator(unittest.TestCase):
    """The parser, the type names and ``--check``."""

    def test_a_docstring_splits_into_text_entries_and_returns(self):
        doc = apidoc.parse_doc('''Summary.

        More text.

        Args:
            a: The first,
                continued.
            b: The second.

        Returns:
            Something
            long.
        ''')
        self.assertEqual(doc.text, "Summary.\n\nMore text.")
        self.assertEqual(doc.entries, {"Args": {"a": "The first, continued.", "b": "The second."}})
        self.assertEqual(doc.returns, "Something long.")

    def test_types_read_as_source_without_module_prefixes(self):
        cases = [
            (typing.Optional[typing.Sequence[float]], "Optional[Sequence[float]]"),
            (typing.Union[typing.Sequence[float], mannhil_plant.Outputs],
             "Union[Sequence[float], Outputs]"),
            (typing.Tuple[float, ...], "Tuple[float, ...]"),
            (typing.NoReturn, "NoReturn"),
            (argparse.Namespace, "argparse.Namespace"),
        ]
        for annotation, text in cases:
            self.assertEqual(apidoc.type_text(annotation), text)

    def test_check_passes_on_the_rendering_and_prints_a_diff_otherwise(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "python-sdk.md"
            self.assertEqual(apidoc.main([str(out)]), 0)
            self.assertEqual(self.check(out), (0, ""))
            out.write_text(out.read_text(encoding="utf-8").replace("## `serve`", "## `served`"),
                           encoding="utf-8")
            status, diff = self.check(out)
            self.assertEqual(status, 1)
            self.assertIn("-## `served`\n+## `serve`\n", diff)

    @staticmethod
    def check(out):
        """``apidoc --check out``: its status and what it printed on stdout."""
        stdout = io.StringIO()
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(io.StringIO()):
            status = apidoc.main(["--check", str(out)])
        return status, stdout.getvalue()


if __name__ == "__main__":
    unittest.main()
