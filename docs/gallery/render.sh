#!/bin/sh
# Render the README gallery: one 160x90 thumbnail per example scene, 4 samples
# per pixel. Run from anywhere: sh docs/gallery/render.sh
set -eu
cd "$(dirname "$0")/../.."
cargo build --release -p sdfray
for f in examples/*.rhai; do
    name=$(basename "$f" .rhai)
    target/release/sdfray render "$f" --size 160x90 --spp 4 -o "docs/gallery/$name.png"
    echo "docs/gallery/$name.png"
done
