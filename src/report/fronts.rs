//! The fronts the targets are judged on (plotted by [`super::plot`]'s
//! scatter): the shimmer weight against FLIP and against the far-wall
//! error, the still search's eye against FLIP and the blurred error, each
//! beside the one-pass rivals, with the targets of [`super::targets`] as
//! green lines.

use super::DitherRow;
use super::plot::{Guide, SHIMMER_AXIS, scatter};
use super::targets::{Measure, PLAIN, WALL, bound, target};
use crate::error::Result;

/// A guide at `target`'s bound of `measure` for `row` (none where the rows
/// lack Floyd–Steinberg or the measure), upright or across.
fn guide(rows: &[&DitherRow], row: &str, measure: Measure, upright: bool) -> Option<Guide> {
    let t = target(row, measure)?;
    let v = bound(rows, t)?;
    Some(Guide {
        x: upright.then_some(v),
        y: (!upright).then_some(v),
        label: format!("target: {} {}", measure.name(), t.bound.words()),
    })
}

/// The one-pass methods the fronts show beside the search.
const RIVALS: [&str; 4] = ["floyd-steinberg", "atkinson", "bayer4", "nearest"];

/// `rows`' rivals and those of its `dbs` rows `keep` keeps.
fn front_rows<'a>(rows: &[&'a DitherRow], keep: impl Fn(&str) -> bool) -> Vec<&'a DitherRow> {
    rows.iter()
        .copied()
        .filter(|r| !r.outside && (RIVALS.contains(&r.name.as_str()) || keep(&r.name)))
        .collect()
}

/// The search's shimmer weight as a front: FLIP at TV distance (blurred
/// CIEDE2000 without the judge) against shimmer, for every `dbs` weight
/// and the one-pass methods a wall setting competes with; green lines at
/// the wall setting's targets.
pub fn weight_front(rows: &[&DitherRow]) -> Result<Vec<u8>> {
    let picked = front_rows(rows, |n| n.starts_with("dbs W="));
    let judged = picked.iter().all(|r| r.quality.flip[0].is_some());
    let y = move |r: &DitherRow| {
        if judged {
            r.quality.flip[0].unwrap_or(f64::NAN)
        } else {
            r.quality.de2000_blur
        }
    };
    let measure = if judged { Measure::Flip28 } else { Measure::De2000 };
    let guides: Vec<Guide> = [
        guide(rows, WALL, Measure::Shimmer, true),
        guide(rows, WALL, measure, false),
    ]
    .into_iter()
    .flatten()
    .collect();
    scatter(
        if judged {
            "The shimmer weight: FLIP at 28 ppd against shimmer (red: Pareto-best)"
        } else {
            "The shimmer weight: blurred CIEDE2000 against shimmer (red: Pareto-best)"
        },
        SHIMMER_AXIS,
        if judged {
            "mean FLIP at 28 pixels per degree"
        } else {
            "mean CIEDE2000 after σ=1 blur"
        },
        &picked,
        &[],
        &guides,
        |r| r.quality.shimmer,
        y,
    )
}

/// The wall setting's other front: far-wall error against shimmer, for
/// every `dbs` weight and the one-pass rivals, green lines at the wall
/// setting's targets.
pub fn far_front(rows: &[&DitherRow]) -> Result<Vec<u8>> {
    let picked = front_rows(rows, |n| n.starts_with("dbs W="));
    let guides: Vec<Guide> = [
        guide(rows, WALL, Measure::Shimmer, true),
        guide(rows, WALL, Measure::FarWall, false),
    ]
    .into_iter()
    .flatten()
    .collect();
    scatter(
        "The shimmer weight: far-wall error against shimmer (red: Pareto-best)",
        SHIMMER_AXIS,
        "far walls: mean CIEDE2000, 40 to 112 rows",
        &picked,
        &[],
        &guides,
        |r| r.quality.shimmer,
        |r| r.quality.far_wall,
    )
}

/// The still search's eye as a front: FLIP at TV distance against blurred
/// CIEDE2000 for plain `dbs` at every eye the report tried (the opponent
/// eye at several distances, one blur of several σ) beside the one-pass
/// rivals; green lines at plain `dbs`'s targets. Without FLIP built in,
/// blurred OKLab ΔE stands for it.
pub fn eye_front(rows: &[&DitherRow]) -> Result<Vec<u8>> {
    let picked = front_rows(rows, |n| {
        n == PLAIN || n.starts_with("dbs view=") || n.starts_with("dbs blur=")
    });
    let judged = picked.iter().all(|r| r.quality.flip[0].is_some());
    let guides: Vec<Guide> = [
        guide(rows, PLAIN, Measure::De2000, true),
        judged
            .then(|| guide(rows, PLAIN, Measure::Flip28, false))
            .flatten(),
    ]
    .into_iter()
    .flatten()
    .collect();
    scatter(
        if judged {
            "The still search's eye: FLIP at 28 ppd against blurred CIEDE2000 (red: Pareto-best)"
        } else {
            "The still search's eye: blurred OKLab ΔE against blurred CIEDE2000 (red: Pareto-best)"
        },
        "mean CIEDE2000 after σ=1 blur",
        if judged {
            "mean FLIP at 28 pixels per degree"
        } else {
            "mean ΔE_OK x100 after σ=1 blur"
        },
        &picked,
        &[],
        &guides,
        |r| r.quality.de2000_blur,
        move |r| {
            if judged {
                r.quality.flip[0].unwrap_or(f64::NAN)
            } else {
                r.quality.de_blur
            }
        },
    )
}
