//! The `exact` engine: the reference ray in f64, the next edge by
//! division, the height unrounded.

use super::*;

/// The exact reference ray (see the module docs): the next edge by
/// comparing `t_x = nx/|dx|` and `t_y = ny/|dy|` cross-multiplied in
/// integers, heights in f64, the texture column exactly.
pub(super) struct Exact {
    /// Raw distances (1/256 square) from the position to the next x and y edges.
    nx: i64,
    ny: i64,
    dx: i64,
    dy: i64,
    negx: bool,
    negy: bool,
    pose: Pose,
    g: u32,
}

impl Stepper for Exact {
    type Before = (i64, i64);
    #[inline(always)]
    fn before(&self) -> (i64, i64) {
        (self.nx, self.ny)
    }
    #[inline(always)]
    fn step(&mut self) -> Side {
        let (adx, ady) = (self.dx.abs(), self.dy.abs());
        // t_x = nx/adx < t_y = ny/ady, without dividing (a zero component
        // never wins: its t is infinite).
        if adx != 0 && (ady == 0 || self.nx * ady < self.ny * adx) {
            self.nx += 256;
            Side::X
        } else {
            self.ny += 256;
            Side::Y
        }
    }
    #[inline(always)]
    fn hit(&self, side: Side, (nx, ny): (i64, i64), _: u32) -> Seen {
        // t = n / d (d the component along the side's axis).
        let (n, d, d_other, p_other) = match side {
            Side::X => (nx, self.dx.abs(), self.dy, self.pose.y.raw() as i64),
            Side::Y => (ny, self.dy.abs(), self.dx, self.pose.x.raw() as i64),
        };
        let height = if n == 0 {
            f64::INFINITY
        } else {
            self.g as f64 * d as f64 / n as f64
        };
        // Hit coordinate (raw) = p_other + n·d_other/d; its fraction exactly.
        let num = p_other * d + n * d_other;
        let den = d * 256;
        let rem = num.rem_euclid(den);
        let tex = if flipped(side, self.negx, self.negy) {
            (den - rem) * TEX_W as i64 / den
        } else {
            rem * TEX_W as i64 / den
        };
        let drawn = if height.is_finite() {
            (height.round() as u32).min(MAX_HEIGHT)
        } else {
            MAX_HEIGHT
        };
        Seen {
            height,
            drawn,
            tex: tex as u32,
        }
    }
}

pub(super) fn cast_exact(map: &Map, pose: Pose, ray: (Fx, Fx), cam: &Camera) -> (u32, Option<Hit>) {
    let (dx, dy) = (ray.0.raw() as i64, ray.1.raw() as i64);
    let (negx, negy) = (dx < 0, dy < 0);
    let mut s = Exact {
        nx: edge_distance(pose.x.frac(), negx) as i64,
        ny: edge_distance(pose.y.frac(), negy) as i64,
        dx,
        dy,
        negx,
        negy,
        pose,
        g: cam.g,
    };
    trace(map, pose, (negx, negy), cam.max_steps, &mut s)
}
