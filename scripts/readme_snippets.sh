#!/bin/sh
# Runs the README's snippets as pasted: every fenced ```python or ```c block that follows a line
# `<!-- ci: run -->` is written to a scratch folder and run from the checkout's root (where a
# reader pastes it): the C one compiled with the library's warnings against BUILD's static
# library and run, the Python one run by PYTHON (the venv that make test-python made, with the
# package installed). A snippet that fails to compile, exits non-zero or writes to stderr fails
# the script, and so does a README with no such python and c block.
#   sh scripts/readme_snippets.sh [README.md] [BUILD=build]
# Environment: PYTHON (default BUILD/venv/bin/python), CC (cc), FBF_LIBS (the link line's
# libraries, as the Makefile's LIBS), WANT (default "python c": the kinds of block the file must
# have; "c" for a page whose Python blocks are not marked, such as docs/tutorial.md), EXTRACT (a
# folder: only write the snippets there, as snippet_N.py / snippet_N.c, and run none: the wheel's
# test runs the Python one from the installed wheel).
set -eu
readme=${1:-README.md}
build=${2:-build}
python=${PYTHON:-$build/venv/bin/python}
cc=${CC:-cc}
libs=${FBF_LIBS:--lcholmod -lklu -lamd -lcolamd -lbtf -lsuitesparseconfig -lccd -lm}
work=$(mktemp -d "${TMPDIR:-/tmp}/fbf-readme.XXXXXX")
trap 'rm -rf "$work"' EXIT INT TERM

# Each marked block into $work/snippet_N.LANG.
awk -v dir="$work" '
    /^<!-- ci: run -->[ \t]*$/ { armed = 1; next }
    armed && /^```(python|c)[ \t]*$/ { lang = substr($0, 4); gsub(/[ \t]/, "", lang);
        n++; file = sprintf("%s/snippet_%d.%s", dir, n, lang == "python" ? "py" : "c");
        inside = 1; armed = 0; next }
    inside && /^```[ \t]*$/ { inside = 0; close(file); next }
    inside { print > file; next }
    { armed = 0 }
' "$readme"

if [ -n "${EXTRACT:-}" ]; then
    mkdir -p "$EXTRACT" && cp "$work"/snippet_* "$EXTRACT"/
    exit 0
fi

want=${WANT:-python c}
npy=$(ls "$work"/*.py 2>/dev/null | wc -l)
nc=$(ls "$work"/*.c 2>/dev/null | wc -l)
for kind in $want; do
    case $kind in python) n=$npy;; c) n=$nc;; *) echo "readme_snippets: WANT: $kind?" >&2; exit 2;; esac
    if [ "$n" -lt 1 ]; then
        echo "readme_snippets: $readme has $npy python and $nc c blocks after <!-- ci: run -->; want one of each of: $want" >&2
        exit 1
    fi
done

fail=0
for f in "$work"/*.c "$work"/*.py; do
    [ -e "$f" ] || continue
    name=$(basename "$f")
    case $f in
    *.c)
        if ! $cc -std=c99 -Wall -Wextra -Wpedantic -Werror -Iinclude "$f" "$build/libfiberfluid.a" \
            $libs -o "$work/${name%.c}" 2>"$work/err"; then
            echo "readme_snippets: $readme's C snippet ($name) does not compile:" >&2
            cat "$work/err" >&2; fail=1; continue
        fi
        run="$work/${name%.c}";;
    *.py) run="$python $f";;
    esac
    if ! $run >"$work/out" 2>"$work/err" || [ -s "$work/err" ]; then
        echo "readme_snippets: $readme's snippet $name failed:" >&2
        cat "$work/out" "$work/err" >&2; fail=1; continue
    fi
    echo "readme_snippets: $name ran: $(tail -n 1 "$work/out")"
done
exit $fail
