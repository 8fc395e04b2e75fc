//! `crazy-tools dither`: 80x160 pictures to four-pen multicolor textures.
//!
//! Replaces the seed's `dither_test.m` (CRAZY write-up, appendix A.2). Two
//! [`Mode`]s, each with its own loop:
//!
//! * **[`Mode::OnePass`]** (`diffuse`, and `bands` for speed) — every textbook algorithm. The working image is fixed point
//!   (1/64 of an 8-bit level, in `i32`: integer adds keep the serial chain of
//!   error diffusion short); before a pixel is quantized its value is clamped
//!   to 0..255, and the error diffused is that clamped value minus the chosen
//!   pen's colour, so error cannot build up without bound in flat areas.
//!   Weights are 14-bit fractions, shares rounded half up. Shares that would
//!   land outside the image are dropped (the seed does the same). `diffuse`
//!   is the plain loop, a pixel at a time; `bands` computes the same
//!   integers eight rows at a time in SIMD lanes (raster order, every
//!   distance: `linear` in fixed point, `oklab` in fixed point and f32,
//!   with stated error bounds, and f64 wherever a choice is within them;
//!   `oklab` and `linear` sixteen rows at a time where AVX2 and FMA are
//!   found, `bands::avx2`), and nearest and ordered dithering eight pixels
//!   at a time: the same bytes, 1.9 to 13 times faster.
//! * **[`Mode::Seed`]** (`diffuse_seed`, `--compat seed`) — `dither_test.m` bit for bit: the working image is
//!   8-bit, every diffused share is `round(old + c*err)` saturated to 0..255
//!   (Octave's `uint8 + double`), the kernels exactly as printed (see
//!   [`kernel`]), plain left-to-right raster order, ties to the lowest pen.
//!
//! Ordered dithering (`bayer2/4/8`) adds a threshold from a Bayer matrix to
//! each pixel before choosing the nearest pen, with an amplitude of one step
//! of a four-level ramp (255/3) times `--strength`; it diffuses nothing.

mod bands;
pub mod dbs;
mod diffuse;
pub mod distance;
pub mod kernel;
pub mod options;
mod ordered;
mod seed;
mod settings;
pub mod source;

use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::c64::{TEXTURE_H, TEXTURE_W};
use crate::error::{Error, Result};
use diffuse::*;
pub use distance::Distance;
use kernel::Kernel;
pub use ordered::bayer_matrix;
use ordered::*;
use seed::*;
pub use settings::*;

/// Padding around the working image so that every tap lands in the buffer:
/// two columns each side, two rows below. Shares landing there are dropped.
const PAD: usize = 2;
const STRIDE: usize = TEXTURE_W + 2 * PAD;

