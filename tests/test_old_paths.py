"""The flat layout's module paths (up to 0.1) still import, with a DeprecationWarning
that names the new place, and give the module now there (docs/architecture.rst)."""

import importlib
import subprocess
import sys

import pytest

import indicial


@pytest.mark.parametrize("old,new", sorted(indicial._MOVED.items()))
def test_an_old_module_path_imports_the_new_module_with_a_warning(old, new):
    sys.modules.pop(old, None)
    with pytest.warns(DeprecationWarning, match=rf"{old} has moved to {new}"):
        module = importlib.import_module(old)
    assert module is importlib.import_module(new)
    assert module.__spec__.name == new  # its relative imports still work, unwarned


def test_the_old_readme_snippet_still_runs():
    """``from indicial.bridges import read_bridge_case`` (the 0.1 README) in a fresh
    interpreter: it works, and the warning says where the function lives now."""
    code = ("import warnings; warnings.simplefilter('always')\n"
            "from indicial.bridges import read_bridge_case\n"
            "from indicial.rational import fit_rational\n"
            "print(read_bridge_case.__module__, fit_rational.__module__)\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert run.stdout.split() == ["indicial.cases.bridges", "indicial.identify.rational"]
    assert "indicial.bridges has moved to indicial.cases.bridges" in run.stderr


@pytest.mark.parametrize("name", ["presets", "bridges", "rational", "studies", "cases",
                                  "structure", "plotting"])
def test_the_public_submodules_are_attributes_without_a_warning(name):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert getattr(indicial, name).__name__.startswith("indicial.")
