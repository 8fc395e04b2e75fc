//! The hard cases of grid raycasting, as a table: named poses (a position
//! with a theta, or a raw ray fan), what each probes, and the share of
//! columns in which each engine may hit a different square than `exact`.
//! `PRINT_HARD=1 cargo test hard_cases -- --nocapture` prints the measured
//! table docs/engine.md shows.
//!
//! Ties: a ray through an exact grid corner crosses both lines at once;
//! every engine here (and `exact`) steps y first on a tie (§4.3's
//! `deltaXY >= 0` branch), so a corner hit is compared like any other — no
//! case needs "either answer".

use crate::util::demo_scene as demo;
use crazy_tools::fixed::Fx;
use crazy_tools::map::Map;
use crazy_tools::raycast::{Camera, Engine, Fan, Pose, cast, cast_frame};
use crazy_tools::scene::Scene;

fn at(x: f64, y: f64, theta: u8) -> Pose {
    Pose {
        x: Fx::from_f64(x),
        y: Fx::from_f64(y),
        theta,
    }
}

/// One probe: a pose, and a raw fan or `None` for the pose's theta.
type Probe = (Pose, Option<Fan>);

/// Each class: name, what it probes, its probes, and per engine (fixed,
/// fixed16, fixed16-dda, robust) the largest share of columns allowed to hit
/// a different square (or hit where exact misses) than `exact`.
struct Class {
    name: &'static str,
    probes: Vec<Probe>,
    bound: [f64; 4],
}

const ENGINES: [Engine; 4] = [Engine::Fixed, Engine::Fixed16, Engine::Fixed16Dda, Engine::Robust];

/// The four directions one LSB off each axis (east, north, west, south),
/// with the seed's camera step for them.
fn lsb_fans() -> Vec<Fan> {
    let m = 16384;
    [
        (m, 1),
        (m, -1),
        (1, m),
        (-1, m),
        (-m, 1),
        (-m, -1),
        (1, -m),
        (-1, -m),
    ]
    .into_iter()
    .map(|(dx, dy)| Fan {
        dir: (dx, dy),
        step: (dy >> 7, -(dx >> 7)),
    })
    .collect()
}

/// Squares (x, y) and (x+1, y+1) walls, the two others free: blocks that
/// touch only at a corner.
fn touching_corners(map: &Map) -> Vec<(usize, usize)> {
    let wall = |x: usize, y: usize| map.at(x, y) != 0;
    let mut v = Vec::new();
    for y in 1..map.size.h - 2 {
        for x in 1..map.size.w - 2 {
            if wall(x, y) && wall(x + 1, y + 1) && !wall(x + 1, y) && !wall(x, y + 1) {
                v.push((x, y));
            }
        }
    }
    v
}

/// For each corner of the map, the free square nearest to it inside the
/// border, and the point 0.01 from that square's corner nearest the map's.
fn border_points(map: &Map) -> Vec<(f64, f64)> {
    let (w, h) = (map.size.w as i64, map.size.h as i64);
    let mut v = Vec::new();
    for (cx, cy) in [(1, 1), (w - 2, 1), (1, h - 2), (w - 2, h - 2)] {
        let found = (0..8i64).find_map(|r| {
            (-r..=r)
                .flat_map(move |a| (-r..=r).map(move |b| (cx + a, cy + b)))
                .find(|&(x, y)| {
                    x >= 1 && y >= 1 && x <= w - 2 && y <= h - 2 && map.at(x as usize, y as usize) == 0
                })
        });
        if let Some((x, y)) = found {
            let fx = if cx == 1 { x as f64 + 0.01 } else { x as f64 + 0.99 };
            let fy = if cy == 1 { y as f64 + 0.01 } else { y as f64 + 0.99 };
            v.push((fx, fy));
        }
    }
    assert_eq!(v.len(), 4);
    v
}

