//! Error-diffusion kernels as data, laid out the way they are drawn.
//!
//! Each kernel is a 3x5 grid of integer weights over `divisor`. Row 0 is the
//! current row, the current pixel is the middle column (marked `X` in the
//! pictures, weight 0 in the grid), rows 1 and 2 are the rows below. The
//! textbook loop (`dither::diffuse`) applies any of them; the seed's kernels
//! go through the seed's own loop (`dither::diffuse_seed`).
//!
//! The seed's `dither_test.m` (appendix A.2) stores its kernels as
//! `(row offset, column offset, factor)` rows. Its Stucki table is the textbook
//! one; its Floyd–Steinberg and Sierra-lite tables have a `0 -1` row where the
//! textbook has `1 0`:
//!
//! ```text
//!   dmat = [ % +row +col factor
//!        0 1 7/16
//!        1 -1 3/16
//!        0 -1 5/16      <- the pixel to the left, already quantized
//!        1 1 1/16 ];
//! ```
//!
//! That share of the error lands on a pixel that is never read again, so it is
//! lost and nothing goes straight down. The same slip in both tables makes it
//! look like a slip in the original script, not damage in the extracted text.
//! crazy-tools keeps it only under `--compat seed` ([`SEED_FLOYD_STEINBERG`],
//! [`SEED_SIERRA_LITE`]); the default kernels are the textbook ones.

/// A weight grid: 3 rows (current, +1, +2) by 5 columns (-2..+2).
pub type Grid = [[u8; 5]; 3];

/// The current pixel in a grid picture (weight 0).
const X: u8 = 0;

/// An error-diffusion kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Kernel {
    /// The name the command line uses.
    pub name: &'static str,
    /// The weights, as drawn (see the module docs).
    pub grid: Grid,
    /// What the weights are divided by.
    pub divisor: u16,
}

/// One non-zero entry of a kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tap {
    /// Rows down (0, 1 or 2).
    pub dy: usize,
    /// Columns right (-2..=2).
    pub dx: isize,
    /// Weight over the kernel's divisor.
    pub weight: u8,
}

impl Kernel {
    /// The non-zero weights, in grid order (row by row, left to right).
    pub fn taps(&self) -> Vec<Tap> {
        let mut taps = Vec::new();
        for (dy, row) in self.grid.iter().enumerate() {
            for (c, &w) in row.iter().enumerate() {
                if w != 0 {
                    taps.push(Tap {
                        dy,
                        dx: c as isize - 2,
                        weight: w,
                    });
                }
            }
        }
        taps
    }

    /// Sum of the weights over the divisor: 1 for every kernel except
    /// Atkinson's (3/4 by design) and the seed's two slipped tables, which
    /// still sum to 1 but lose the left share at run time.
    pub fn total(&self) -> f64 {
        self.taps().iter().map(|t| t.weight as f64).sum::<f64>() / self.divisor as f64
    }
}

/// Nearest colour: no diffusion at all (the seed's `dmat = [0 0 0]`).
pub const NONE: Kernel = Kernel {
    name: "nearest",
    grid: [[0, 0, X, 0, 0], [0; 5], [0; 5]],
    divisor: 1,
};

/// Floyd–Steinberg (1976), textbook.
/// ```text
///        X   7
///    3   5   1        (1/16)
/// ```
pub const FLOYD_STEINBERG: Kernel = Kernel {
    name: "floyd-steinberg",
    grid: [[0, 0, X, 7, 0], [0, 3, 5, 1, 0], [0, 0, 0, 0, 0]],
    divisor: 16,
};

/// Floyd–Steinberg as `dither_test.m` prints it: 5/16 to the left neighbour.
/// ```text
///    5   X   7
///    3   .   1        (1/16)
/// ```
pub const SEED_FLOYD_STEINBERG: Kernel = Kernel {
    name: "floyd-steinberg (seed)",
    grid: [[0, 5, X, 7, 0], [0, 3, 0, 1, 0], [0, 0, 0, 0, 0]],
    divisor: 16,
};

/// Sierra lite (Frankie Sierra, 1990), textbook.
/// ```text
///        X   2
///    1   1            (1/4)
/// ```
pub const SIERRA_LITE: Kernel = Kernel {
    name: "sierra-lite",
    grid: [[0, 0, X, 2, 0], [0, 1, 1, 0, 0], [0, 0, 0, 0, 0]],
    divisor: 4,
};

/// Sierra lite as `dither_test.m` prints it: 1/4 to the left neighbour.
/// ```text
///    1   X   2
///    1   .            (1/4)
/// ```
pub const SEED_SIERRA_LITE: Kernel = Kernel {
    name: "sierra-lite (seed)",
    grid: [[0, 1, X, 2, 0], [0, 1, 0, 0, 0], [0, 0, 0, 0, 0]],
    divisor: 4,
};

