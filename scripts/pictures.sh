#!/bin/sh
# Regenerates the README's pictures (docs/pictures/*.png) from the examples, the command line
# and the Python examples: SVGs rendered to PNG with cairosvg (pip, in build/venv). Run from
# the checkout after `make test` (which makes build/venv). The SVGs themselves land in out/.
set -eu
cd "$(dirname "$0")/.."
meshes=${FBF_MESHES:-../shared/meshes}
py=build/venv/bin/python
make -s examples build/fiberfluid
build/examples/mammography out > /dev/null
build/examples/breast out > /dev/null
build/fiberfluid run --mesh "$meshes/liver2.obj" --young 30 --surface-tension 3 --gravity 0,0,-10 \
    --fix 'nearest:-0.39,-0.52,15.05:xy' --tool plane:z=min --tool plane:z=max+0.01 \
    --tool-move 0,0,-0.7 --steps 14 --every 7 --out out/cli/squeeze --quiet > /dev/null
$py -m pip install -q --disable-pip-version-check matplotlib cairosvg
$py python/examples/sweep.py out/python --workers 2 > /dev/null
png() { $py -c "import cairosvg, sys; cairosvg.svg2png(url=sys.argv[1], write_to=sys.argv[2], output_width=1000)" "$1" "$2"; }
png out/mammography.svg docs/pictures/mammography.png
png out/mammography_force_elastic.svg docs/pictures/mammography_force.png
png out/breast_residual.svg docs/pictures/breast_residual.png
png out/cli/squeeze/liver2.svg docs/pictures/liver2_squeeze.png
png out/cli/squeeze/liver2_force.svg docs/pictures/liver2_squeeze_force.png
cp out/python/sweep_force.png docs/pictures/sweep_force.png
echo "wrote docs/pictures/*.png"
