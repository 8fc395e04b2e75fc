//! The two ways a walk is written down: a joystick script (`--script`,
//! `--script-file`: `F8 L3 ...`) and a path file (`--path`: one pose a line).

use super::{Input, MAX_FRAMES};
use crate::error::{Error, Result};
use crate::fixed::Fx;
use crate::raycast::Pose;
use std::path::Path;

/// Parses a joystick script: words of the letters `F` (forward), `B`
/// (back), `L` (turn left), `R` (turn right) or `W` (wait: no input), one
/// of F/B with one of L/R for a diagonal (`FL`), then an optional count of
/// frames: `F12 L4 FR3 W`. `#` starts a comment. Errors name `path` and the
/// word's `line:col`.
pub fn parse_keys(path: &Path, text: &str) -> Result<Vec<Input>> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        for (col, word) in words(line) {
            let at = format!("{}:{col}", i + 1);
            let (input, count) = parse_key_word(word).map_err(|e| Error::input_at(path, &at, e))?;
            if out.len() + count > MAX_FRAMES {
                return Err(Error::input_at(
                    path,
                    &at,
                    format!("the walk is longer than {MAX_FRAMES} frames"),
                ));
            }
            out.extend(std::iter::repeat_n(input, count));
        }
    }
    if out.is_empty() {
        return Err(Error::input(
            path,
            "the script has no input (expected words like F12 L4)",
        ));
    }
    Ok(out)
}

fn parse_key_word(word: &str) -> std::result::Result<(Input, usize), String> {
    let digits = word.find(|c: char| c.is_ascii_digit()).unwrap_or(word.len());
    let (letters, count) = word.split_at(digits);
    let mut input = Input::default();
    let mut wait = false;
    for c in letters.chars() {
        let (slot, v) = match c.to_ascii_uppercase() {
            'F' => (&mut input.move_by, 1),
            'B' => (&mut input.move_by, -1),
            'L' => (&mut input.turn, 1),
            'R' => (&mut input.turn, -1),
            'W' => {
                wait = true;
                continue;
            }
            _ => {
                return Err(format!(
                    "'{word}': unknown key '{c}' (F forward, B back, L left, R right, W wait, then a count)"
                ));
            }
        };
        if *slot != 0 {
            return Err(format!("'{word}': two keys on the same axis at once"));
        }
        *slot = v;
    }
    if letters.is_empty() {
        return Err(format!("'{word}': a count needs a key before it (F12)"));
    }
    if wait && input != Input::default() {
        return Err(format!("'{word}': W (wait) with another key"));
    }
    let count = if count.is_empty() {
        1
    } else {
        match count.parse::<usize>() {
            Ok(n) if (1..=MAX_FRAMES).contains(&n) => n,
            _ => {
                return Err(format!(
                    "'{word}': the count is not a whole number 1..{MAX_FRAMES}"
                ));
            }
        }
    };
    Ok((input, count))
}

/// The words of `line` before any `#` comment, each with its column
/// (1-based, in bytes).
fn words(line: &str) -> impl Iterator<Item = (usize, &str)> {
    let line = line.split('#').next().unwrap_or("");
    line.split_inclusive(char::is_whitespace)
        .scan(0, |col, w| {
            let start = *col;
            *col += w.len();
            Some((start + 1, w.trim_end()))
        })
        .filter(|(_, w)| !w.is_empty())
}

/// One pose of a path file and the line it is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PathPose {
    /// The pose.
    pub pose: Pose,
    /// Its line (1-based).
    pub line: usize,
}

/// Parses a path file: one pose a line, `X Y THETA` (X, Y in squares as
/// `preview --pos` reads them, THETA 0..63), `#` comments, blank lines
/// ignored. Whether a pose is inside a wall is the scene's to check
/// ([`crate::scene::Scene::check_pose`]).
pub fn parse_path(path: &Path, text: &str) -> Result<Vec<PathPose>> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let fields: Vec<(usize, &str)> = words(line).collect();
        if fields.is_empty() {
            continue;
        }
        let at = |c: usize| format!("{}:{c}", i + 1);
        if fields.len() != 3 {
            return Err(Error::input_at(
                path,
                at(fields.first().map_or(1, |f| f.0)),
                format!(
                    "expected X Y THETA, found {} field{}",
                    fields.len(),
                    if fields.len() == 1 { "" } else { "s" }
                ),
            ));
        }
        let number = |(c, s): (usize, &str)| -> Result<f64> {
            s.parse::<f64>()
                .ok()
                // The engine's 8.8 range: 0 to 255 + 255/256, after rounding.
                .filter(|v| v.is_finite() && (0.0..256.0).contains(v) && Fx::from_f64(*v).raw() <= 0xffff)
                .ok_or_else(|| {
                    Error::input_at(path, at(c), format!("'{s}' is not a position 0..256 in squares"))
                })
        };
        let (x, y) = (number(fields[0])?, number(fields[1])?);
        let (tc, ts) = fields[2];
        let theta = ts.parse::<u8>().ok().filter(|&t| t < 64).ok_or_else(|| {
            Error::input_at(path, at(tc), format!("theta '{ts}' is not a whole number 0..63"))
        })?;
        if out.len() == MAX_FRAMES {
            return Err(Error::input_at(
                path,
                at(1),
                format!("the path is longer than {MAX_FRAMES} frames"),
            ));
        }
        out.push(PathPose {
            pose: Pose {
                x: Fx::from_f64(x),
                y: Fx::from_f64(y),
                theta,
            },
            line: i + 1,
        });
    }
    if out.is_empty() {
        return Err(Error::input(
            path,
            "the path has no pose (expected lines of X Y THETA)",
        ));
    }
    Ok(out)
}

/// A joystick script for `inputs`, runs of one input as one word (`F3 L2
/// W10`): what [`parse_keys`] reads back as the same inputs.
pub fn keys_text(inputs: &[Input]) -> String {
    let mut words: Vec<String> = Vec::new();
    let mut i = 0;
    while i < inputs.len() {
        let run = inputs[i..].iter().take_while(|&&x| x == inputs[i]).count();
        let mut w = String::new();
        match inputs[i].move_by {
            1 => w.push('F'),
            -1 => w.push('B'),
            _ => {}
        }
        match inputs[i].turn {
            1 => w.push('L'),
            -1 => w.push('R'),
            _ => {}
        }
        if w.is_empty() {
            w.push('W');
        }
        if run > 1 {
            w.push_str(&run.to_string());
        }
        words.push(w);
        i += run;
    }
    words.join(" ")
}

/// Poses as a path file reads them back: `X Y THETA` a line, X and Y exact.
pub fn path_text(poses: &[Pose]) -> String {
    let mut s = String::from("# X Y THETA: one frame a line (crazy-tools walk --path)\n");
    for p in poses {
        s.push_str(&format!("{} {} {}\n", p.x, p.y, p.theta));
    }
    s
}
