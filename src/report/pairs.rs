//! Blind pairs (issue 34): the textures of two methods side by side, the
//! source between them, with no names, in an order and on sides a seed
//! shuffles; the key that says which method is on which side is a file of
//! its own, kept from the viewers. [`tally`] reads the key and the viewers'
//! answers and counts, for each two methods, how often each was picked,
//! and how often the viewers agreed.
//!
//! The key, one line each (`#` starts a comment):
//! `method N OPTIONS` names method N by its dither options (as a texture
//! list's line gives them), and `pair NN PICTURE LEFT RIGHT` says pair NN
//! shows PICTURE with method LEFT on the left and RIGHT on the right.
//! An answers file holds one line a pair: `NN L` or `NN R` (also `left`,
//! `right`), or `NN =` for no preference; a pair not answered (its number
//! alone, as the form has it, or no line) is skipped.

use super::sheet::{TILE_H, TILE_W, draw_scaled, shown_source, shown_texture};
use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::display::Display;
use crate::error::{Error, Result};
use crate::rng::Rng;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Space around and between the three tiles, in screen pixels before the
/// scale.
const GAP: u32 = 12;

/// One pair: the picture it shows (an index into the pictures), the method
/// on the left and the one on the right (indices into the methods).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pair {
    /// The picture.
    pub picture: usize,
    /// The method shown on the left.
    pub left: usize,
    /// The method shown on the right.
    pub right: usize,
}

/// Every picture with every two of `methods` methods, once each, in an
/// order and on sides that `seed` shuffles (the same seed, the same pairs).
pub fn plan(pictures: usize, methods: usize, seed: u64) -> Vec<Pair> {
    let mut rng = Rng::new(seed);
    let mut pairs = Vec::new();
    for picture in 0..pictures {
        for a in 0..methods {
            for b in a + 1..methods {
                let (left, right) = if rng.below(2) == 0 { (a, b) } else { (b, a) };
                pairs.push(Pair { picture, left, right });
            }
        }
    }
    // Fisher–Yates: no two pairs of one picture need sit together.
    for i in (1..pairs.len()).rev() {
        pairs.swap(i, rng.below(i as u64 + 1) as usize);
    }
    pairs
}

/// A pair as a PNG: the left texture, the source, the right texture, as
/// `display` shows them, each screen pixel `scale` pixels square, on grey,
/// with only "left", "the picture" and "right" written under them.
pub fn picture(
    source: &image::RgbImage,
    left: &Texture,
    right: &Texture,
    pens: &[Rgb; 4],
    display: Display,
    scale: u32,
) -> Vec<u8> {
    let s = scale.max(1);
    let (tw, th, gap) = (TILE_W * s, TILE_H * s, GAP * s);
    let label = 16 * s;
    let (w, h) = (4 * gap + 3 * tw, 2 * gap + th + label);
    let mut canvas = image::RgbImage::from_pixel(w, h, image::Rgb([128, 128, 128]));
    let tiles = [
        (shown_texture(left, pens, display), "left"),
        (shown_source(source, display), "the picture"),
        (shown_texture(right, pens, display), "right"),
    ];
    for (i, (grid, name)) in tiles.iter().enumerate() {
        let x = gap + i as u32 * (tw + gap);
        draw_scaled(&mut canvas, grid, (x, gap), s);
        super::text::draw(
            &mut canvas,
            name,
            13.0 * s as f32,
            (x as i32, (gap + th + 2) as i32),
            [0; 3],
        );
    }
    crate::io::encode_png(&canvas)
}

/// The pair's file name: its number, from 1, in as many digits as the
/// largest takes (at least two).
pub fn file_name(k: usize, count: usize) -> String {
    let digits = count.to_string().len().max(2);
    format!("{:0digits$}.png", k + 1)
}

/// The key's text for `pairs` of `pictures` (their names) by `methods`
/// (their options, as a list line writes them).
pub fn key_text(pairs: &[Pair], pictures: &[String], methods: &[String]) -> String {
    let mut t = String::from(
        "# crazy-tools pairs: the key. Keep it from the viewers; `crazy-tools tally` reads it.\n",
    );
    for (i, m) in methods.iter().enumerate() {
        let _ = writeln!(t, "method {} {m}", i + 1);
    }
    let digits = pairs.len().to_string().len().max(2);
    for (k, p) in pairs.iter().enumerate() {
        let _ = writeln!(
            t,
            "pair {:0digits$} {} {} {}",
            k + 1,
            pictures[p.picture],
            p.left + 1,
            p.right + 1
        );
    }
    t
}