fn classes(s: &Scene) -> Vec<Class> {
    let thetas =
        |p: (f64, f64), ts: &[u8]| -> Vec<Probe> { ts.iter().map(|&t| (at(p.0, p.1, t), None)).collect() };
    let mut corners = Vec::new();
    for p in [(3.0, 3.0), (9.0, 9.0), (20.0, 16.0), (5.0, 30.0)] {
        corners.extend(thetas(p, &[8, 24, 40, 56]));
    }
    let mut lines = Vec::new();
    lines.extend(thetas((2.0, 5.5), &[16, 48]));
    lines.extend(thetas((5.5, 4.0), &[0, 32]));
    lines.extend(thetas((10.0, 16.5), &[0, 32]));
    let mut lsb = Vec::new();
    for p in [(2.0, 3.94921875), (11.5, 43.5), (40.5, 16.5), (3.5, 16.5)] {
        for f in lsb_fans() {
            lsb.push((at(p.0, p.1, 0), Some(f)));
        }
    }
    let mut diagonal = Vec::new();
    for (x, y) in touching_corners(&s.map) {
        // From the free square above-left, straight at the shared corner
        // (every column the same ray): it must hit one of the two blocks.
        for d in [256, 16384] {
            diagonal.push((
                at(x as f64 + 0.5, y as f64 + 1.5, 0),
                Some(Fan {
                    dir: (d, -d),
                    step: (0, 0),
                }),
            ));
        }
    }
    assert!(
        !diagonal.is_empty(),
        "the demo map has blocks touching at a corner"
    );
    let all_thetas: Vec<u8> = (0..64).collect();
    let mut pillar = Vec::new();
    // The corners of the start room's pillar at (4, 8)... found from the map:
    // every free corner point of a lone wall square, looking away from it.
    for y in 2..s.map.size.h - 2 {
        for x in 2..s.map.size.w - 2 {
            let lone = s.map.at(x, y) != 0
                && [(x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)]
                    .iter()
                    .all(|&(a, b)| s.map.at(a, b) == 0);
            if lone && pillar.len() < 32 {
                // The top-right corner (x+1, y+1), looking north-east.
                pillar.push((at(x as f64 + 1.0, y as f64 + 1.0, 8), None));
                pillar.push((at(x as f64 + 1.0, y as f64 + 1.0, 0), None));
            }
        }
    }
    vec![
        Class {
            name: "exact grid corners, four diagonals",
            probes: corners,
            bound: [0.01, 0.01, 0.01, 0.0],
        },
        Class {
            name: "on a grid line, looking along it",
            probes: lines,
            bound: [0.02, 0.02, 0.02, 0.0],
        },
        Class {
            name: "on a pillar's corner, looking away",
            probes: pillar,
            bound: [0.02, 0.01, 0.01, 0.0],
        },
        Class {
            name: "walls nearer than a quarter square",
            probes: [(1.05, 5.5), (1.01, 1.01), (1.1, 24.5), (3.5, 16.1)]
                .iter()
                .flat_map(|&p| thetas(p, &all_thetas))
                .collect(),
            bound: [0.02, 0.02, 0.02, 0.0],
        },
        Class {
            name: "a hall longer than the step cap",
            probes: thetas((2.5, 16.5), &[0, 1, 63, 2, 62]),
            bound: [0.02, 0.01, 0.01, 0.0],
        },
        Class {
            name: "the map border",
            probes: border_points(&s.map)
                .into_iter()
                .flat_map(|p| thetas(p, &all_thetas))
                .collect(),
            bound: [0.02, 0.02, 0.02, 0.0],
        },
        Class {
            name: "blocks touching only at a corner",
            probes: diagonal,
            bound: [0.0, 0.0, 0.0, 0.0],
        },
        Class {
            name: "rays one LSB off each axis, four directions",
            probes: lsb,
            bound: [0.05, 0.05, 0.05, 0.0],
        },
        Class {
            name: "every theta 0..63 at the seed's start",
            probes: thetas((2.0, 3.94921875), &all_thetas),
            bound: [0.01, 0.01, 0.01, 0.0],
        },
    ]
}

/// Share of columns where `engine` and `exact` disagree on what is hit.
fn disagreement(s: &Scene, probes: &[Probe], engine: Engine, touching: bool) -> (f64, usize) {
    let (mut bad, mut n) = (0usize, 0usize);
    for &(pose, fan) in probes {
        s.check_pose(pose).unwrap_or_else(|e| panic!("{pose:?}: {e}"));
        let cam = Camera {
            max_steps: 16,
            fan,
            ..Camera::default()
        };
        let a = cast_frame(&s.map, pose, &cam, engine);
        let b = cast_frame(&s.map, pose, &cam, Engine::Exact);
        for (ca, cb) in a.iter().zip(&b) {
            n += 1;
            let key = |h: Option<crazy_tools::raycast::Hit>| h.map(|h| (h.map_x, h.map_y, h.side));
            if key(ca.hit) != key(cb.hit) {
                bad += 1;
            }
            if touching {
                // Never between the two blocks: something is hit next to
                // the corner (one of the two blocks).
                let h = ca.hit.expect("a ray at a touching corner hits");
                let (x, y) = (pose.x.int(), pose.y.int());
                assert!(
                    [(x, y - 1), (x + 1, y)].contains(&(h.map_x, h.map_y)),
                    "{engine}: {pose:?} passed between the blocks to ({}, {})",
                    h.map_x,
                    h.map_y
                );
            }
        }
    }
    (bad as f64 / n.max(1) as f64, n)
}

#[test]
fn every_engine_meets_its_bound_on_every_hard_case() {
    let s = demo();
    let print = std::env::var_os("PRINT_HARD").is_some();
    if print {
        println!(
            "| case | columns | fixed | fixed16 | fixed16-dda | robust |\n| --- | ---: | ---: | ---: | ---: | ---: |"
        );
    }
    for c in classes(&s) {
        let touching = c.name.starts_with("blocks touching");
        let mut cells = Vec::new();
        let mut columns = 0;
        for (engine, bound) in ENGINES.into_iter().zip(c.bound) {
            let (share, n) = disagreement(&s, &c.probes, engine, touching);
            columns = n;
            cells.push(format!("{:.2}%", 100.0 * share));
            assert!(
                share <= bound,
                "{}: {engine} disagrees with exact in {:.3}% of {n} columns (bound {:.2}%)",
                c.name,
                100.0 * share,
                100.0 * bound
            );
        }
        if print {
            println!("| {} | {columns} | {} |", c.name, cells.join(" | "));
        }
    }
}

/// Axis-aligned looks (theta 0, 16, 32, 48) from 2000 random positions:
/// `robust` hits what `exact` hits in every column, the near-axis columns
/// included.
#[test]
fn robust_hits_the_exact_square_in_every_column_of_axis_aligned_poses() {
    let s = demo();
    let cam = Camera::default();
    for theta in [0u8, 16, 32, 48] {
        for p in crazy_tools::poses::random_poses(&s.map, 2000, 7) {
            let p = Pose { theta, ..p };
            for c in 0..160 {
                let ray = cam.ray(theta, c);
                let (_, a) = cast(&s.map, p, ray, &cam, Engine::Robust);
                let (_, b) = cast(&s.map, p, ray, &cam, Engine::Exact);
                let key = |h: Option<crazy_tools::raycast::Hit>| h.map(|h| (h.map_x, h.map_y, h.side));
                assert_eq!(key(a), key(b), "theta {theta} {p:?} column {c}");
            }
        }
    }
}
