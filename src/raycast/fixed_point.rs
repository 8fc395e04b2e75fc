//! The seed's fixed-point engines: `fixed` (8.8, as §4 computes) and its
//! 16-bit variants `fixed16` and `fixed16-dda`.

use super::*;

/// The seed's fixed-point ray (see the module docs for each step), with
/// `engine`'s reciprocal table. `fixed16-dda` takes the texture column from
/// the stepper's state instead of from the height: at an x-side hit,
/// deltaXY before the last step is `t_x - t_y`, so the hit lies
/// `-deltaXY·|dy|` short of the next y edge — no division by the integer
/// height, whose truncation is what costs the seed's method its texture
/// accuracy. (When |d_other| <= 1.0 its reciprocal saturates and the seed's
/// method is used; the offset is tiny there anyway.)
pub(super) struct Fixed {
    delta: i32,
    invdx: i32,
    invdy: i32,
    lx: u32,
    ly: u32,
    adx: u32,
    ady: u32,
    negx: bool,
    negy: bool,
    pose: Pose,
    g: u32,
    dda_texture: bool,
}

impl Stepper for Fixed {
    type Before = i32;
    #[inline(always)]
    fn before(&self) -> i32 {
        self.delta
    }
    #[inline(always)]
    fn step(&mut self) -> Side {
        if self.delta < 0 {
            self.delta += self.invdx;
            Side::X
        } else {
            self.delta -= self.invdy;
            Side::Y
        }
    }
    #[inline(always)]
    fn hit(&self, side: Side, before: i32, n: u32) -> Seen {
        // N + lx in 8.8.
        let (l, d, d_other) = match side {
            Side::X => (self.lx, self.adx, self.ady),
            Side::Y => (self.ly, self.ady, self.adx),
        };
        let dist = n * 256 + l;
        let h = project(d, self.g, dist);
        let hc = h.min(MAX_HEIGHT);
        let (p_other, neg_other) = match side {
            Side::X => (self.pose.y.raw(), self.negy),
            Side::Y => (self.pose.x.raw(), self.negx),
        };
        let frac = if self.dda_texture && d_other > 256 {
            // Distance (1/256 square) from the hit to the next edge of the
            // other axis, in the direction of travel: |t_x - t_y|·|d_other|.
            let short = ((before.unsigned_abs() as u64 * d_other as u64) >> 16) as i32;
            let f = if neg_other { short } else { 256 - short };
            (f & 0xff) as u32
        } else {
            // Hit coordinate along the wall: p_other ± g·d_other/h.
            let offset = project(d_other, self.g, hc) as i32;
            let coord = if neg_other {
                p_other - offset
            } else {
                p_other + offset
            };
            (coord & 0xff) as u32
        };
        let tex = if flipped(side, self.negx, self.negy) {
            tex_column(256 - frac, TEX_W)
        } else {
            tex_column(frac, TEX_W)
        };
        Seen {
            height: h as f64,
            drawn: hc,
            tex,
        }
    }
}

pub(super) fn cast_fixed(
    map: &Map,
    pose: Pose,
    ray: (Fx, Fx),
    cam: &Camera,
    engine: Engine,
) -> (u32, Option<Hit>) {
    let (dx, dy) = (ray.0.raw(), ray.1.raw());
    let (negx, negy) = (dx < 0, dy < 0);
    let (adx, ady) = (dx.unsigned_abs(), dy.unsigned_abs());
    let lx = edge_distance(pose.x.frac(), negx);
    let ly = edge_distance(pose.y.frac(), negy);
    let r = engine.recip();
    let (invdx, invdy) = (r(adx) as i32, r(ady) as i32);
    let mut s = Fixed {
        // lx (9 bits) times 1/dx (16 fractional bits), back to 16 fractional bits.
        delta: ((lx * invdx as u32) >> 8) as i32 - ((ly * invdy as u32) >> 8) as i32,
        invdx,
        invdy,
        lx,
        ly,
        adx,
        ady,
        negx,
        negy,
        pose,
        g: cam.g,
        dda_texture: engine == Engine::Fixed16Dda,
    };
    trace(map, pose, (negx, negy), cam.max_steps, &mut s)
}
