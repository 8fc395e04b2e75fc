//! The `robust` engine: the seed's ray with its near-axis weakness repaired.

use super::*;

/// `robust`: the seed's ray with its one weakness repaired. The stepper
/// compares `t_x = nx/|dx|` with `t_y = ny/|dy|` by cross-multiplying,
/// `D = nx·|dy| - ny·|dx|` (an x step adds `256·|dy|`, a y step subtracts
/// `256·|dx|`: adds only, no reciprocal), so a component of 0 never
/// crosses its axis and a near-axis component is never taken for a large
/// one (the seed's 1/d saturates at `$ffff` for |d| <= 1.0); ties step y,
/// as the seed's `deltaXY >= 0`. Heights are the seed's projection rounded
/// to the nearest row; the texture column comes from D as in
/// `fixed16-dda` (the distance to the next edge of the other axis is
/// `|D|/|d|`), with 16 fractional bits. Cost on the real machine: D is 32
/// bits (two 16-bit adds a step instead of one and a carry), two 9x15-bit
/// multiplies to start it, one `|D|/|d|` at the hit (a divide, or a
/// reciprocal table: 256 entries of 4 bytes with the seed's shift trick),
/// and no 1/dx, 1/dy per ray.
pub(super) struct Robust {
    d_xy: i64,
    adx: i64,
    ady: i64,
    lx: i64,
    ly: i64,
    negx: bool,
    negy: bool,
    g: u32,
}

impl Stepper for Robust {
    type Before = i64;
    #[inline(always)]
    fn before(&self) -> i64 {
        self.d_xy
    }
    #[inline(always)]
    fn step(&mut self) -> Side {
        // A zero component never crosses its axis: with |dx| = 0, D >= 0
        // always; with |dy| = 0, D = -ny·|dx| < 0 always (ny >= 1 there,
        // since it is looking forward).
        if self.d_xy < 0 {
            self.d_xy += 256 * self.ady;
            Side::X
        } else {
            self.d_xy -= 256 * self.adx;
            Side::Y
        }
    }
    #[inline(always)]
    fn hit(&self, side: Side, before: i64, n: u32) -> Seen {
        let (l, d, neg_other) = match side {
            Side::X => (self.lx as u32, self.adx, self.negy),
            Side::Y => (self.ly as u32, self.ady, self.negx),
        };
        let h = project_rounded(d as u32, self.g, n * 256 + l);
        // Distance from the hit to the next edge of the other axis in the
        // direction of travel, 1/65536 square: |D|/|d|.
        let short = ((before.unsigned_abs() as u128 * recip_wide(d as u64) as u128) >> 24) as i64;
        let f = if neg_other { short } else { 65536 - short };
        let frac = (f & 0xffff) as u64;
        let column = |f: u64| ((f * TEX_W as u64) >> 16) as u32;
        let tex = if flipped(side, self.negx, self.negy) {
            column(65536 - frac)
        } else {
            column(frac)
        };
        Seen {
            height: h as f64,
            drawn: h.min(MAX_HEIGHT),
            tex,
        }
    }
}

pub(super) fn cast_robust(map: &Map, pose: Pose, ray: (Fx, Fx), cam: &Camera) -> (u32, Option<Hit>) {
    let (dx, dy) = (ray.0.raw() as i64, ray.1.raw() as i64);
    let (negx, negy) = (dx < 0, dy < 0);
    let (adx, ady) = (dx.abs(), dy.abs());
    let lx = edge_distance(pose.x.frac(), negx) as i64;
    let ly = edge_distance(pose.y.frac(), negy) as i64;
    let mut s = Robust {
        d_xy: lx * ady - ly * adx,
        adx,
        ady,
        lx,
        ly,
        negx,
        negy,
        g: cam.g,
    };
    trace(map, pose, (negx, negy), cam.max_steps, &mut s)
}
