//! The targets `dbs` is held to (the team's issue 34, "Textures viewers
//! pick"): each a bound against another row's figure on the same
//! pictures (Floyd–Steinberg's, the best one-pass method's, Atkinson's) or
//! a number, and how a report's rows stand against them. The report
//! prints them as a table and draws some on its fronts as guide lines.

use super::DitherRow;

/// What a target bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// FLIP at 28 pixels per degree.
    Flip28,
    /// FLIP at 56 pixels per degree.
    Flip56,
    /// The still picture's blurred CIEDE2000.
    De2000,
    /// The far-wall error.
    FarWall,
    /// The shimmer beyond the source's.
    Shimmer,
    /// FLIP of walls at 40–150 rows.
    WallFlip,
    /// Hiss: lightness spread where the source is flat.
    Flat,
    /// Streaks: row over column error steps.
    Streaks,
    /// Structure: SSIM of the seen luma.
    Structure,
    /// Casts: a grey ramp's blurred chroma.
    Greys,
}

impl Measure {
    /// The row's figure (`None`: FLIP not built in, or not measured).
    pub fn of(self, r: &DitherRow) -> Option<f64> {
        let q = &r.quality;
        match self {
            Measure::Flip28 => q.flip[0],
            Measure::Flip56 => q.flip[1],
            Measure::De2000 => Some(q.de2000_blur),
            Measure::FarWall => Some(q.far_wall),
            Measure::Shimmer => Some(q.shimmer),
            Measure::WallFlip => q.wall_flip,
            Measure::Flat => Some(q.flat_spread),
            Measure::Streaks => Some(q.streaks),
            Measure::Structure => Some(q.structure),
            Measure::Greys => q.grey_chroma,
        }
    }

    /// The measure's name in the report's tables.
    pub fn name(self) -> &'static str {
        match self {
            Measure::Flip28 => "FLIP 28",
            Measure::Flip56 => "FLIP 56",
            Measure::De2000 => "ΔE00 blur",
            Measure::FarWall => "far wall",
            Measure::Shimmer => "shimmer",
            Measure::WallFlip => "FLIP of walls",
            Measure::Flat => "flat spread",
            Measure::Streaks => "streaks",
            Measure::Structure => "structure",
            Measure::Greys => "greys",
        }
    }
}

/// What a target holds a figure to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// At most this many times Floyd–Steinberg's figure.
    TimesFs(f64),
    /// At most the lowest figure of the one-pass methods (every kernel,
    /// `nearest` and the ordered dithers included).
    BestOnePass,
    /// At most this row's figure.
    Row(&'static str),
    /// At least Floyd–Steinberg's figure.
    AtLeastFs,
    /// Within this fraction of Floyd–Steinberg's figure, either side.
    NearFs(f64),
    /// At most this number.
    Below(f64),
}

impl Bound {
    /// The bound in words, for the report's table.
    pub fn words(self) -> String {
        match self {
            Bound::TimesFs(r) => format!("≤ {r}x floyd-steinberg"),
            Bound::BestOnePass => "≤ the best one-pass".into(),
            Bound::Row(r) => format!("≤ {r}"),
            Bound::AtLeastFs => "≥ floyd-steinberg".into(),
            Bound::NearFs(f) => format!("floyd-steinberg ± {}%", f * 100.0),
            Bound::Below(v) => format!("≤ {v}"),
        }
    }
}

/// One target: `measure` of the row named `row` within `bound`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// The report row held to it.
    pub row: &'static str,
    /// What is bounded.
    pub measure: Measure,
    /// The bound.
    pub bound: Bound,
}

/// The shimmer weight of the demo list's wall setting
/// (`maps/arena1.textures`; a test checks the list says so).
pub const WALL_WEIGHT: f64 = 1.0;

/// The report row of plain `dbs` and of the wall setting.
pub const PLAIN: &str = "dbs W=0";
/// See [`PLAIN`].
pub const WALL: &str = "dbs W=1";
/// The calm setting's row ([`super::dithering::CALM_OPTIONS`]), held to
/// plain `dbs`'s targets.
pub const CALM: &str = "dbs calm";

const fn t(row: &'static str, measure: Measure, bound: Bound) -> Target {
    Target { row, measure, bound }
}

