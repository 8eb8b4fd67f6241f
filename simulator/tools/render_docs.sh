#!/bin/sh
# Regenerates docs/simulator_<preset>.png: one 64 x 2048 scan per preset along a real KITTI
# trajectory, coloured by its ground-truth labels.
#   simulator/tools/render_docs.sh [BUILD_DIR] [DATA_DIR]
set -e
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
data=${2:-$root/../shared/data}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
render() {  # preset sequence frame
    "$build/simulator/sage_icp_sim" --preset "$1" --out "$tmp/$1" --seed 1 \
        --trajectory "$data/kitti/poses/$2.txt" --first "$3" --frames 1 > /dev/null
    "${PYTHON:-/usr/bin/python3}" "$root/simulator/tools/render_scan.py" "$tmp/$1" 0 "$root/docs/simulator_$1.png" \
        --title "$1 preset, kitti $2 trajectory frame $3, 64 x 2048, seed 1"
}
mkdir -p "$root/docs"
render urban 00 60
render highway 01 160
render country 10 300
