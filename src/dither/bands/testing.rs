//! What the choosers' tests share (the SSE2 ones in `bands`, the AVX2 ones
//! in `avx2`): the bound checker and its pen sets.

use crate::c64::palette::Rgb;

/// The claim the fast OKLab and linear paths rest on: for any working
/// values, a difference of two f32 `h` is within the lane's bound of
/// the f64 distances' difference (pens `pens` in the space `to_space`
/// takes linear light to). `scores` gives eight lanes' `h` and bounds
/// for their values; they are random, and first every grey (black's
/// steep cube root among them).
pub(super) fn assert_within_bounds(
    pens: &[[f64; 3]; 4],
    to_space: impl Fn([f64; 3]) -> [f64; 3],
    mut scores: impl FnMut(&[[i16; 3]; 8]) -> ([[f32; 8]; 4], [f32; 8]),
) {
    let exact = crate::dither::linear_table();
    let mut rng = crate::rng::Rng::new(0x2545_f491_4f6c_dd1d);
    let mut next = move || rng.below(exact.len() as u64) as i16;
    let mut worst = 0f64;
    for round in 0..40_000 {
        let c: [[i16; 3]; 8] = std::array::from_fn(|j| {
            let i = round * 8 + j;
            if i < exact.len() {
                [i as i16; 3]
            } else {
                [next(), next(), next()]
            }
        });
        let (h, bound) = scores(&c);
        for (j, c) in c.iter().enumerate() {
            let at = to_space(c.map(|x| exact[x as usize]));
            let d = pens.map(|p| (0..3).map(|k| (at[k] - p[k]).powi(2)).sum::<f64>());
            let b = bound[j] as f64;
            for p in 0..4 {
                for q in 0..4 {
                    let err = ((h[p][j] - h[q][j]) as f64 - (d[p] - d[q])).abs();
                    assert!(err <= b, "{c:?}: pens {p}, {q}: {err:e} > {b:e}");
                    worst = worst.max(err / b);
                }
            }
        }
    }
    // The bound is not idle: some error comes within a tenth of it.
    assert!(worst > 0.1, "worst error {worst} of the bound");
}

/// Two pen sets for the bound tests: the default and four near greys.
pub(super) const BOUND_PENS: [[Rgb; 4]; 2] = [
    [[0, 0, 0], [129, 51, 56], [46, 44, 155], [178, 178, 178]],
    [[0, 0, 0], [10, 10, 10], [20, 20, 20], [30, 30, 30]],
];
