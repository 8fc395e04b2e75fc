//! Poses to measure the engines on: the hard cases, uniformly random poses
//! and a random walk, all from one small seeded generator, so `measure`,
//! `report` and the tests draw the same poses on every machine.

use crate::fixed::{Fx, cos, sin};
use crate::map::Map;
use crate::raycast::Pose;
use crate::rng::Rng;

/// `n` poses in free squares of `map`, from a fixed seed: uniformly random
/// positions (8.8) and thetas, rejecting those inside walls. (The map must
/// have a free square.)
pub fn random_poses(map: &Map, n: usize, seed: u64) -> Vec<Pose> {
    let mut rng = Rng::new(seed);
    let (w, h) = (map.size.w as u64, map.size.h as u64);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let x = rng.below(w * 256) as i32;
        let y = rng.below(h * 256) as i32;
        let theta = rng.below(64) as u8;
        if map.is_free(x, y) {
            out.push(Pose {
                x: Fx(x),
                y: Fx(y),
                theta,
            });
        }
    }
    out
}

/// The engines' hard cases on the demo map: axis-parallel looks, grid
/// lines and corners, near walls, the long hall, the border, every theta at
/// the seed's start. Poses that fall inside a wall of `map` are left out.
pub fn hard_poses(map: &Map) -> Vec<Pose> {
    let mut v = Vec::new();
    for t in 0..64u8 {
        v.push(Pose {
            theta: t,
            ..Pose::SEED_START
        });
        for (x, y) in [
            (3.0, 3.0),
            (2.0, 5.5),
            (1.05, 5.5),
            (2.5, 16.5),
            (1.01, 1.01),
            (9.0, 9.0),
            (20.0, 16.0),
        ] {
            v.push(Pose {
                x: Fx::from_f64(x),
                y: Fx::from_f64(y),
                theta: t,
            });
        }
    }
    v.retain(|q| map.is_free(q.x.raw(), q.y.raw()));
    v
}

/// A seeded random walk from the seed's start through free squares: each
/// step turns (a third of the time) or moves 1/16 to 5/16 of a square
/// forward, turning a quarter instead when that would enter a wall.
pub fn random_walk(map: &Map, n: usize, seed: u64) -> Vec<Pose> {
    let mut rng = Rng::new(seed);
    let mut pose = Pose::SEED_START;
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let r = rng.next_u48();
        if r.is_multiple_of(3) {
            let turn = (r >> 8) % 7;
            pose.theta = ((pose.theta as u64 + 61 + turn) % 64) as u8;
        } else {
            let step = 16 + ((r >> 8) % 64) as i32; // 1/16 to 5/16 square
            let (dx, dy) = (cos(pose.theta).raw(), sin(pose.theta).raw());
            let nx = pose.x.raw() + dx * step / 16384;
            let ny = pose.y.raw() + dy * step / 16384;
            if map.is_free(nx, ny) {
                pose.x = Fx(nx);
                pose.y = Fx(ny);
            } else {
                pose.theta = (pose.theta + 16) % 64;
            }
        }
        out.push(pose);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::MapSize;

    fn open_room() -> Map {
        let size = MapSize { w: 8, h: 8 };
        let cells = (0..64)
            .map(|i| u8::from(i % 8 == 0 || i % 8 == 7 || !(8..56).contains(&i)))
            .collect();
        Map { size, cells }
    }

    #[test]
    fn poses_are_free_and_the_same_every_time() {
        let m = open_room();
        for poses in [random_poses(&m, 500, 3), random_walk(&m, 500, 3), hard_poses(&m)] {
            assert!(poses.iter().all(|p| m.is_free(p.x.raw(), p.y.raw())));
        }
        assert_eq!(random_poses(&m, 50, 9), random_poses(&m, 50, 9));
        assert_ne!(random_poses(&m, 50, 9), random_poses(&m, 50, 10));
        assert_eq!(random_walk(&m, 50, 9), random_walk(&m, 50, 9));
    }
}