/// What viewers picked: for every two methods (`a < b`), how often each
/// was preferred and how often neither, summed over viewers; and for pairs
/// two or more viewers answered, how many they all answered alike.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Tally {
    /// The methods, as the key names them.
    pub methods: Vec<String>,
    /// `(a, b)` → (a preferred, b preferred, no preference).
    pub duels: BTreeMap<(usize, usize), (u32, u32, u32)>,
    /// Pairs answered by two viewers or more, and of those, answered alike.
    pub agreement: (u32, u32),
    /// Viewers (answer files).
    pub viewers: usize,
}

/// A viewer's answer to one pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Pick {
    Left,
    Right,
    Neither,
}

/// Reads the key (`key_text`, from `key_path`) and each viewer's answers
/// (path and text) into a [`Tally`]. A bad line is an error naming the file
/// and line; an answer to a pair the key lacks, or two answers to one pair
/// in a file, too.
pub fn tally(key_path: &Path, key_text: &str, answers: &[(PathBuf, String)]) -> Result<Tally> {
    let mut methods: Vec<String> = Vec::new();
    let mut pairs: BTreeMap<u32, (usize, usize)> = BTreeMap::new();
    for (n, line) in lines(key_text) {
        let bad = |why: &str| Error::input_at(key_path, format!("{n}:1"), why);
        let mut words = line.split_whitespace();
        match words.next() {
            Some("method") => {
                let i: usize = words
                    .next()
                    .and_then(|w| w.parse().ok())
                    .ok_or_else(|| bad("expected 'method N OPTIONS'"))?;
                if i != methods.len() + 1 {
                    return Err(bad(&format!(
                        "method {i} out of order (expected {})",
                        methods.len() + 1
                    )));
                }
                methods.push(words.collect::<Vec<_>>().join(" "));
            }
            Some("pair") => {
                let parts: Vec<&str> = words.collect();
                let [k, _picture, l, r] = parts[..] else {
                    return Err(bad("expected 'pair NN PICTURE LEFT RIGHT'"));
                };
                let num = |w: &str| {
                    w.parse::<usize>()
                        .ok()
                        .filter(|&m| (1..=methods.len()).contains(&m))
                };
                let (Some(k), Some(l), Some(r)) = (k.parse::<u32>().ok(), num(l), num(r)) else {
                    return Err(bad(
                        "expected 'pair NN PICTURE LEFT RIGHT' with methods the key names",
                    ));
                };
                if l == r || pairs.insert(k, (l - 1, r - 1)).is_some() {
                    return Err(bad(&format!(
                        "pair {k}: a second line for it, or one method on both sides"
                    )));
                }
            }
            _ => return Err(bad("expected a 'method' or a 'pair' line")),
        }
    }
    let mut t = Tally {
        methods,
        viewers: answers.len(),
        ..Tally::default()
    };
    let mut picks: BTreeMap<u32, Vec<Pick>> = BTreeMap::new();
    for (path, text) in answers {
        let mut seen = BTreeMap::new();
        for (n, line) in lines(text) {
            let bad = |why: String| Error::input_at(path, format!("{n}:1"), why);
            let parts: Vec<&str> = line.split_whitespace().collect();
            // The form's line left as it was: not answered.
            if let [k] = parts[..]
                && k.parse::<u32>().is_ok()
            {
                continue;
            }
            let [k, pick] = parts[..] else {
                return Err(bad(
                    "expected 'NN L', 'NN R' or 'NN =' (the pair's number and the side picked)".into(),
                ));
            };
            let k: u32 = k
                .parse()
                .map_err(|_| bad(format!("'{k}' is not a pair number")))?;
            if !pairs.contains_key(&k) {
                return Err(bad(format!("pair {k} is not in the key {}", key_path.display())));
            }
            let pick = match pick.to_ascii_lowercase().as_str() {
                "l" | "left" => Pick::Left,
                "r" | "right" => Pick::Right,
                "=" => Pick::Neither,
                other => return Err(bad(format!("'{other}' is not a side: L, R or ="))),
            };
            if seen.insert(k, n).is_some() {
                return Err(bad(format!("pair {k} answered twice")));
            }
            picks.entry(k).or_default().push(pick);
        }
    }
    for (k, all) in &picks {
        let (l, r) = pairs[k];
        let (a, b) = (l.min(r), l.max(r));
        let d = t.duels.entry((a, b)).or_default();
        for p in all {
            match (p, l < r) {
                (Pick::Neither, _) => d.2 += 1,
                (Pick::Left, true) | (Pick::Right, false) => d.0 += 1,
                _ => d.1 += 1,
            }
        }
        if all.len() >= 2 {
            t.agreement.0 += 1;
            t.agreement.1 += u32::from(all.iter().all(|p| *p == all[0]));
        }
    }
    Ok(t)
}

