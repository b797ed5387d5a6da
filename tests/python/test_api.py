"""What Python users expect of a module: signatures, docstrings, reprs, stubs that match."""
import ast
import inspect
import os
import subprocess
import sys

import pytest

import avalanche as av
from conftest import QUICK, SHORT

STUBS = os.path.join(os.path.dirname(av.__file__), "avalanche.pyi")
MAKE_STUBS = os.path.join(os.path.dirname(__file__), "..", "..", "python", "make_stubs.py")


def classes():
    return {n: v for n, v in vars(av).items() if inspect.isclass(v)}


def test_signatures_and_help_show_parameters_and_defaults():
    sig = inspect.signature(av.Simulation.run)
    assert str(sig) == ("(self, /, *, steps=None, strain=None, progress=False, callback=None, "
                        "every=1)")
    assert str(inspect.signature(av.Simulation)) == (
        "(scene, *, threads=None, output=None, overwrite=False)")
    assert inspect.signature(av.Scene.load).parameters["set"].default is None
    assert inspect.signature(av.RunFile.snapshot).parameters["which"].default == -1
    assert list(inspect.signature(av.analyze).parameters)[:2] == ["runs", "s_window"]
    text = av.Simulation.place.__doc__
    assert text.startswith("place(self, tags: npt.ArrayLike | None = None, *, x:")
    import pydoc
    shown = pydoc.render_doc(av.Simulation.run, renderer=pydoc.plaintext)
    assert "run(self, /, *, steps=None, strain=None, progress=False" in shown
    assert "steps: int | None = None" in shown


def test_every_property_has_a_type_and_a_docstring():
    missing = []
    for name, cls in classes().items():
        for member, value in vars(cls).items():
            if isinstance(value, property):
                kind, sep, text = (value.__doc__ or "").partition(": ")
                if not sep or not kind or len(text) < 5:
                    missing.append(f"{name}.{member}")
    assert missing == []


def test_reprs_say_what_an_object_is(tmp_path):
    with av.Simulation(av.Scene.load(QUICK, set=SHORT), output=tmp_path / "r.h5") as sim:
        sim.run(steps=20)
        p, c = sim.particles, sim.contacts
        assert repr(p) == "Particles(N=512, step 20, columns 13)"
        assert repr(c).startswith(f"Contacts({len(c)} slots, ")
        assert repr(c).endswith(" touching, step 20)")
        assert repr(sim.system("stress")).startswith("System(stress, reads: ")
        assert repr(sim).endswith("N=512, step 20/3000)")
        assert inspect.signature(sim.run).parameters["steps"].default is None  # bound
        sim.run(steps=1)
        assert repr(p) == "Particles(stale: taken at step 20; take sim.particles again)"
        assert repr(sim.observables).startswith("Observables(at_step=21, sigma=")


def stub_functions(tree):
    """{qualified name: ast.FunctionDef} of a stub, properties apart."""
    out, props = {}, {}
    for node in tree.body:
        body = node.body if isinstance(node, ast.ClassDef) else [node]
        prefix = node.name + "." if isinstance(node, ast.ClassDef) else ""
        for f in body:
            if isinstance(f, ast.FunctionDef):
                is_prop = any(isinstance(d, ast.Name) and d.id == "property"
                              for d in f.decorator_list)
                (props if is_prop else out)[prefix + f.name] = f
    return out, props


def stub_parameters(f):
    """(name, kind, default) of a stub function, as inspect names them."""
    a = f.args
    P = inspect.Parameter
    plain = a.posonlyargs + a.args
    defaults = [None] * (len(plain) - len(a.defaults)) + a.defaults
    out = []
    for k, (arg, d) in enumerate(zip(plain, defaults)):
        kind = P.POSITIONAL_ONLY if k < len(a.posonlyargs) else P.POSITIONAL_OR_KEYWORD
        out.append((arg.arg, kind, P.empty if d is None else ast.literal_eval(d)))
    if a.vararg:
        out.append((a.vararg.arg, P.VAR_POSITIONAL, P.empty))
    for arg, d in zip(a.kwonlyargs, a.kw_defaults):
        out.append((arg.arg, P.KEYWORD_ONLY, P.empty if d is None else ast.literal_eval(d)))
    return out


def runtime(qualified):
    obj = av
    for part in qualified.split("."):
        obj = getattr(obj, part)
    return obj


def test_the_built_stubs_are_the_module_s():
    # The build wrote them from the module; written again now, they are the same text.
    with open(STUBS) as f:
        built = f.read()
    fresh = subprocess.run([sys.executable, MAKE_STUBS, "/dev/stdout"], capture_output=True,
                           text=True, env={**os.environ}, check=True).stdout
    assert fresh == built
    tree = ast.parse(built)
    functions, props = stub_functions(tree)
    # Every stub function has the runtime's parameters, names, kinds and defaults.
    checked = 0
    for name, f in functions.items():
        if name.endswith("__repr__"):
            continue
        obj = runtime(name)
        if name.endswith("__init__"):
            sig = inspect.signature(runtime(name.rsplit(".", 1)[0]))  # the class, self dropped
            want = stub_parameters(f)[1:]
        else:
            sig = inspect.signature(obj)
            want = stub_parameters(f)
        got = [(p.name, p.kind, p.default) for p in sig.parameters.values()]
        # The text signature marks self positional-only; the stub may write it plainly.
        got = [(n, inspect.Parameter.POSITIONAL_OR_KEYWORD if n == "self" else k, d)
               for n, k, d in got]
        want = [(n, inspect.Parameter.POSITIONAL_OR_KEYWORD if n == "self" else k, d)
                for n, k, d in want]
        assert got == want, name
        checked += 1
    assert checked == len([n for n in functions if not n.endswith("__repr__")]) > 30
    # Every property of the stub is one of the module and the other way round.
    runtime_props = {f"{n}.{m}" for n, c in classes().items()
                     for m, v in vars(c).items() if isinstance(v, property)}
    assert set(props) == runtime_props
    # Every public class and function of the module is in the stub.
    public = {n for n in vars(av) if not n.startswith("__")}
    top = {node.name for node in tree.body if isinstance(node, (ast.ClassDef, ast.FunctionDef))}
    assert public == top
