#!/usr/bin/env python3
"""The C reference (docs/reference/c.md) from the public headers' comments.

    python3 scripts/c_reference.py include/fiberfluid.h include/fiberfluid/paper.h -o docs/reference/c.md
    python3 scripts/c_reference.py --check ... -o docs/reference/c.md   # fails when the file is stale

A header is read as paragraphs (runs of non-blank lines; a struct, enum or inline body belongs
to the paragraph it opens). A declaration is documented by a comment right before it or on its line;
one without belongs to the commented group above it when a comment of its paragraph names it,
when it is a variant of the group's first or the previous declaration (fbf_body_create_ex), or
when it is a macro of the previous one's family (FBF_AXIS_Y). Every public name must be documented: each FBF_API and FBF_INLINE function, each
struct, enum and function-pointer typedef, each enumerator (a comment on its line, the line
before it, or the enum's own comment for the first value when it says what 0 is), each FBF_
macro (a comment before it in its paragraph or on its line). A name that is not is printed as
`file:line: undocumented NAME` and the script exits 1: warnings are errors.
Only the standard library: runs with any python3 >= 3.6.
"""
import argparse
import os
import re
import sys

# Macros that are the header's machinery, not API.
INTERNAL_MACROS = {"FBF_STRINGIFY_", "FBF_STRINGIFY", "FBF_INLINE", "FBF_EXPORT", "FBF_API"}
GUARD = re.compile(r"^#(ifndef|define|endif)\s*/?\*?\s*FIBERFLUID\w*_H\b")

FUNC = re.compile(r"^(FBF_API|FBF_INLINE)\b[^(]*?\b(fbf_\w+)\s*\(")
TYPEDEF_AGG = re.compile(r"^typedef\s+(struct|enum)\s+(\w+)\s*\{")
TYPEDEF_OPAQUE = re.compile(r"^typedef\s+struct\s+(\w+)\s+(\w+)\s*;")
TYPEDEF_FNPTR = re.compile(r"^typedef\s+[^(]*\(\s*\*\s*(\w+)\s*\)")
DEFINE = re.compile(r"^#define\s+(FBF_\w+)")
ENUMERATOR = re.compile(r"^\s*(FBF_[A-Z0-9_]+)\s*(=\s*[^,/]+)?,?")
SECTION = re.compile(r"^/\* =+\s*$")


class Decl:
    def __init__(self, kind, name, line):
        self.kind, self.name, self.line = kind, name, line


def family(name):
    return name.rsplit("_", 1)[0] if "_" in name else name


def in_group(decl, prev, head, text):
    """Whether a declaration with no comment of its own belongs to the commented group above it
    (the header's style: one comment over the generators, over the position read-outs): its
    name is in a comment of the paragraph, or it is a variant of the group's first or the
    previous declaration (one name a prefix of the other: fbf_body_create_ex, fbf_mesh_quality
    after fbf_mesh_quality_sized), or a macro of the previous macro's family (FBF_AXIS_Y after
    FBF_AXIS_X). A new function appended to a group it is no variant of needs its comment."""
    comments = " ".join(re.findall(r"/\*.*?\*/", text, re.S))
    if re.search(r"\b%s\b" % re.escape(decl.name), comments):
        return True
    for other in (head, prev):
        if other and (decl.name.startswith(other.name) or other.name.startswith(decl.name)):
            return True
    return bool(prev and decl.kind == prev.kind == "macro" and family(decl.name) == family(prev.name))


def comment_text(lines):
    """The text of C comments, without their delimiters and leading stars."""
    out = []
    for raw in lines:
        s = raw.strip()
        s = re.sub(r"^/\*+\s?", "", s)
        s = re.sub(r"\s*\*+/\s*$", "", s)
        s = re.sub(r"^\*\s?", "", s)
        if set(s) <= {"="}:
            s = ""
        out.append(s)
    return "\n".join(out).strip()


