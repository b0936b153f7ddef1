#!/usr/bin/env python3
"""Checks the relative links and pictures of README.md and docs/*.md: each must name a file of
the checkout, and a #fragment into a Markdown file one of its headings or <a id> anchors.

    python3 scripts/doc_links.py [FILE.md ...]      (default: README.md docs/*.md docs/reference/*.md)

Prints `FILE:LINE: broken link TARGET` for each and exits 1. Web links are not fetched.
"""
import glob
import os
import re
import sys

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)|<img[^>]*\bsrc=\"([^\"]+)\"")


def anchors(path):
    """GitHub's heading slugs and the explicit <a id> of a Markdown file."""
    out = set()
    with open(path, encoding="utf-8") as f:
        text = f.read()
    text_no_code = re.sub(r"```.*?```", "", text, flags=re.S)
    for h in re.findall(r"^#+\s+(.*)$", text_no_code, re.M):
        slug = re.sub(r"[^\w\- ]", "", h.strip().lower()).replace(" ", "-")
        out.add(slug)
    out.update(a.lower() for a in re.findall(r'<a id="([^"]+)"', text))
    return out


def main(argv):
    files = argv[1:] or (["README.md"] + sorted(glob.glob("docs/*.md")) + sorted(glob.glob("docs/reference/*.md")))
    bad = 0
    for md in files:
        with open(md, encoding="utf-8") as f:
            lines = f.read().split("\n")
        in_code = False
        for n, line in enumerate(lines, 1):
            if line.startswith("```"):
                in_code = not in_code
            if in_code:
                continue
            for m in LINK.finditer(line):
                target = m.group(1) or m.group(2)
                if re.match(r"^[a-z]+:", target):
                    continue
                path, _, frag = target.partition("#")
                full = os.path.normpath(os.path.join(os.path.dirname(md), path)) if path else md
                if not os.path.exists(full):
                    print("%s:%d: broken link %s (no %s)" % (md, n, target, full))
                    bad += 1
                elif frag and full.endswith(".md") and frag.lower() not in anchors(full):
                    print("%s:%d: broken link %s (no heading or anchor #%s in %s)" % (md, n, target, frag, full))
                    bad += 1
    if bad:
        print("doc_links: %d broken link(s)" % bad)
        return 1
    print("doc_links: the links of %d files resolve" % len(files))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