/// The lines that say something, numbered from 1: comments and blanks
/// dropped.
fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split('#').next().unwrap_or("").trim()))
        .filter(|(_, l)| !l.is_empty())
}

impl std::fmt::Display for Tally {
    /// A table: each two methods and how often each was picked.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "| method A | method B | A picked | B picked | neither |")?;
        writeln!(f, "| --- | --- | ---: | ---: | ---: |")?;
        for ((a, b), (pa, pb, n)) in &self.duels {
            writeln!(
                f,
                "| {} | {} | {pa} | {pb} | {n} |",
                self.methods[*a], self.methods[*b]
            )?;
        }
        let (both, alike) = self.agreement;
        write!(
            f,
            "\n{} viewer{}",
            self.viewers,
            if self.viewers == 1 { "" } else { "s" }
        )?;
        if both > 0 {
            write!(f, "; of {both} pairs answered by more than one, {alike} alike")?;
        }
        writeln!(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plan_shows_every_two_methods_once_a_picture_and_shuffles_sides() {
        let p = plan(5, 4, 7);
        assert_eq!(p.len(), 5 * 6);
        for picture in 0..5 {
            let mut seen: Vec<(usize, usize)> = p
                .iter()
                .filter(|q| q.picture == picture)
                .map(|q| (q.left.min(q.right), q.left.max(q.right)))
                .collect();
            seen.sort();
            assert_eq!(seen, vec![(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]);
        }
        // Both sides are used, the order is not the loop's, and the seed
        // decides: the same seed, the same plan.
        assert!(p.iter().any(|q| q.left < q.right) && p.iter().any(|q| q.left > q.right));
        assert_ne!(p.iter().map(|q| q.picture).collect::<Vec<_>>(), {
            let mut v: Vec<usize> = p.iter().map(|q| q.picture).collect();
            v.sort();
            v
        });
        assert_eq!(p, plan(5, 4, 7));
        assert_ne!(p, plan(5, 4, 8));
    }

    #[test]
    fn the_tally_counts_each_side_by_the_key_and_the_agreement() {
        let pics = vec!["wood".to_string(), "brick".to_string()];
        let methods = vec!["-a dbs".to_string(), "-a atkinson".to_string()];
        let pairs = vec![
            Pair {
                picture: 0,
                left: 0,
                right: 1,
            },
            Pair {
                picture: 1,
                left: 1,
                right: 0,
            },
        ];
        let key = key_text(&pairs, &pics, &methods);
        let key_path = Path::new("k.txt");
        // Viewer one picks dbs both times; viewer two dbs, then atkinson.
        let answers = vec![
            (PathBuf::from("a.txt"), "01 L\n02 right\n".to_string()),
            (PathBuf::from("b.txt"), "# me\n01 l\n\n02 L # sure\n".to_string()),
            (PathBuf::from("c.txt"), "01\n02 \n".to_string()),
        ];
        let t = tally(key_path, &key, &answers).unwrap();
        assert_eq!(t.duels[&(0, 1)], (3, 1, 0));
        assert_eq!(t.agreement, (2, 1));
        assert!(
            t.to_string().contains("| -a dbs | -a atkinson | 3 | 1 | 0 |"),
            "{t}"
        );
        // Mistakes name the file and the line.
        let e = |a: &str| {
            tally(key_path, &key, &[(PathBuf::from("a.txt"), a.to_string())])
                .unwrap_err()
                .to_string()
        };
        assert_eq!(e("01 up\n"), "a.txt:1:1: 'up' is not a side: L, R or =");
        assert_eq!(e("01 L\n01 R\n"), "a.txt:2:1: pair 1 answered twice");
        assert_eq!(e("\n07 L\n"), "a.txt:2:1: pair 7 is not in the key k.txt");
        assert!(
            tally(key_path, "pair 01 wood 1 2\n", &[])
                .unwrap_err()
                .to_string()
                .starts_with("k.txt:1:1:")
        );
    }
}