def markdown(text):
    """Comment text as Markdown that shows exactly the text: the characters Markdown would read
    as emphasis or HTML escaped, every line break kept, leading spaces kept."""
    out = []
    for line in text.split("\n"):
        line = re.sub(r"([\\`*_<>\[\]#|])", r"\\\1", line)
        lead = len(line) - len(line.lstrip(" "))
        if lead and not line.lstrip().startswith("- "):
            line = "&nbsp;" * lead + line.lstrip(" ")
        out.append(line + ("  " if line else ""))
    return "\n".join(out).rstrip()


def paragraphs(lines):
    """Runs of non-blank lines; braces keep a paragraph open."""
    para, depth, start = [], 0, 0
    for i, line in enumerate(lines):
        if not line.strip() and depth == 0 and not in_comment(para):
            if para:
                yield start, para
            para = []
            continue
        if not para:
            start = i
        para.append(line)
        code = strip_comments_line(line)
        depth += code.count("{") - code.count("}")
    if para:
        yield start, para


def in_comment(para):
    text = "\n".join(para)
    return text.count("/*") > text.count("*/")


def strip_comments_line(line):
    return re.sub(r"/\*.*?(\*/|$)", "", line)


def split_para(para):
    """Lines as (is_comment, text) with multi-line comments joined to their lines."""
    items, buf, open_ = [], [], False
    for line in para:
        s = line.strip()
        if open_:
            buf.append(line)
            if "*/" in s:
                items.append((True, buf))
                buf, open_ = [], False
            continue
        if s.startswith("/*"):
            if "*/" in s:
                items.append((True, [line]))
            else:
                buf, open_ = [line], True
            continue
        items.append((False, [line]))
    if buf:
        items.append((True, buf))
    return items


def scan(path, text):
    """[(first line number, section title, comment, code lines, decls, problems)] for one header."""
    lines = text.split("\n")
    entries, section = [], ""
    for start, para in paragraphs(lines):
        items = split_para(para)
        if items and items[0][0] and SECTION.match(items[0][1][0].strip()):
            title = comment_text(items[0][1]).split("\n")
            section = title[0].rstrip(".") if title else section
            rest = "\n".join(title[1:]).strip()
            items = items[1:]
            if not items:
                continue
            if rest:  # the section's comment introduces the declarations right below it
                items.insert(0, (True, ["/* " + rest + " */"]))
        lead, code, decls, problems = [], [], [], []
        seen_decl = seen_comment = False
        run_head = prev_decl = None
        enum, enum_doc, prev_comment = None, False, False
        lineno = start
        for is_comment, chunk in items:
            n = lineno + 1
            lineno += len(chunk)
            if is_comment:
                if not seen_decl:
                    lead.extend(chunk)
                else:
                    code.extend(chunk)
                prev_comment = seen_comment = True
                continue
            line = chunk[0]
            s = line.strip()
            has_trailing = "/*" in line
            found = None
            if GUARD.match(s) or s.startswith("#include") or s.startswith(("#if", "#elif", "#else", "#endif")):
                if not seen_decl:
                    lead = []
                continue
            m = FUNC.match(s)
            if m and not found:
                found = Decl("function" if m.group(1) == "FBF_API" else "inline function", m.group(2), n)
            m = TYPEDEF_AGG.match(s)
            if m and not found:
                found = Decl(m.group(1), m.group(2), n)
                if m.group(1) == "enum":
                    enum, enum_doc = m.group(2), bool(lead) or prev_comment
            m = TYPEDEF_OPAQUE.match(s)
            if m and not found:
                found = Decl("opaque struct", m.group(2), n)
            m = TYPEDEF_FNPTR.match(s)
            if m and not found:
                found = Decl("function type", m.group(1), n)
            m = DEFINE.match(s)
            if m and not found and m.group(1) not in INTERNAL_MACROS:
                found = Decl("macro", m.group(1), n)
            if enum and not found:
                m = ENUMERATOR.match(line)
                if m and not s.startswith("}"):
                    doc = has_trailing or prev_comment or (enum_doc and "= 0" in s)
                    d = Decl("enumerator", m.group(1), n)
                    decls.append(d)
                    if not doc:
                        problems.append(d)
                if s.startswith("}"):
                    enum = None
            if found:
                # A comment anywhere before it in the paragraph: the header documents groups
                # (one comment over the mesh generators, over the position read-outs).
                documented = has_trailing or prev_comment or (seen_comment and in_group(
                    found, prev_decl, run_head, "\n".join(para)))
                if prev_comment or has_trailing:
                    run_head = found
                prev_decl = found
                decls.append(found)
                if not documented:
                    problems.append(found)
                seen_decl = True
            code.append(line)
            prev_comment = False
        if decls:
            entries.append((start + 1, section, comment_text(lead), code, decls, problems))
    return entries


