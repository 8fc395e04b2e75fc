//! The targets `dbs` is held to, as ratios to Floyd–Steinberg's figure on
//! the same pictures (the team's issue 20, "Textures as the player sees
//! them"), and how a report's rows stand against them. The report prints
//! them as a table and draws them on its fronts as guide lines.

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
}

impl Measure {
    /// The row's figure (`None`: FLIP not built in).
    pub fn of(self, r: &DitherRow) -> Option<f64> {
        let q = &r.quality;
        match self {
            Measure::Flip28 => q.flip[0],
            Measure::Flip56 => q.flip[1],
            Measure::De2000 => Some(q.de2000_blur),
            Measure::FarWall => Some(q.far_wall),
            Measure::Shimmer => Some(q.shimmer),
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
        }
    }
}

/// One target: `measure` of the row named `row` at most `ratio` times
/// Floyd–Steinberg's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// The report row held to it.
    pub row: &'static str,
    /// What is bounded.
    pub measure: Measure,
    /// The bound, a ratio to Floyd–Steinberg's figure.
    pub ratio: f64,
}

/// The shimmer weight of the demo list's wall setting
/// (`maps/arena1.textures`; a test checks the list says so).
pub const WALL_WEIGHT: f64 = 1.0;

/// The report row of plain `dbs` and of the wall setting.
pub const PLAIN: &str = "dbs W=0";
/// See [`PLAIN`].
pub const WALL: &str = "dbs W=1";

/// Every target: plain `dbs` FLIP 28 ≤ 0.95x, FLIP 56 ≤ 0.98x, blurred
/// ΔE00 ≤ 0.90x; the wall setting far walls ≤ 0.9x, shimmer ≤ 0.75x,
/// still ΔE00 ≤ 0.95x, FLIP 28 ≤ 1.0x.
pub const TARGETS: [Target; 7] = [
    Target {
        row: PLAIN,
        measure: Measure::Flip28,
        ratio: 0.95,
    },
    Target {
        row: PLAIN,
        measure: Measure::Flip56,
        ratio: 0.98,
    },
    Target {
        row: PLAIN,
        measure: Measure::De2000,
        ratio: 0.90,
    },
    Target {
        row: WALL,
        measure: Measure::FarWall,
        ratio: 0.9,
    },
    Target {
        row: WALL,
        measure: Measure::Shimmer,
        ratio: 0.75,
    },
    Target {
        row: WALL,
        measure: Measure::De2000,
        ratio: 0.95,
    },
    Target {
        row: WALL,
        measure: Measure::Flip28,
        ratio: 1.0,
    },
];

/// A target as measured: the row's figure, Floyd–Steinberg's, their ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Standing {
    /// The target.
    pub target: Target,
    /// The row's figure.
    pub value: f64,
    /// Floyd–Steinberg's figure.
    pub reference: f64,
}

impl Standing {
    /// The row's figure over Floyd–Steinberg's.
    pub fn ratio(&self) -> f64 {
        self.value / self.reference
    }

    /// Within the target.
    pub fn met(&self) -> bool {
        self.ratio() <= self.target.ratio
    }
}

/// Floyd–Steinberg's row among `rows` (raster order, in process).
pub fn reference<'a>(rows: &[&'a DitherRow]) -> Option<&'a DitherRow> {
    rows.iter()
        .copied()
        .find(|d| d.name == "floyd-steinberg" && !d.serpentine && !d.outside)
}

/// Every target whose row and figures `rows` hold, as measured.
pub fn standings(rows: &[&DitherRow]) -> Vec<Standing> {
    let Some(fs) = reference(rows) else {
        return Vec::new();
    };
    TARGETS
        .iter()
        .filter_map(|t| {
            let row = rows.iter().find(|d| d.name == t.row)?;
            Some(Standing {
                target: *t,
                value: t.measure.of(row)?,
                reference: t.measure.of(fs)?,
            })
        })
        .collect()
}

/// The target `measure` of `row` is held to, if there is one.
pub fn target(row: &str, measure: Measure) -> Option<&'static Target> {
    TARGETS.iter().find(|t| t.row == row && t.measure == measure)
}

/// Target `t`'s bound in its measure's units: Floyd–Steinberg's figure
/// among `rows` times the ratio (`None` without it).
pub fn bound(rows: &[&DitherRow], t: &Target) -> Option<f64> {
    Some(t.ratio * t.measure.of(reference(rows)?)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dither::Distance;
    use crate::report::Quality;

    fn row(name: &str, flip28: f64, de: f64) -> DitherRow {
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
            },
            outside: false,
        }
    }

    #[test]
    fn standings_are_ratios_to_floyd_steinberg() {
        let (fs, plain) = (row("floyd-steinberg", 0.4, 10.0), row(PLAIN, 0.38, 8.0));
        let rows = [&fs, &plain];
        let s = standings(&rows);
        // FLIP 56 is not built in the rows: no standing for it; the wall
        // row is absent.
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].target.measure, Measure::Flip28);
        assert!((s[0].ratio() - 0.95).abs() < 1e-12 && s[0].met());
        assert_eq!(s[1].target.measure, Measure::De2000);
        assert!((s[1].ratio() - 0.8).abs() < 1e-12 && s[1].met());
        let worse = row(PLAIN, 0.39, 9.5);
        assert!(standings(&[&fs, &worse]).iter().all(|s| !s.met()));
        let bound_of = |row, m| bound(&rows, target(row, m)?);
        assert_eq!(bound_of(PLAIN, Measure::De2000), Some(9.0));
        assert_eq!(bound_of(WALL, Measure::De2000), Some(9.5));
        assert_eq!(bound_of(PLAIN, Measure::Shimmer), None);
        assert!(standings(&rows[1..]).is_empty(), "no reference, no standing");
        assert_eq!(WALL, format!("dbs W={WALL_WEIGHT}"));
    }
}
