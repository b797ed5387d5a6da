#!/usr/bin/env python3
"""Writes the type stubs (avalanche.pyi) of the built module by introspecting it.

Every function and method of the module carries its typed signature as the first line of its
docstring and every property its type as "type: text" (python/bindings.hpp); this turns them
into a stub, in the module's own order, with the docstrings. A member with neither is an error
(the build fails, naming it), so nothing is bound without a signature.
Usage: make_stubs.py OUT.pyi (with the module importable, e.g. PYTHONPATH=<build>/python)
"""
import inspect
import sys
import textwrap

HEADER = '''"""Type stubs of the avalanche module (generated from the built module by python/make_stubs.py)."""
import os
from typing import Any, Callable, Iterator, Sequence

import numpy as np
import numpy.typing as npt
'''

# Attributes an exception instance carries (set when the engine's error is translated).
EXCEPTION_ATTRS = {"SceneError": {"key": "str"}, "BlowUp": {"cause": "str", "step": "int"}}
# Members pybind11 adds itself; __repr__ has the standard signature.
SKIP = {"__module__", "__doc__", "__dict__", "__weakref__", "__new__", "__getstate__",
        "__setstate__", "_pybind11_conduit_v1_"}
STANDARD = {"__repr__": "__repr__(self) -> str", "__hash__": None}


def split_doc(obj, name):
    """(typed signature, rest of the docstring) of a bound function."""
    doc = inspect.getdoc(obj) or ""
    first, _, rest = doc.partition("\n")
    if first.startswith(name + "(") and "->" in first:
        return first, rest.strip()
    if name in STANDARD:
        return STANDARD[name], ""
    raise SystemExit(f"make_stubs: {name} has no typed signature in its docstring")


def docstring(text, indent):
    if not text:
        return ""
    body = text.replace("\\", "\\\\").replace('"""', '\\"\\"\\"')
    return textwrap.indent(f'"""{body}"""\n', indent)


def function(name, obj, indent, decorator=None):
    typed, rest = split_doc(obj, name)
    out = f"{indent}@{decorator}\n" if decorator else ""
    doc = docstring(rest, indent + "    ")
    return out + f"{indent}def {typed}:\n" + (doc or f"{indent}    ...\n")


def prop(name, obj, indent):
    doc = obj.__doc__ or ""
    kind, sep, text = doc.partition(": ")
    if not sep or not kind:
        raise SystemExit(f"make_stubs: property {name} has no 'type: ' docstring")
    return (f"{indent}@property\n{indent}def {name}(self) -> {kind}:\n" +
            docstring(text.strip(), indent + "    "))


def klass(name, cls):
    bases = ", ".join(b.__name__ for b in cls.__bases__ if b.__name__ != "pybind11_object")
    out = f"class {name}({bases}):\n" if bases else f"class {name}:\n"
    out += docstring(inspect.getdoc(cls) or "", "    ")
    for attr, kind in EXCEPTION_ATTRS.get(name, {}).items():
        out += f"    {attr}: {kind}\n"
    for member, value in vars(cls).items():
        if member in SKIP or (member == "__init__" and not (value.__doc__ or "").startswith(
                "__init__(")):  # pybind11's "no constructor" (or an exception's own)
            continue
        if member == "__hash__" and value is None:
            out += "    __hash__: None  # type: ignore[assignment]\n"
        elif isinstance(value, property):
            out += prop(member, value, "    ")
        elif isinstance(value, staticmethod):
            out += function(member, value.__func__, "    ", "staticmethod")
        elif callable(value):
            out += function(member, value, "    ")
        else:
            raise SystemExit(f"make_stubs: {name}.{member} is neither a method nor a property")
    return out


def stubs(module):
    parts = [HEADER, f"__version__: str\n"]
    for name, value in vars(module).items():
        if name.startswith("__"):
            continue
        if inspect.isclass(value):
            parts.append(klass(name, value))
        elif callable(value):
            parts.append(function(name, value, ""))
        else:
            raise SystemExit(f"make_stubs: {name} is neither a class nor a function")
    return "\n\n".join(p.rstrip("\n") for p in parts) + "\n"


def main():
    import avalanche
    text = stubs(avalanche)
    compile(text, "avalanche.pyi", "exec")  # the stub must at least be Python
    with open(sys.argv[1], "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
