//! Calm where the picture is calm (the team's issue 34): where the source
//! is flat and one pen is close enough to it, that pen, and no pattern; the
//! search leaves those pixels alone. Pixel artists dither only where a
//! tone needs it; blind viewers called speckle in calm areas "hiss". And
//! grey where the picture is grey: there only grey pens are allowed
//! (viewers penalised "red or purple in grey scenes" most of all).

use crate::c64::palette::Rgb;
use crate::c64::{TEXTURE_H, TEXTURE_W};
use crate::metrics::{ciede2000, lab, mean_and_spread, window};

/// Half the side of the window a pixel's neighbourhood is judged in: 5x5.
const RADIUS: usize = 2;

/// The window around pixel `p` of the texture, clipped to it.
fn around(p: usize) -> impl Iterator<Item = usize> + Clone {
    window((TEXTURE_W, TEXTURE_H), (p % TEXTURE_W, p / TEXTURE_W), RADIUS)
}

/// The source's lightness spread (standard deviation of L* in the window)
/// below which a neighbourhood is flat.
pub const FLAT: f64 = 2.0;

/// For each pixel of an 80x160 source, the pen it is held to: where the
/// 5x5 window around it is flat ([`FLAT`]) and the pen nearest the
/// window's mean colour is within `limit` CIEDE2000 of it, that pen;
/// elsewhere `None` (the search decides). Windows at the edges are
/// clipped to the texture.
pub fn pins(src: &image::RgbImage, pens: &[Rgb; 4], limit: f64) -> Vec<Option<u8>> {
    if limit <= 0.0 {
        return vec![None; TEXTURE_W * TEXTURE_H];
    }
    let colour: Vec<[f64; 3]> = src.pixels().map(|p| p.0.map(f64::from)).collect();
    let l: Vec<f64> = colour.iter().map(|&c| lab(c).l).collect();
    let pens_f = pens.map(|p| p.map(f64::from));
    (0..TEXTURE_W * TEXTURE_H)
        .map(|p| {
            let at = around(p);
            if mean_and_spread(&l, at.clone()).1 >= FLAT {
                return None;
            }
            let n = at.clone().count() as f64;
            let mut mean = [0.0; 3];
            for q in at {
                for k in 0..3 {
                    mean[k] += colour[q][k] / n;
                }
            }
            let (pen, d) = (0..4u8)
                .map(|k| (k, ciede2000(mean, pens_f[k as usize])))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("four pens");
            (d < limit).then_some(pen)
        })
        .collect()
}

/// A window's mean chroma (CIELAB C*ab) below which the picture is grey
/// there.
pub const NEUTRAL: f64 = 4.0;

/// A pen's chroma below which it is a grey (black, greys, white).
pub const NEUTRAL_PEN: f64 = 8.0;

/// For each pixel, the pens the search may give it: where the 5x5 window
/// around it is grey ([`NEUTRAL`]) and at least two pens are greys
/// ([`NEUTRAL_PEN`]), only those, so a grey picture stays grey with any
/// pens; elsewhere all four. Off (all four everywhere) when `on` is false.
pub fn allowed(src: &image::RgbImage, pens: &[Rgb; 4], on: bool) -> Vec<[bool; 4]> {
    let n = TEXTURE_W * TEXTURE_H;
    let grey_pens: [bool; 4] = pens.map(|p| {
        let l = lab(p.map(f64::from));
        (l.a * l.a + l.b * l.b).sqrt() < NEUTRAL_PEN
    });
    if !on || grey_pens.iter().filter(|&&g| g).count() < 2 {
        return vec![[true; 4]; n];
    }
    let chroma: Vec<f64> = src
        .pixels()
        .map(|p| {
            let l = lab(p.0.map(f64::from));
            (l.a * l.a + l.b * l.b).sqrt()
        })
        .collect();
    (0..n)
        .map(|p| {
            let (x, y) = (p % TEXTURE_W, p / TEXTURE_W);
            let xs = x.saturating_sub(RADIUS)..(x + RADIUS + 1).min(TEXTURE_W);
            let ys = y.saturating_sub(RADIUS)..(y + RADIUS + 1).min(TEXTURE_H);
            let (mut sum, mut k) = (0.0, 0);
            for yy in ys {
                for xx in xs.clone() {
                    sum += chroma[yy * TEXTURE_W + xx];
                    k += 1;
                }
            }
            if sum / (k as f64) < NEUTRAL {
                grey_pens
            } else {
                [true; 4]
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn where_the_picture_is_grey_only_grey_pens_are_allowed() {
        let pens: [Rgb; 4] = [[0, 0, 0], [104, 55, 43], [53, 40, 121], [149, 149, 149]];
        let ramp = image::RgbImage::from_fn(80, 160, |_, y| image::Rgb([(y * 187 / 159) as u8; 3]));
        assert!(
            allowed(&ramp, &pens, true)
                .iter()
                .all(|a| *a == [true, false, false, true])
        );
        assert!(allowed(&ramp, &pens, false).iter().all(|a| *a == [true; 4]));
        // A coloured picture allows every pen; so do pens with one grey.
        let red = image::RgbImage::from_pixel(80, 160, image::Rgb([180, 60, 50]));
        assert!(allowed(&red, &pens, true).iter().all(|a| *a == [true; 4]));
        let one_grey: [Rgb; 4] = [[0, 0, 0], [104, 55, 43], [53, 40, 121], [200, 180, 40]];
        assert!(allowed(&ramp, &one_grey, true).iter().all(|a| *a == [true; 4]));
    }

    #[test]
    fn a_flat_area_near_a_pen_is_held_and_a_ramp_is_not() {
        let pens: [Rgb; 4] = [[0, 0, 0], [136, 57, 50], [64, 49, 141], [184, 184, 184]];
        // Near black, flat: every pixel held to black.
        let dark = image::RgbImage::from_pixel(80, 160, image::Rgb([6, 6, 6]));
        assert!(pins(&dark, &pens, 8.0).iter().all(|p| *p == Some(0)));
        assert!(pins(&dark, &pens, 0.0).iter().all(|p| p.is_none()));
        // Flat but between pens (mid grey): nothing held at a small limit.
        let mid = image::RgbImage::from_pixel(80, 160, image::Rgb([100, 100, 100]));
        assert!(pins(&mid, &pens, 8.0).iter().all(|p| p.is_none()));
        // A steep ramp is not flat anywhere.
        let ramp = image::RgbImage::from_fn(80, 160, |_, y| image::Rgb([(y * 8 % 200 + 40) as u8; 3]));
        assert!(pins(&ramp, &pens, 100.0).iter().all(|p| p.is_none()));
    }
}
