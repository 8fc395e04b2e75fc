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

# mapmaker.m on the demo map: its map and key must equal crazy-tools' goldens
# (the demo table defines only symbols the map uses, so the seed's "key entry
# only for used values" and crazy-tools' "key from the whole table" agree).
octave-cli --quiet --eval "mapmaker_fn('../../maps/arena1.txt', '../../maps/arena1.sym', '/tmp/crazy-oct.map', '/tmp/crazy-oct.key')" 2>/dev/null
cmp /tmp/crazy-oct.map ../golden/mapmake/arena1.map && cmp /tmp/crazy-oct.key ../golden/mapmake/arena1.key && echo "mapmaker.m agrees with tests/golden/mapmake/arena1.*"