def render(headers):
    out = ["# C reference", "",
           "Generated by `scripts/c_reference.py` (`make docs`) from the comments of the public "
           "headers; do not edit: change the header and run `make docs`. What each call may "
           "return is in its comment; the conventions (0-based indices, units, errors, threads) "
           "are in the header's first comment, repeated below.", ""]
    body, index, problems = [], [], []
    for path, text in headers:
        entries = scan(path, text)
        rel = os.path.relpath(path).replace(os.sep, "/")
        top = re.match(r"\s*/\*(.*?)\*/", text, re.S)
        body += ["## `%s`" % rel, ""]
        if top:
            body += [markdown(comment_text(top.group(0).split("\n"))), ""]
        section = None
        for line, sec, doc, code, decls, bad in entries:
            problems += [(rel, d) for d in bad]
            if sec != section and sec:
                body += ["### %s" % sec, ""]
                section = sec
            names = [d for d in decls if d.kind != "enumerator"] or decls
            for d in decls:
                index.append((d.name, d.kind, rel))
            body.append("".join('<a id="%s"></a>' % d.name for d in decls))
            body += ["#### %s" % ", ".join("`%s`" % d.name for d in names), ""]
            if doc:
                body += [markdown(doc), ""]
            body += ["```c"] + [c.rstrip() for c in code] + ["```", "", "%s:%d" % (rel, line), ""]
    out += ["## Index", "", "| name | kind | header |", "| --- | --- | --- |"]
    for name, kind, rel in sorted(index, key=lambda t: t[0].lower()):
        out.append("| [`%s`](#%s) | %s | `%s` |" % (name, name, kind, rel))
    out.append("")
    return "\n".join(out + body), problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("headers", nargs="+")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--check", action="store_true", help="fail when OUTPUT differs from the headers")
    args = ap.parse_args()
    headers = []
    for h in args.headers:
        with open(h, encoding="utf-8") as f:
            headers.append((h, f.read()))
    doc, problems = render(headers)
    for rel, d in problems:
        print("%s:%d: undocumented %s %s (a comment right before it or on its line, or its name in its group's comment)"
              % (rel, d.line, d.kind, d.name), file=sys.stderr)
    if problems:
        print("c_reference: %d undocumented public name(s)" % len(problems), file=sys.stderr)
        return 1
    if args.check:
        try:
            with open(args.output, encoding="utf-8") as f:
                old = f.read()
        except OSError as e:
            print("c_reference: %s: %s (run make docs)" % (args.output, e.strerror), file=sys.stderr)
            return 1
        if old != doc:
            print("c_reference: %s is out of date with the headers: run make docs" % args.output,
                  file=sys.stderr)
            return 1
        return 0
    os.makedirs(os.path.dirname(args.output) or ".", exist_ok=True)
    with open(args.output, "w", encoding="utf-8") as f:
        f.write(doc)
    count = sum(1 for _ in re.finditer(r'<a id="', doc))
    print("c_reference: %d names into %s" % (count, args.output))
    return 0


if __name__ == "__main__":
    sys.exit(main())
