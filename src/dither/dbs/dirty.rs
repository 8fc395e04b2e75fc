//! The dirty-block skip: through a term whose view is the texture, a move
//! at (x, y) changes `c` only within the term's band around it, so only the
//! pixels of the 8x8 blocks that band (plus one, for swaps) reaches need a
//! new look. A pixel is skipped only if nothing near it moved since it was
//! last looked at and found no improving move, so with the static term
//! alone skipping changes nothing (a test runs the search both ways).
//!
//! A far view of a short wall reaches further: one of its rows is ten
//! texture rows at 16 rows high, so a move there changes what distant
//! pixels would gain. Those views weigh little each, and the skip leaves
//! their reach out: on the 40 demo pictures at `--shimmer-weight 1` (with
//! the wall terms of 2026-12-17: far views 3, jump 2.5 against the
//! source's jump, structure 2) two textures of 40 come out different and
//! every mean the wall trial measures is the same to its four digits (FLIP 28 0.3280, blurred
//! CIEDE2000 7.775, far walls 8.364, shimmer 0.510), for a fifth less time
//! (`cargo bench -- dbs-80x160`, measured with the bands cut at 1%:
//! letterK 73 → 55 ms, wood 97 → 81 ms).

use crate::c64::{TEXTURE_H, TEXTURE_W};

/// Block side, in texture pixels.
const BLOCK: usize = 8;
/// Blocks across.
const BW: usize = TEXTURE_W / BLOCK;
/// Blocks down.
const BH: usize = TEXTURE_H / BLOCK;

/// Which blocks this pass and the next must look at.
pub(super) struct Dirty {
    /// This pass's blocks.
    now: Vec<bool>,
    /// The next pass's: what moves mark from here on.
    next: Vec<bool>,
    /// How far a move reaches, across and down (the band plus one).
    reach: (usize, usize),
}

impl Dirty {
    /// Every block dirty for the first pass.
    pub(super) fn new(reach: (usize, usize)) -> Dirty {
        Dirty {
            now: vec![true; BW * BH],
            next: vec![false; BW * BH],
            reach,
        }
    }

    /// Pixel (x, y) must be looked at in this pass.
    #[inline]
    pub(super) fn needs_look(&self, x: usize, y: usize) -> bool {
        self.now[(y / BLOCK) * BW + x / BLOCK]
    }

    /// Texture pixel `p` changed: the blocks around it are dirty, in this
    /// pass (those still to come) and the next.
    #[inline]
    pub(super) fn mark(&mut self, p: usize) {
        let (x, y) = (p % TEXTURE_W, p / TEXTURE_W);
        let (rx, ry) = self.reach;
        let (bx0, bx1) = (x.saturating_sub(rx) / BLOCK, (x + rx).min(TEXTURE_W - 1) / BLOCK);
        let (by0, by1) = (y.saturating_sub(ry) / BLOCK, (y + ry).min(TEXTURE_H - 1) / BLOCK);
        for by in by0..=by1 {
            for bx in bx0..=bx1 {
                self.now[by * BW + bx] = true;
                self.next[by * BW + bx] = true;
            }
        }
    }

    /// The pass is over: the next pass looks at what was marked.
    #[inline]
    pub(super) fn end_pass(&mut self) {
        std::mem::swap(&mut self.now, &mut self.next);
        self.next.fill(false);
    }
}