/// Stucki (1981); the seed's table is this one.
/// ```text
///            X   8   4
///    2   4   8   4   2
///    1   2   4   2   1    (1/42)
/// ```
pub const STUCKI: Kernel = Kernel {
    name: "stucki",
    grid: [[0, 0, X, 8, 4], [2, 4, 8, 4, 2], [1, 2, 4, 2, 1]],
    divisor: 42,
};

/// Jarvis, Judice and Ninke (1976).
/// ```text
///            X   7   5
///    3   5   7   5   3
///    1   3   5   3   1    (1/48)
/// ```
pub const JARVIS_JUDICE_NINKE: Kernel = Kernel {
    name: "jarvis-judice-ninke",
    grid: [[0, 0, X, 7, 5], [3, 5, 7, 5, 3], [1, 3, 5, 3, 1]],
    divisor: 48,
};

/// Burkes (1988).
/// ```text
///            X   8   4
///    2   4   8   4   2    (1/32)
/// ```
pub const BURKES: Kernel = Kernel {
    name: "burkes",
    grid: [[0, 0, X, 8, 4], [2, 4, 8, 4, 2], [0, 0, 0, 0, 0]],
    divisor: 32,
};

/// Sierra, three rows (1989).
/// ```text
///            X   5   3
///    2   4   5   4   2
///        2   3   2        (1/32)
/// ```
pub const SIERRA: Kernel = Kernel {
    name: "sierra",
    grid: [[0, 0, X, 5, 3], [2, 4, 5, 4, 2], [0, 2, 3, 2, 0]],
    divisor: 32,
};

/// Two-row Sierra (1990).
/// ```text
///            X   4   3
///    1   2   3   2   1    (1/16)
/// ```
pub const TWO_ROW_SIERRA: Kernel = Kernel {
    name: "two-row-sierra",
    grid: [[0, 0, X, 4, 3], [1, 2, 3, 2, 1], [0, 0, 0, 0, 0]],
    divisor: 16,
};

/// Atkinson (Bill Atkinson, Apple, 1984): diffuses only 6/8 of the error on
/// purpose, which keeps highlights and shadows clean.
/// ```text
///        X   1   1
///    1   1   1
///        1            (1/8)
/// ```
pub const ATKINSON: Kernel = Kernel {
    name: "atkinson",
    grid: [[0, 0, X, 1, 1], [0, 1, 1, 1, 0], [0, 0, 1, 0, 0]],
    divisor: 8,
};

/// The textbook kernels, for tests and reports.
pub const ALL: [&Kernel; 9] = [
    &NONE,
    &FLOYD_STEINBERG,
    &SIERRA_LITE,
    &STUCKI,
    &JARVIS_JUDICE_NINKE,
    &BURKES,
    &SIERRA,
    &TWO_ROW_SIERRA,
    &ATKINSON,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_sum_to_one_except_atkinson() {
        for k in ALL.iter().chain([&&SEED_FLOYD_STEINBERG, &&SEED_SIERRA_LITE]) {
            let want = match k.name {
                "atkinson" => 0.75,
                "nearest" => 0.0,
                _ => 1.0,
            };
            assert_eq!(k.total(), want, "{}", k.name);
        }
    }

    #[test]
    fn no_textbook_tap_points_at_a_visited_pixel() {
        for k in ALL {
            for t in k.taps() {
                assert!(t.dy > 0 || t.dx > 0, "{}: tap {t:?} is already quantized", k.name);
            }
        }
        // The seed's tables do, and that is the point of keeping them apart.
        let visited = |k: &Kernel| k.taps().iter().any(|t| t.dy == 0 && t.dx < 0);
        assert!(visited(&SEED_FLOYD_STEINBERG));
        assert!(visited(&SEED_SIERRA_LITE));
    }

    #[test]
    fn seed_tables_read_as_the_script_prints_them() {
        let fs: Vec<_> = SEED_FLOYD_STEINBERG
            .taps()
            .iter()
            .map(|t| (t.dy, t.dx, t.weight))
            .collect();
        assert_eq!(fs, [(0, -1, 5), (0, 1, 7), (1, -1, 3), (1, 1, 1)]);
        let st: Vec<_> = STUCKI.taps().iter().map(|t| (t.dy, t.dx, t.weight)).collect();
        assert_eq!(st.len(), 12);
        assert_eq!(st[0], (0, 1, 8));
        assert_eq!(st[11], (2, 2, 1));
    }
}
