//! Any pose, ray and 16x16 map with a closed border: no engine panics or
//! takes more steps than its cap, and `robust` hits what `exact` hits.
#![no_main]
use crazy_tools::fixed::Fx;
use crazy_tools::map::{Map, MapSize};
use crazy_tools::raycast::{Camera, Engine, Pose, cast};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if data.len() < 12 {
        return;
    }
    let n = 16usize;
    let mut cells = vec![0u8; n * n];
    for y in 0..n {
        for x in 0..n {
            let border = x == 0 || y == 0 || x == n - 1 || y == n - 1;
            let bit = data.get(12 + (y * n + x) / 8).map_or(0, |b| (b >> ((y * n + x) % 8)) & 1);
            cells[y * n + x] = if border || bit == 1 { 1 } else { 0 };
        }
    }
    let word = |i: usize| i16::from_le_bytes([data[i], data[i + 1]]) as i32;
    let (px, py) = (u16::from_le_bytes([data[0], data[1]]) as i32 % (n as i32 * 256), u16::from_le_bytes([data[2], data[3]]) as i32 % (n as i32 * 256));
    let (sx, sy) = ((px >> 8) as usize, (py >> 8) as usize);
    if cells[sy * n + sx] != 0 {
        return;
    }
    let map = Map { size: MapSize { w: n, h: n }, cells };
    let pose = Pose { x: Fx(px), y: Fx(py), theta: 0 };
    let ray = (Fx(word(4).clamp(-32767, 32767)), Fx(word(6).clamp(-32767, 32767)));
    let cam = Camera { max_steps: 1 + data[8] as u32 % 64, ..Camera::default() };
    let hit = |e| {
        let (steps, h) = cast(&map, pose, ray, &cam, e);
        assert!(steps <= cam.max_steps, "{e}: {steps} steps");
        h.map(|h| (h.map_x, h.map_y, h.side))
    };
    for e in [Engine::Fixed, Engine::Fixed16, Engine::Fixed16Dda] {
        let _ = hit(e);
    }
    assert_eq!(hit(Engine::Robust), hit(Engine::Exact), "{pose:?} {ray:?}");
});
