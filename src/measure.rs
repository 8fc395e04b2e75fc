//! Measuring one engine against another (normally the fixed engine against
//! the exact one) over a set of poses: the numbers the preview's stability
//! tests bound and the report prints.

use crate::map::Map;
use crate::raycast::{Camera, Engine, Pose, cast_frame};

/// Where a worst case happened, so it can be looked at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Worst {
    /// The error.
    pub value: f64,
    /// The pose.
    pub pose: Pose,
    /// The screen column.
    pub column: usize,
}

/// Error statistics of `engine` against `reference`.
#[derive(Debug, Clone, Default)]
pub struct EngineError {
    /// Columns compared.
    pub columns: usize,
    /// Columns where one engine hit something and the other did not.
    pub hit_mismatch: usize,
    /// Columns where both hit, but different squares or sides.
    pub different_square: usize,
    /// Relative height errors `|h - h_ref| / h_ref` where both hit the same
    /// square and side and the reference height is finite, sorted.
    pub height_rel: Vec<f64>,
    /// Texture-column errors `|tex - tex_ref|` on the same cases, sorted.
    pub tex: Vec<u32>,
    /// Largest steps taken by `engine` in any column.
    pub max_steps: u32,
    /// The worst relative height error.
    pub worst_height: Option<Worst>,
    /// The worst texture-column error.
    pub worst_tex: Option<Worst>,
    /// The first column that hit a different square (or hit/miss).
    pub first_mismatch: Option<Worst>,
    /// Columns whose ray has a component with |d| <= 1.0 (256 raw): where
    /// the seed's 1/d saturates.
    pub near_axis: usize,
    /// Of those, the ones that hit a different square (or hit/miss).
    pub near_axis_mismatch: usize,
}

impl EngineError {
    /// Share of columns that hit a different square (or hit where the other
    /// missed).
    pub fn mismatch_share(&self) -> f64 {
        (self.hit_mismatch + self.different_square) as f64 / self.columns.max(1) as f64
    }

    /// [`EngineError::mismatch_share`] of the near-axis columns alone.
    pub fn near_axis_share(&self) -> f64 {
        self.near_axis_mismatch as f64 / self.near_axis.max(1) as f64
    }

    /// Mean of the relative height error.
    pub fn height_mean(&self) -> f64 {
        mean(self.height_rel.iter().copied())
    }

    /// The q-quantile (0..=1) of the relative height error.
    pub fn height_quantile(&self, q: f64) -> f64 {
        quantile(&self.height_rel, q)
    }

    /// Mean texture-column error.
    pub fn tex_mean(&self) -> f64 {
        mean(self.tex.iter().map(|&t| t as f64))
    }

    /// The q-quantile of the texture-column error.
    pub fn tex_quantile(&self, q: f64) -> f64 {
        let v: Vec<f64> = self.tex.iter().map(|&t| t as f64).collect();
        quantile(&v, q)
    }

    /// Share of compared columns whose texture column is off by more than one.
    pub fn tex_over_one(&self) -> f64 {
        self.tex.iter().filter(|&&t| t > 1).count() as f64 / self.tex.len().max(1) as f64
    }
}

fn mean(it: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = it.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { 0.0 } else { s / n as f64 }
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

/// Compares `engine` with `reference` on every column of every pose.
pub fn compare(map: &Map, poses: &[Pose], cam: &Camera, engine: Engine, reference: Engine) -> EngineError {
    let mut e = EngineError::default();
    for &pose in poses {
        let a = cast_frame(map, pose, cam, engine);
        let b = cast_frame(map, pose, cam, reference);
        for (ca, cb) in a.iter().zip(&b) {
            e.columns += 1;
            e.max_steps = e.max_steps.max(ca.steps);
            let near = ca.dx.raw().abs().min(ca.dy.raw().abs()) <= 256;
            e.near_axis += usize::from(near);
            let mismatch = match (ca.hit, cb.hit) {
                (None, None) => false,
                (Some(a), Some(b)) => (a.map_x, a.map_y, a.side) != (b.map_x, b.map_y, b.side),
                _ => true,
            };
            e.near_axis_mismatch += usize::from(near && mismatch);
            let here = |value| Worst {
                value,
                pose,
                column: ca.column,
            };
            match (ca.hit, cb.hit) {
                (None, None) => {}
                (Some(_), None) | (None, Some(_)) => {
                    e.hit_mismatch += 1;
                    e.first_mismatch.get_or_insert(here(1.0));
                }
                (Some(ha), Some(hb)) => {
                    if (ha.map_x, ha.map_y, ha.side) != (hb.map_x, hb.map_y, hb.side) {
                        e.different_square += 1;
                        e.first_mismatch.get_or_insert(here(1.0));
                        continue;
                    }
                    if hb.height.is_finite() && hb.height > 0.0 {
                        let rel = (ha.height - hb.height).abs() / hb.height;
                        e.height_rel.push(rel);
                        if e.worst_height.is_none_or(|w| rel > w.value) {
                            e.worst_height = Some(here(rel));
                        }
                    }
                    let t = (ha.tex_x as i32 - hb.tex_x as i32).unsigned_abs();
                    e.tex.push(t);
                    if e.worst_tex.is_none_or(|w| t as f64 > w.value) {
                        e.worst_tex = Some(here(t as f64));
                    }
                }
            }
        }
    }
    e.height_rel.sort_by(f64::total_cmp);
    e.tex.sort_unstable();
    e
}
