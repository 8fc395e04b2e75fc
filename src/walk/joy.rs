//! `ReadJoy` (§5.3.3): one frame's joystick turns the player and takes a
//! trial step, kept only where the square ahead is free.

use crate::fixed::{Fx, cos, sin};
use crate::map::Map;
use crate::raycast::Pose;

/// `ReadJoy`'s step is `dir >> STEP_SHIFT` with `|dir|` = 64.0 (16384
/// raw): an eighth of a square (see the module docs for why).
pub const STEP_SHIFT: u32 = 9;

/// One frame's joystick, as `ReadJoy` reads it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Input {
    /// +1 forward, -1 backward, 0 neither.
    pub move_by: i8,
    /// +1 left (theta up: 0 east, 16 north), -1 right, 0 neither.
    pub turn: i8,
}

/// `ReadJoy`: from `pose`, a trial step along the look direction (forward
/// or back) taken only if it lands in an empty square of `map`, then the
/// turn (theta ± 1, modulo 64).
pub fn read_joy(map: &Map, pose: Pose, input: Input) -> Pose {
    let mut p = pose;
    if input.move_by != 0 {
        let s = i32::from(input.move_by);
        let nx = p.x.raw() + s * (cos(p.theta).raw() >> STEP_SHIFT);
        let ny = p.y.raw() + s * (sin(p.theta).raw() >> STEP_SHIFT);
        if map.is_free(nx, ny) {
            p.x = Fx(nx);
            p.y = Fx(ny);
        }
    }
    p.theta = (i32::from(p.theta) + i32::from(input.turn)).rem_euclid(64) as u8;
    p
}

/// The poses a joystick script plays: the start, then one more per input
/// but the last (see the module docs): as many poses as inputs.
pub fn poses_of_inputs(map: &Map, start: Pose, inputs: &[Input]) -> Vec<Pose> {
    let mut out = Vec::with_capacity(inputs.len());
    let mut p = start;
    for &i in inputs {
        out.push(p);
        p = read_joy(map, p, i);
    }
    out
}