/// Dithers an 80x160 sRGB image into a texture.
///
/// # Panics
/// If `src` is not 80x160 (the caller resizes first, see [`source`]).
pub fn dither(src: &image::RgbImage, s: &Settings) -> Texture {
    assert_eq!(src.dimensions(), (TEXTURE_W as u32, TEXTURE_H as u32));
    let len = STRIDE * (TEXTURE_H + PAD);
    let at = |x: usize, y: usize| y * STRIDE + x + PAD;
    let pixels = || {
        src.enumerate_pixels()
            .map(|(x, y, p)| (at(x as usize, y as usize), p.0))
    };
    let t = match s.mode {
        Mode::Seed(m) => {
            let mut buf = vec![[0u8; 3]; len];
            for (i, p) in pixels() {
                buf[i] = p;
            }
            return diffuse_seed(SeedStore(buf), m, &s.pens);
        }
        Mode::Dbs(search) => return dbs::search(src, &s.pens, &search).0,
        Mode::OnePass(t) => t,
    };
    match t.distance {
        Distance::Srgb => {
            // The palette transposed: one array per channel, one lane per pen,
            // so the four distances are computed side by side.
            let pal_t: [[i32; 4]; 3] =
                std::array::from_fn(|c| std::array::from_fn(|k| s.pens[k][c] as i32 * ONE));
            if t.method.kernel().is_none_or(|k| k.taps().is_empty()) {
                return pointwise_srgb(src, &t, &s.pens);
            }
            // Raster order goes eight rows at a time ([`bands`]).
            let bands = (!t.serpentine).then_some(Banded::Srgb);
            one_pass(src, &t, &s.pens, bands, move |v| nearest_srgb(v, &pal_t))
        }
        d @ (Distance::Linear | Distance::Oklab) if t.method.bayer_order().is_none() => {
            // Diffusion keeps the working value in 0..=255*64: one table of
            // linear light for every value, the same numbers `to_space`
            // computes (a quarter of the time of three powf a pixel); OKLab
            // then adds its matrices and cube roots.
            let table = linear_table();
            let in_space = s.pens.map(|p| d.to_space(p.map(f64::from)));
            one_pass(
                src,
                &t,
                &s.pens,
                (!t.serpentine).then_some(if d == Distance::Linear {
                    Banded::Linear
                } else {
                    Banded::Oklab
                }),
                with_error(&s.pens, move |v| {
                    let linear = [v[0], v[1], v[2]].map(|c| table[c as usize]);
                    if d == Distance::Oklab {
                        // The same pen as `nearest(linear_to_oklab(..))`,
                        // with the cube roots certified close instead of
                        // correctly rounded (a third of the time).
                        distance::nearest_oklab(linear, &in_space)
                    } else {
                        distance::nearest(linear, &in_space)
                    }
                }),
            )
        }
        d => {
            let in_space = s.pens.map(|p| d.to_space(p.map(f64::from)));
            one_pass(
                src,
                &t,
                &s.pens,
                None,
                with_error(&s.pens, move |v| {
                    distance::nearest(
                        d.to_space([v[0], v[1], v[2]].map(|c| c as f64 / ONE as f64)),
                        &in_space,
                    )
                }),
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::RgbImage;

    fn settings(method: Method) -> Settings {
        Settings::method(method)
    }

    #[test]
    fn round_half_away_matches_f64_round() {
        for i in -4000..4000 {
            let x = i as f64 / 8.0 + (i % 7) as f64 * 1e-3;
            assert_eq!(round_half_away(x), x.round() as i32, "{x}");
        }
        for x in [0.5, -0.5, 1.5, -2.5, 0.49999999999999994, 254.5, 21.0 / 42.0] {
            assert_eq!(round_half_away(x), x.round() as i32, "{x}");
        }
    }

    #[test]
    fn bayer_matrices_are_permutations() {
        assert_eq!(bayer_matrix(1), (2, vec![0, 2, 3, 1]));
        for order in 1..=3 {
            let (n, mut m) = bayer_matrix(order);
            m.sort();
            assert_eq!(m, (0..(n * n) as u32).collect::<Vec<_>>());
        }
    }

    #[test]
    fn an_image_made_of_the_pens_is_reproduced_by_every_method_without_error() {
        let s = Settings::default();
        let img = RgbImage::from_fn(80, 160, |x, y| image::Rgb(s.pens[((x / 3 + y / 5) % 4) as usize]));
        for m in [
            Method::Nearest,
            Method::FloydSteinberg,
            Method::Stucki,
            Method::Atkinson,
        ] {
            let t = dither(&img, &settings(m));
            for y in 0..160 {
                for x in 0..80 {
                    assert_eq!(t.pen(x, y) as u32, (x as u32 / 3 + y as u32 / 5) % 4, "{m:?}");
                }
            }
        }
    }

    #[test]
    fn flat_halfway_colour_dithers_half_and_half() {
        let mut s = settings(Method::FloydSteinberg);
        s.pens = [[0, 0, 0], [255, 255, 255], [255, 0, 0], [0, 0, 255]];
        let img = RgbImage::from_pixel(80, 160, image::Rgb([128, 128, 128]));
        let t = dither(&img, &s);
        let white = t.pens().iter().filter(|&&p| p == 1).count();
        let black = t.pens().iter().filter(|&&p| p == 0).count();
        assert_eq!(white + black, 12800);
        assert!((white as i64 - 6400).abs() < 200, "{white} white of 12800");
    }

    /// Nearest eight pixels at a time: a colour equally near two pens takes
    /// the lower one, as the squared distances taken directly say.
    #[test]
    fn nearest_eight_at_a_time_breaks_ties_to_the_lower_pen() {
        // Pens a colour can be equally near to: every colour of a small
        // cube, each against the squared distances directly.
        let pens: [Rgb; 4] = [[0, 0, 0], [2, 2, 2], [0, 4, 0], [4, 0, 0]];
        let colours: Vec<[u8; 3]> = (0..TEXTURE_W * TEXTURE_H)
            .map(|i| {
                let i = i % (23 * 23 * 23);
                [(i % 23) as u8, (i / 23 % 23) as u8, (i / 529) as u8]
            })
            .collect();
        let img = image::RgbImage::from_fn(TEXTURE_W as u32, TEXTURE_H as u32, |x, y| {
            image::Rgb(colours[y as usize * TEXTURE_W + x as usize])
        });
        let t = dither(
            &img,
            &Settings {
                pens,
                ..Settings::method(Method::Nearest)
            },
        );
        for (i, c) in colours.iter().enumerate() {
            let d: [i32; 4] =
                std::array::from_fn(|k| (0..3).map(|ch| (c[ch] as i32 - pens[k][ch] as i32).pow(2)).sum());
            assert_eq!(t.pens()[i] as usize, distance::closest(d), "{c:?}");
        }
    }

    /// `t` by the plain loops, a pixel at a time: the full squared distance
    /// in integers for `srgb`, `to_space` of the working value for the
    /// others. The reference the fast paths are held to.
    fn plain(img: &RgbImage, t: &OnePass, pens: &[Rgb; 4]) -> Texture {
        let pal_t: [[i32; 4]; 3] = std::array::from_fn(|c| std::array::from_fn(|k| pens[k][c] as i32 * ONE));
        let in_space = pens.map(|p| t.distance.to_space(p.map(f64::from)));
        let d = t.distance;
        one_pass(
            img,
            t,
            pens,
            None,
            with_error(pens, |v| match d {
                Distance::Srgb => distance::closest(std::array::from_fn(|k| {
                    (0..3).map(|c| (v[c] - pal_t[c][k]).pow(2)).sum::<i32>()
                })),
                d => distance::nearest(
                    d.to_space([v[0], v[1], v[2]].map(|c| c as f64 / ONE as f64)),
                    &in_space,
                ),
            }),
        )
    }

    /// Noise and hard edges between black and white, which drive the
    /// working values to both ends of the bands' 16-bit range, and three
    /// pen sets: the default, the extremes, and four greys 10 apart (near
    /// ties, which the bands decide again in f64).
    fn extremes() -> (RgbImage, RgbImage, [[Rgb; 4]; 3]) {
        let mut rng = crate::rng::Rng::new(0x2545_f491);
        let mut noise = move || rng.next_u48() as u32;
        let noisy = RgbImage::from_fn(80, 160, |_, _| {
            let n = noise();
            image::Rgb([n as u8, (n >> 8) as u8, (n >> 16) as u8])
        });
        let edges = RgbImage::from_fn(80, 160, |x, y| image::Rgb([255 * ((x / 3 + y / 2) % 2) as u8; 3]));
        let pens = [
            Settings::default().pens,
            [[0, 0, 0], [255, 255, 255], [255, 0, 0], [0, 0, 255]],
            [[10, 10, 10], [20, 20, 20], [30, 30, 30], [40, 40, 40]],
        ];
        (noisy, edges, pens)
    }

    #[test]
    fn eight_rows_at_a_time_give_the_plain_loops_bytes_on_any_processor() {
        // `dither` takes `oklab` and `linear` sixteen rows at a time where
        // AVX2 and FMA are found; the eight-row SSE2 paths are held to the
        // plain loop here.
        let (noisy, edges, pens) = extremes();
        let smiley = crate::dither::source::read_picture(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/smiley.png"),
            source::Fit::Stretch,
            source::Alpha::Over([0; 3]),
        )
        .unwrap();
        let methods = [
            Method::FloydSteinberg,
            Method::SierraLite,
            Method::Stucki,
            Method::Atkinson,
        ];
        for (distance, banded) in [
            (Distance::Oklab, Banded::OklabEight),
            (Distance::Linear, Banded::LinearEight),
        ] {
            for method in methods {
                let t = OnePass {
                    method,
                    distance,
                    ..OnePass::default()
                };
                for img in [&noisy, &edges, &smiley] {
                    for pens in &pens {
                        let eight = one_pass(img, &t, pens, Some(banded), |_| unreachable!("bands"));
                        assert!(plain(img, &t, pens) == eight, "{method} {distance} {pens:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn eight_at_a_time_gives_the_plain_loops_bytes_on_extreme_pictures_and_pens() {
        let (noisy, edges, pens) = extremes();
        let white = RgbImage::from_pixel(80, 160, image::Rgb([255; 3]));
        // Linear light and OKLab too: close pens make near ties, which the
        // bands decide again in f64.
        let configs = Method::ALL.map(|m| (m, Distance::Srgb)).into_iter().chain([
            (Method::FloydSteinberg, Distance::Linear),
            (Method::Stucki, Distance::Linear),
            (Method::Atkinson, Distance::Linear),
            (Method::FloydSteinberg, Distance::Oklab),
            (Method::Stucki, Distance::Oklab),
        ]);
        for (method, distance) in configs {
            for img in [&noisy, &edges, &white] {
                for pens in &pens {
                    let t = OnePass {
                        method,
                        distance,
                        ..OnePass::default()
                    };
                    let fast = dither(
                        img,
                        &Settings {
                            mode: Mode::OnePass(t),
                            pens: *pens,
                        },
                    );
                    assert!(plain(img, &t, pens) == fast, "{method} {distance} {pens:?}");
                }
            }
        }
    }

    /// The tables and the pixel-by-pixel loop are only faster ways to the
    /// same bytes: every algorithm and distance, on demo pictures, against
    /// the plain `to_space` per pixel through the general loop.
    #[test]
    fn the_fast_paths_give_the_same_bytes_as_the_plain_ones() {
        let s = Settings::default();
        for name in ["wood.png", "smiley.png", "gradient.png"] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("assets")
                .join(name);
            let img =
                crate::dither::source::read_picture(&path, source::Fit::Stretch, source::Alpha::Over([0; 3]))
                    .unwrap();
            for method in Method::ALL {
                for distance in Distance::ALL {
                    for (serpentine, strength) in [(false, 1.0), (false, 0.75), (true, 1.0), (true, 0.3)] {
                        let t = OnePass {
                            method,
                            distance,
                            serpentine,
                            strength: Strength::new(strength).unwrap(),
                        };
                        let fast = dither(
                            &img,
                            &Settings {
                                mode: Mode::OnePass(t),
                                ..s.clone()
                            },
                        );
                        let plain = plain(&img, &t, &s.pens);
                        assert!(
                            fast == plain,
                            "{name} {method} {distance} serpentine {serpentine} strength {strength}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn strength_zero_is_nearest() {
        let img = RgbImage::from_fn(80, 160, |x, y| image::Rgb([(x * 3) as u8, (y) as u8, 90]));
        let s = Settings {
            mode: Mode::OnePass(OnePass {
                method: Method::Stucki,
                strength: Strength::new(0.0).unwrap(),
                ..OnePass::default()
            }),
            ..Settings::default()
        };
        assert_eq!(dither(&img, &s), dither(&img, &settings(Method::Nearest)));
    }

    #[test]
    fn pens_must_differ_and_strength_is_0_to_1() {
        let mut pens = Settings::default().pens;
        assert!(check_pens(&pens).is_ok());
        pens[2] = pens[0];
        let e = check_pens(&pens).unwrap_err().to_string();
        assert!(e.contains("colours 1 and 3 are the same"), "{e}");
        assert!(Strength::new(1.5).is_none() && Strength::new(-0.1).is_none());
        assert_eq!(Strength::new(0.25).map(Strength::get), Some(0.25));
    }

    #[test]
    fn the_seed_has_four_of_the_methods() {
        // dither_test.m's dtype 1..4.
        let seeded: Vec<Method> = Method::ALL
            .into_iter()
            .filter(|&m| SeedMethod::of(m).is_some())
            .collect();
        use Method::*;
        assert_eq!(seeded, [FloydSteinberg, SierraLite, Stucki, Nearest]);
        for m in seeded {
            let sm = SeedMethod::of(m).unwrap();
            assert_eq!((sm.method(), sm.name()), (m, m.name()));
        }
    }
}
