#!/bin/sh
# Render the README gallery: one 160x90 thumbnail per example scene and per
# standard scene, 4 samples per pixel. Run from anywhere: sh docs/gallery/render.sh
set -eu
cd "$(dirname "$0")/../.."
cargo build --release -p sdfray
for f in examples/*.rhai; do
    name=$(basename "$f" .rhai)
    # (a 2D scene is a distance picture: it has no samples per pixel)
    if target/release/sdfray check "$f" | grep -q ': ok: 2D'; then spp=""; else spp="--spp 4"; fi
    # shellcheck disable=SC2086
    target/release/sdfray render "$f" --size 160x90 $spp -o "docs/gallery/$name.png"
    echo "docs/gallery/$name.png"
done
for name in sphere showcase columns twist terrain fractal blobs-1000; do
    target/release/sdfray render --scene "$name" --size 160x90 --spp 4 -o "docs/gallery/scenes/$name.png"
    echo "docs/gallery/scenes/$name.png"
done