/// Every target of issue 34: plain `dbs` FLIP 28, FLIP 56 and FLIP of
/// walls no worse than the best one-pass method, blurred ΔE00 ≤ 0.80x
/// Floyd–Steinberg's, flat spread ≤ Atkinson's, streaks within 10% of
/// Floyd–Steinberg's, structure at least Floyd–Steinberg's, greys ≤ 1.5;
/// the wall setting shimmer ≤ 0.75x, far walls ≤ 0.9x, FLIP of walls no
/// worse than the best one-pass method, greys ≤ 1.5; the calm setting
/// plain `dbs`'s.
pub const TARGETS: [Target; 20] = [
    t(PLAIN, Measure::Flip28, Bound::BestOnePass),
    t(PLAIN, Measure::Flip56, Bound::BestOnePass),
    t(PLAIN, Measure::WallFlip, Bound::BestOnePass),
    t(PLAIN, Measure::De2000, Bound::TimesFs(0.8)),
    t(PLAIN, Measure::Flat, Bound::Row("atkinson")),
    t(PLAIN, Measure::Streaks, Bound::NearFs(0.1)),
    t(PLAIN, Measure::Structure, Bound::AtLeastFs),
    t(PLAIN, Measure::Greys, Bound::Below(1.5)),
    t(WALL, Measure::Shimmer, Bound::TimesFs(0.75)),
    t(WALL, Measure::FarWall, Bound::TimesFs(0.9)),
    t(WALL, Measure::WallFlip, Bound::BestOnePass),
    t(WALL, Measure::Greys, Bound::Below(1.5)),
    t(CALM, Measure::Flip28, Bound::BestOnePass),
    t(CALM, Measure::Flip56, Bound::BestOnePass),
    t(CALM, Measure::WallFlip, Bound::BestOnePass),
    t(CALM, Measure::De2000, Bound::TimesFs(0.8)),
    t(CALM, Measure::Flat, Bound::Row("atkinson")),
    t(CALM, Measure::Streaks, Bound::NearFs(0.1)),
    t(CALM, Measure::Structure, Bound::AtLeastFs),
    t(CALM, Measure::Greys, Bound::Below(1.5)),
];

/// A target as measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Standing {
    /// The target.
    pub target: Target,
    /// The row's figure.
    pub value: f64,
    /// What it is held to: the other row's name and figure (`None` for a
    /// number).
    pub against: Option<(String, f64)>,
    /// The limit in the measure's units: `(low, high)`.
    pub limits: (f64, f64),
}

impl Standing {
    /// Within the target.
    pub fn met(&self) -> bool {
        self.limits.0 <= self.value && self.value <= self.limits.1
    }
}

/// Floyd–Steinberg's row among `rows` (raster order, in process).
pub fn reference<'a>(rows: &[&'a DitherRow]) -> Option<&'a DitherRow> {
    rows.iter()
        .copied()
        .find(|d| d.name == "floyd-steinberg" && !d.serpentine && !d.outside)
}

/// A one-pass method's row: not the search, not an outside tool.
fn one_pass(d: &DitherRow) -> bool {
    !d.outside && !d.name.starts_with("dbs")
}

/// What `t` holds its row to among `rows`, and the limits in units.
/// What a row is held to (another row's name and figure) and the limits.
type Limits = (Option<(String, f64)>, (f64, f64));

fn limits(rows: &[&DitherRow], t: &Target) -> Option<Limits> {
    let m = t.measure;
    let fs = || Some(("floyd-steinberg".to_string(), m.of(reference(rows)?)?));
    Some(match t.bound {
        Bound::TimesFs(r) => {
            let a = fs()?;
            let v = a.1 * r;
            (Some(a), (f64::NEG_INFINITY, v))
        }
        Bound::AtLeastFs => {
            let a = fs()?;
            let v = a.1;
            (Some(a), (v, f64::INFINITY))
        }
        Bound::NearFs(f) => {
            let a = fs()?;
            let v = a.1;
            (Some(a), (v * (1.0 - f), v * (1.0 + f)))
        }
        Bound::BestOnePass => {
            let best = rows
                .iter()
                .filter(|d| one_pass(d))
                .filter_map(|d| Some((d, m.of(d)?)))
                .min_by(|a, b| a.1.total_cmp(&b.1))?;
            let name = match (best.0.serpentine, best.0.distance) {
                (false, crate::dither::Distance::Srgb) => best.0.name.clone(),
                (s, d) => format!(
                    "{} ({}{})",
                    best.0.name,
                    d.name(),
                    if s { ", serpentine" } else { "" }
                ),
            };
            (Some((name, best.1)), (f64::NEG_INFINITY, best.1))
        }
        Bound::Row(r) => {
            let row = rows.iter().find(|d| d.name == r && !d.serpentine && !d.outside)?;
            let v = m.of(row)?;
            (Some((r.to_string(), v)), (f64::NEG_INFINITY, v))
        }
        Bound::Below(v) => (None, (f64::NEG_INFINITY, v)),
    })
}

