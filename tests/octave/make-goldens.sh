#!/usr/bin/env bash
# Regenerates tests/golden/dither/seed-*.bitmap with GNU Octave running the
# reconstructed dither_test.m (Debian: apt-get install octave-cli). CI does not
# need Octave: the goldens are committed, and `cargo test` checks that
# `crazy-tools dither --compat seed` gives the same bytes.
set -euo pipefail
cd "$(dirname "$0")"
out=../golden/dither
mkdir -p "$out"
algos=(floyd-steinberg sierra-lite stucki nearest)
for f in smiley gradient redbrick noise; do
  for d in 1 2 3 4; do
    octave-cli --quiet --eval "dither_test_fn('../fixtures/$f-80x160.png', $d, '$out/seed-$f-${algos[$((d-1))]}.bitmap')" 2>/dev/null
  done
done
ls -l "$out"/seed-*.bitmap
