//! The rays of a frame as CSV, one row per screen column: the
//! `--dump-rays` contract (docs/engine.md, "--dump-rays CSV").

use super::Ray;
use crate::map::Side;
use crate::raycast::{Camera, Pose};
use std::fmt::Write as _;

/// The header row.
pub const HEADER: &str = "column,px,py,dx,dy,g,hit,map_x,map_y,value,side,height,tex_x,texture";

/// The rays as CSV. px, py, dx, dy are the engine's exact 8.8 values as
/// decimals; `height` is before any cap (`inf` at distance 0); a column
/// that hit nothing has `hit` 0 and empty fields after it.
pub fn to_csv(rays: &[Ray], pose: Pose, cam: &Camera) -> String {
    let mut s = format!("{HEADER}\n");
    for r in rays {
        let _ = write!(
            s,
            "{},{},{},{},{},{},",
            r.cast.column, pose.x, pose.y, r.cast.dx, r.cast.dy, cam.g
        );
        match r.wall() {
            Some(w) => {
                let h = w.hit;
                let side = if h.side == Side::X { "x" } else { "y" };
                let height = if h.height.is_finite() {
                    format!("{}", h.height)
                } else {
                    "inf".into()
                };
                let _ = writeln!(
                    s,
                    "1,{},{},{},{side},{height},{},{}",
                    h.map_x, h.map_y, h.value, h.tex_x, w.texture
                );
            }
            None => {
                let _ = writeln!(s, "0,,,,,,,");
            }
        }
    }
    s
}
