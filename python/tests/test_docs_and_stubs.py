"""Every public name has a docstring with its units, and the type stubs list every name."""
import ast
import pathlib

import tcpcal

PUBLIC_FUNCTIONS = ["calibrate", "calibrate_dataset", "check", "contact", "detect", "plan",
                    "read_image", "simulate", "tool_data"]


def test_every_function_has_a_docstring_with_units():
    for name in PUBLIC_FUNCTIONS:
        doc = getattr(tcpcal, name).__doc__
        assert doc and len(doc) > 150, name
        assert "mm" in doc or "px" in doc or "uint8" in doc, name


def test_help_of_calibrate_reads_like_the_cli_docs():
    doc = tcpcal.calibrate.__doc__
    for word in ["base_from_flange", "(N, 4, 4)", "observations", "images", "points",
                 "sigma_px", "robot_sigma_mm", "InputError", "DegenerateDesignError", "GIL"]:
        assert word in doc, word


def test_the_stubs_name_every_public_name():
    stub = pathlib.Path(tcpcal.__file__).with_name("__init__.pyi")
    tree = ast.parse(stub.read_text())
    declared = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    public = {n for n in dir(tcpcal._tcpcal) if not n.startswith("_")}
    assert public == declared, (public - declared, declared - public)


def test_the_example_in_the_docs_is_the_example_ctest_runs():
    root = pathlib.Path(__file__).resolve().parents[2]
    doc = (root / "docs" / "python.md").read_text()
    block = doc.split("```python\n", 1)[1].split("```", 1)[0]
    assert block == (root / "examples" / "python_calibrate.py").read_text()
