#!/usr/bin/env python3
"""The Python reference (docs/reference/python.md) from the package's docstrings.

    PYTHONPATH=python/src python3 scripts/py_reference.py -o docs/reference/python.md [--check]

Every name of fiberfluid.__all__: classes with their signature, docstring and each public
method and property (those the class defines itself), enums with their members, functions with
their signature, constants with their value. --check fails when the file is not what the
docstrings give (run make docs). The HTML pages of the same docstrings: pdoc (make docs, in
build/docs/python/). scripts/py_docstrings.py is the check that every one has a docstring.
"""
import argparse
import enum
import importlib
import inspect
import re
import sys

ROLE = re.compile(r":(?:class|meth|func|attr|mod|data|exc|obj):`~?([^`]+)`")


def md(doc):
    """reST-flavoured docstring text as Markdown: roles and ``literals`` as code spans; outside
    code spans the characters Markdown would take as emphasis or HTML are escaped."""
    if not doc:
        return ""
    doc = ROLE.sub(lambda m: "``%s``" % m.group(1), doc)
    doc = doc.replace("::\n", ":\n")
    parts = re.split(r"(``.+?``)", doc, flags=re.S)
    out = []
    for p in parts:
        if p.startswith("``") and p.endswith("``") and len(p) > 4:
            out.append("`%s`" % p[2:-2].replace("\n", " "))
        else:
            out.append(re.sub(r"([*_<>\[\]|])", r"\\\1", p))
    text = "".join(out)
    # indented blocks (examples) as code
    lines, res, in_code = text.split("\n"), [], False
    for line in lines:
        if line.startswith("    ") and not in_code and (not res or not res[-1].strip()):
            res.append("```python")
            in_code = True
        if in_code and line.strip() and not line.startswith("    "):
            res += ["```", ""]
            in_code = False
        res.append(line[4:].replace("\\", "") if in_code else line)
    if in_code:
        while res and not res[-1].strip():
            res.pop()
        res.append("```")
    return "\n".join(res).strip()


def annotation(a):
    return a if isinstance(a, str) else inspect.formatannotation(a)


def signature(name, obj):
    """name(params) -> result, the annotations as written (the package's are strings)."""
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return name
    params, star_done = [], False
    for p in sig.parameters.values():
        if p.kind == p.KEYWORD_ONLY and not star_done:
            params.append("*")
        star_done = star_done or p.kind in (p.VAR_POSITIONAL, p.KEYWORD_ONLY)
        text = {p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "") + p.name
        if p.annotation is not p.empty:
            text += ": " + annotation(p.annotation)
        if p.default is not p.empty:
            text += (" = " if p.annotation is not p.empty else "=") + repr(p.default)
        params.append(text)
    out = "%s(%s)" % (name, ", ".join(params))
    if sig.return_annotation is not sig.empty:
        out += " -> " + annotation(sig.return_annotation)
    return out


def member_entries(cls):
    out = []
    for name, attr in vars(cls).items():
        if name.startswith("_"):
            continue
        kind, target = "method", attr
        if isinstance(attr, classmethod):
            kind, target = "classmethod", attr.__func__
        elif isinstance(attr, staticmethod):
            kind, target = "staticmethod", attr.__func__
        elif isinstance(attr, property):
            kind, target = "property", attr.fget
        elif not inspect.isfunction(attr):
            continue
        head = name if kind == "property" else signature(name, target)
        if kind == "classmethod" or kind == "staticmethod":
            head = "%s.%s" % (cls.__name__, head)
        out.append("- **`%s`** (%s)%s" % (head, kind, ("\n\n" + indent(md(inspect.getdoc(target))) + "\n")
                                          if inspect.getdoc(target) else ""))
    return out


def indent(text):
    return "\n".join(("  " + l) if l.strip() else "" for l in text.split("\n"))


def constant(value: object) -> str:
    """A constant as the reference shows it: a submodule by its name (its repr holds the path of
    the checkout, which would make the file differ between checkouts), anything else its repr."""
    if inspect.ismodule(value):
        return "<module %r>" % value.__name__
    return repr(value)


def render(modname):
    mod = importlib.import_module(modname)
    names = list(getattr(mod, "__all__", [n for n in vars(mod) if not n.startswith("_")]))
    classes = sorted((n for n in names if inspect.isclass(getattr(mod, n))
                      and not issubclass(getattr(mod, n), (enum.Enum, BaseException))), key=str.lower)
    enums = sorted((n for n in names if inspect.isclass(getattr(mod, n))
                    and issubclass(getattr(mod, n), enum.Enum)), key=str.lower)
    errors = [n for n in names if inspect.isclass(getattr(mod, n)) and issubclass(getattr(mod, n), BaseException)]
    funcs = sorted((n for n in names if inspect.isfunction(getattr(mod, n))), key=str.lower)
    consts = [n for n in names if n not in classes + enums + errors + funcs]
    out = ["# Python reference", "",
           "Generated by `scripts/py_reference.py` (`make docs`) from the docstrings of the "
           "`%s` package; do not edit: change the docstring and run `make docs`. The same as HTML: "
           "`make docs`, then `build/docs/python/index.html` (pdoc)." % modname, ""]
    out += [md(inspect.getdoc(mod)), ""]
    out += ["Contents: " + ", ".join("[`%s`](#%s)" % (n, n.lower()) for n in classes + funcs + enums + errors), ""]
    if consts:
        out += ["Constants: " + ", ".join("`%s` = `%s`" % (n, constant(getattr(mod, n))) for n in consts), ""]
    out += ["## Classes", ""]
    for n in classes:
        cls = getattr(mod, n)
        out += ["### `%s`" % n, "", "```python", "class %s" % signature(n, cls), "```", "",
                md(inspect.getdoc(cls)), ""] + member_entries(cls) + [""]
    out += ["## Functions", ""]
    for n in funcs:
        f = getattr(mod, n)
        out += ["### `%s`" % n, "", "```python", signature(n, f), "```", "", md(inspect.getdoc(f)), ""]
    out += ["## Enums", ""]
    for n in enums:
        e = getattr(mod, n)
        out += ["### `%s`" % n, "", md(inspect.getdoc(e)), "",
                ", ".join("`%s` = %r" % (m.name, m.value) for m in e), ""]
    out += ["## Exceptions", ""]
    for n in errors:
        e = getattr(mod, n)
        base = ", ".join(b.__name__ for b in e.__bases__)
        out += ["### `%s`" % n, "", "(%s) %s" % (base, md(inspect.getdoc(e))), ""]
    return "\n".join(out).rstrip() + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--module", default="fiberfluid")
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    doc = render(args.module)
    if args.check:
        try:
            old = open(args.output, encoding="utf-8").read()
        except OSError as e:
            print("py_reference: %s: %s (run make docs)" % (args.output, e.strerror), file=sys.stderr)
            return 1
        if old != doc:
            print("py_reference: %s is out of date with the docstrings: run make docs" % args.output,
                  file=sys.stderr)
            return 1
        return 0
    with open(args.output, "w", encoding="utf-8") as f:
        f.write(doc)
    print("py_reference: %s" % args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
