#!/bin/sh
# The documentation checks can fail: each generator and the snippet runner is given a broken
# input and must refuse it, naming the problem.
#   sh tests/docs/run.sh [BUILD=build]      (make docs-check runs it; PYTHON: the venv's python)
set -u
build=${1:-build}
python=${PYTHON:-$build/venv/bin/python}
work=$(mktemp -d "${TMPDIR:-/tmp}/fbf-docs-test.XXXXXX")
trap 'rm -rf "$work"' EXIT INT TERM
failures=0
fail() { echo "tests/docs: FAILED: $*"; failures=$((failures + 1)); }

# expect_fail WHAT PATTERN COMMAND...: the command must exit non-zero and print PATTERN.
expect_fail() {
    what=$1; pattern=$2; shift 2
    if "$@" >"$work/log" 2>&1; then fail "$what: exited 0"; return; fi
    grep -q -- "$pattern" "$work/log" || { fail "$what: no '$pattern' in:"; cat "$work/log"; }
}

mkdir -p "$work/include/fiberfluid"
cp include/fiberfluid/paper.h "$work/include/fiberfluid/"
cref() { python3 scripts/c_reference.py "$work/include/fiberfluid.h" "$work/include/fiberfluid/paper.h" "$@"; }

# The headers as they are: documented.
cp include/fiberfluid.h "$work/include/fiberfluid.h"
cref -o "$work/c.md" >/dev/null 2>"$work/log" || { fail "the headers as they are:"; cat "$work/log"; }

# A function without a comment (its own paragraph, as a new section would add it).
sed 's|^#endif /\* FIBERFLUID_H \*/|\nFBF_API int fbf_undocumented_call(const fbf_body *body);\n\n&|' \
    include/fiberfluid.h > "$work/include/fiberfluid.h"
expect_fail "an undocumented function" "undocumented function fbf_undocumented_call" cref -o "$work/c.md"

# A function appended to a commented group it is no variant of (the position read-outs).
sed 's|^FBF_API fbf_status fbf_body_get_displacements(.*|&\nFBF_API fbf_status fbf_body_get_normals(const fbf_body *body, double *xyz);|' \
    include/fiberfluid.h > "$work/include/fiberfluid.h"
expect_fail "a function appended to a group" "undocumented function fbf_body_get_normals" cref -o "$work/c.md"

# An enum with a comment, one of whose values has none.
sed 's|^#endif /\* FIBERFLUID_H \*/|\n/* Colours. */\ntypedef enum fbf_colour {\n    FBF_RED, /* red */\n    FBF_GREEN\n} fbf_colour;\n\n&|' \
    include/fiberfluid.h > "$work/include/fiberfluid.h"
expect_fail "an undocumented enumerator" "undocumented enumerator FBF_GREEN" cref -o "$work/c.md"

# A struct and a macro without a comment.
sed 's|^#endif /\* FIBERFLUID_H \*/|\ntypedef struct fbf_bare { int x; } fbf_bare;\n\n#define FBF_BARE_LIMIT 3\n\n&|' \
    include/fiberfluid.h > "$work/include/fiberfluid.h"
expect_fail "an undocumented struct" "undocumented struct fbf_bare" cref -o "$work/c.md"
expect_fail "an undocumented macro" "undocumented macro FBF_BARE_LIMIT" cref -o "$work/c.md"

# --check: a reference that the header no longer gives (a comment changed) is stale.
cp include/fiberfluid.h "$work/include/fiberfluid.h"
cref -o "$work/c.md" >/dev/null
sed 's|/\* NULL is a no-op. \*/|/* NULL does nothing. */|' include/fiberfluid.h > "$work/include/fiberfluid.h"
expect_fail "a stale reference" "out of date" cref --check -o "$work/c.md"

# The Python check: a public function and a public method without docstrings.
mkdir -p "$work/py/badpkg"
cat > "$work/py/badpkg/__init__.py" <<'PY'
"""A package with two holes."""
__all__ = ["Thing", "helper"]
def helper(x):
    return x
class Thing:
    """A thing."""
    def method(self):
        return 1
    @property
    def value(self):
        """Its value."""
        return 2
PY
expect_fail "a function without a docstring" "badpkg.helper: no docstring" \
    env PYTHONPATH="$work/py" "$python" scripts/py_docstrings.py badpkg
expect_fail "a method without a docstring" "badpkg.Thing.method: no docstring" \
    env PYTHONPATH="$work/py" "$python" scripts/py_docstrings.py badpkg

# py_reference --check: a reference the docstrings no longer give is stale.
sed '1,/^## Classes/s/^Constants:/Constant:/' docs/reference/python.md > "$work/python.md"
expect_fail "a stale Python reference" "out of date" \
    env PYTHONPATH=python/src "$python" scripts/py_reference.py --check -o "$work/python.md"

# pdoc under -W error (as make docs runs it): a warning of pdoc's (a name in __all__ that does
# not resolve) fails it.
mkdir -p "$work/py/warnpkg"
printf '"""A package whose __all__ names a missing module."""\n__all__ = ["nothere"]\n' \
    > "$work/py/warnpkg/__init__.py"
expect_fail "a pdoc warning" "does not resolve" \
    env PYTHONPATH="$work/py" "$python" -W error -m pdoc warnpkg -o "$work/pdoc"

# The snippet runner: a Python snippet that raises, a C snippet that does not compile, and a
# README with no marked blocks.
good_c=$(awk '/^<!-- ci: run -->/{a=1;next} a&&/^```c/{i=1;print "<!-- ci: run -->";print;next} i{print} i&&/^```$/{exit}' README.md)
{ printf '# t\n\n<!-- ci: run -->\n```python\nimport fiberfluid\nraise SystemExit("broken on purpose")\n```\n\n'
  printf '%s\n' "$good_c"; } > "$work/README_py.md"
expect_fail "a Python snippet that fails" "snippet_1.py failed" \
    env PYTHON="$python" sh scripts/readme_snippets.sh "$work/README_py.md" "$build"
{ printf '# t\n\n<!-- ci: run -->\n```python\nprint("fine")\n```\n\n'
  printf '%s\n' "$good_c" | sed 's/fbf_body_get_pressure(body)/fbf_body_get_presure(body)/'; } > "$work/README_c.md"
expect_fail "a C snippet that does not compile" "does not compile" \
    env PYTHON="$python" sh scripts/readme_snippets.sh "$work/README_c.md" "$build"
printf '# t\n\n```python\nprint(1)\n```\n' > "$work/README_none.md"
expect_fail "a README without marked snippets" "want one of each" \
    env PYTHON="$python" sh scripts/readme_snippets.sh "$work/README_none.md" "$build"

# The link check: a link to a missing file and to a missing heading.
printf '# Page\n\n## A heading\n\n[ok](#a-heading) [gone](nowhere.md) [no such](#other)\n' > "$work/links.md"
expect_fail "a link to a missing file" "broken link nowhere.md" python3 scripts/doc_links.py "$work/links.md"
expect_fail "a link to a missing heading" "broken link #other" python3 scripts/doc_links.py "$work/links.md"

if [ "$failures" -ne 0 ]; then echo "tests/docs: $failures check(s) failed"; exit 1; fi
echo "tests/docs: every broken input was refused (16 checks)"