/// Every target whose row and figures `rows` hold, as measured.
pub fn standings(rows: &[&DitherRow]) -> Vec<Standing> {
    TARGETS
        .iter()
        .filter_map(|t| {
            let row = rows.iter().find(|d| d.name == t.row)?;
            let (against, limits) = limits(rows, t)?;
            Some(Standing {
                target: *t,
                value: t.measure.of(row)?,
                against,
                limits,
            })
        })
        .collect()
}

/// The target `measure` of `row` is held to, if there is one.
pub fn target(row: &str, measure: Measure) -> Option<&'static Target> {
    TARGETS.iter().find(|t| t.row == row && t.measure == measure)
}

/// Target `t`'s upper bound in its measure's units among `rows` (`None`
/// without the row it is held to, or for a lower bound).
pub fn bound(rows: &[&DitherRow], t: &Target) -> Option<f64> {
    let (_, (_, high)) = limits(rows, t)?;
    high.is_finite().then_some(high)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dither::Distance;
    use crate::report::Quality;

    fn row(name: &str, flip28: f64, de: f64, flat: f64) -> DitherRow {
        DitherRow {
            name: name.into(),
            distance: Distance::Srgb,
            serpentine: false,
            time_us: 1.0,
            quality: Quality {
                psnr: 0.0,
                psnr_blur: 0.0,
                de2000_blur: de,
                de_blur: 0.0,
                far_wall: 1.0,
                shimmer: 1.0,
                flip: [Some(flip28), None],
                wall_flip: None,
                flat_spread: flat,
                streaks: 1.0,
                structure: 0.5,
                grey_chroma: Some(1.0),
            },
            outside: false,
        }
    }

    #[test]
    fn standings_hold_rows_to_others_and_to_numbers() {
        let fs = row("floyd-steinberg", 0.40, 10.0, 20.0);
        let (at, near) = (row("atkinson", 0.39, 11.0, 10.0), row("nearest", 0.37, 14.0, 1.0));
        let plain = row(PLAIN, 0.36, 8.0, 10.0);
        let rows = [&fs, &at, &near, &plain];
        let s = standings(&rows);
        let of = |m| s.iter().find(|st| st.target.measure == m).unwrap();
        // FLIP 56 and the walls' FLIP are not in the rows: no standing.
        assert!(
            s.iter()
                .all(|st| !matches!(st.target.measure, Measure::Flip56 | Measure::WallFlip))
        );
        // FLIP 28 against the best one-pass method, nearest's 0.37.
        assert_eq!(of(Measure::Flip28).against, Some(("nearest".into(), 0.37)));
        assert!(of(Measure::Flip28).met());
        // ΔE00 ≤ 0.8 x 10; flat ≤ atkinson's 10 (equal is within).
        assert_eq!(of(Measure::De2000).limits.1, 8.0);
        assert!(of(Measure::De2000).met() && of(Measure::Flat).met());
        // Streaks within 10% of 1, structure ≥ 0.5, greys ≤ 1.5.
        assert_eq!(of(Measure::Streaks).limits, (0.9, 1.1));
        assert!(of(Measure::Streaks).met() && of(Measure::Structure).met() && of(Measure::Greys).met());
        assert_eq!(of(Measure::Greys).against, None);
        let worse = row(PLAIN, 0.38, 8.5, 10.5);
        let w = standings(&[&fs, &at, &near, &worse]);
        let failed: Vec<_> = w
            .iter()
            .filter(|st| !st.met())
            .map(|st| st.target.measure)
            .collect();
        assert_eq!(failed, [Measure::Flip28, Measure::De2000, Measure::Flat]);
        let bound_of = |row, m| bound(&rows, target(row, m)?);
        assert_eq!(bound_of(PLAIN, Measure::De2000), Some(8.0));
        assert_eq!(bound_of(WALL, Measure::FarWall), Some(0.9));
        assert_eq!(bound_of(PLAIN, Measure::Structure), None, "a lower bound");
        assert_eq!(bound_of(PLAIN, Measure::Shimmer), None);
        assert_eq!(WALL, format!("dbs W={WALL_WEIGHT}"));
    }
}
