#!/usr/bin/env python3
"""Fails when a public name of the Python package has no docstring of its own.

    PYTHONPATH=python/src python3 scripts/py_docstrings.py [module]

Public: every name in the module's __all__ (a module without __all__: the names without a
leading underscore), and of each public class every attribute it defines itself (methods,
properties, classmethods, staticmethods) whose name has no leading underscore, plus __init__
when the class defines one with parameters of its own (its docstring or the class's must say what
they are: the class's is accepted). Enum members and plain constants (ints, floats, strings)
need none (pdoc shows their values; a `#:` comment documents them). Prints `NAME: no docstring`
for each and exits 1: warnings are errors, as pdoc's under `-W error` (make docs runs both).
"""
import enum
import importlib
import inspect
import sys


def own_doc(obj):
    doc = getattr(obj, "__doc__", None)
    return bool(doc and doc.strip())


def class_problems(qual, cls):
    out = []
    if not own_doc(cls) or (issubclass(cls, enum.Enum) and cls.__doc__ == enum.Enum.__doc__):
        out.append(qual)
    for name, attr in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(cls, enum.EnumMeta) and isinstance(attr, cls):
            continue
        target = attr
        if isinstance(attr, (classmethod, staticmethod)):
            target = attr.__func__
        if isinstance(attr, property):
            target = attr.fget
        if not (inspect.isfunction(target) or isinstance(attr, property)):
            continue
        if not own_doc(target):
            out.append("%s.%s" % (qual, name))
    return out


def main(argv):
    modname = argv[1] if len(argv) > 1 else "fiberfluid"
    mod = importlib.import_module(modname)
    names = getattr(mod, "__all__", None) or [n for n in vars(mod) if not n.startswith("_")]
    problems, checked = [], 0
    if not own_doc(mod):
        problems.append(modname)
    for name in names:
        obj = getattr(mod, name)
        qual = "%s.%s" % (modname, name)
        checked += 1
        if inspect.isclass(obj):
            problems += class_problems(qual, obj)
        elif inspect.isfunction(obj) or inspect.isbuiltin(obj):
            if not own_doc(obj):
                problems.append(qual)
    for p in problems:
        print("%s: no docstring" % p, file=sys.stderr)
    if problems:
        print("py_docstrings: %d public name(s) without a docstring" % len(problems), file=sys.stderr)
        return 1
    print("py_docstrings: %d public names of %s documented" % (checked, modname))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
