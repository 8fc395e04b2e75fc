//! The options that choose a textbook algorithm or the search, in one
//! place: the command line (`crazy-tools dither`) and the texture list's
//! per-line options (`12 ../assets/face.png -a stucki`) both come here, so
//! they accept the same values and refuse the same mixtures.

use super::dbs::Search;
use super::{Algorithm, Distance, Eye, Method, Mode, OnePass, Strength};
use crate::view::View;

/// What `-a`, `--distance`, `--serpentine`, `--strength`, `--blur`,
/// `--max-passes` and `--shimmer-weight` say.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// `-a`.
    pub algorithm: Algorithm,
    /// `--distance`.
    pub distance: Distance,
    /// `--serpentine`.
    pub serpentine: bool,
    /// `--strength`.
    pub strength: Strength,
    /// `--blur`: one Gaussian for every channel instead of the eye of
    /// `view`.
    pub blur: Option<f64>,
    /// `--view`: the distance the search's eye sees the texture from.
    pub view: View,
    /// `--max-passes`.
    pub max_passes: u32,
    /// `--shimmer-weight`.
    pub shimmer_weight: f64,
    /// `--eye`: the search's eye, at `view`'s distance.
    pub eye: Eye,
    /// `--calm`: flat areas within this CIEDE2000 of a pen are that pen,
    /// grey areas grey pens only (0: off).
    pub calm: f64,
    /// `--row-steps`: the weight of the error's row-to-row steps (0: off).
    pub row_steps: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            algorithm: Algorithm::default(),
            distance: Distance::default(),
            serpentine: false,
            strength: Strength::FULL,
            blur: None,
            view: View::TV,
            max_passes: Search::MAX_PASSES,
            shimmer_weight: 0.0,
            eye: Eye::Lobes,
            calm: 0.0,
            row_steps: 0.0,
        }
    }
}

/// A number `s` within `range`, or why not (`what` the kind of number).
fn within<T: std::str::FromStr + PartialOrd + std::fmt::Display>(
    s: &str,
    range: std::ops::RangeInclusive<T>,
    what: &str,
) -> Result<T, String> {
    let v: T = s.trim().parse().map_err(|_| format!("not {what}"))?;
    if range.contains(&v) {
        Ok(v)
    } else {
        Err(format!("out of range {}..{}", range.start(), range.end()))
    }
}

/// `--strength`: 0..1.
pub fn strength(s: &str) -> Result<Strength, String> {
    within(s, 0.0..=1.0, "a number").map(|f| Strength::new(f).expect("in 0..=1"))
}

/// `--blur`: a σ in 0.25..=4 multicolor pixels.
pub fn blur(s: &str) -> Result<f64, String> {
    within(s, 0.25..=4.0, "a number")
}

/// `--shimmer-weight`: 0..=100.
pub fn shimmer_weight(s: &str) -> Result<f64, String> {
    within(s, 0.0..=100.0, "a number")
}

/// `--calm`: 0..=100 CIEDE2000.
pub fn calm(s: &str) -> Result<f64, String> {
    within(s, 0.0..=100.0, "a number")
}

/// `--row-steps`: 0..=10.
pub fn row_steps(s: &str) -> Result<f64, String> {
    within(s, 0.0..=10.0, "a number")
}

/// `--max-passes`: 1..=1000.
pub fn max_passes(s: &str) -> Result<u32, String> {
    within(s, 1..=1000, "a whole number")
}

impl Options {
    /// The options of a texture-list line: `-a NAME`, `--distance NAME`,
    /// `--serpentine`, `--strength F`, `--blur S`, `--view V`, `--max-passes N`,
    /// `--shimmer-weight W`, `--eye E`, `--calm D`, `--row-steps R`. A
    /// mistake is described with the token's index.
    pub fn parse(tokens: &[&str]) -> Result<Options, (usize, String)> {
        let mut o = Options::default();
        let mut i = 0;
        while i < tokens.len() {
            let flag = tokens[i];
            if flag == "--serpentine" {
                o.serpentine = true;
                i += 1;
                continue;
            }
            let value = tokens
                .get(i + 1)
                .ok_or_else(|| (i, format!("{flag} needs a value")))?;
            let bad = |e: String| (i + 1, format!("{flag} {value}: {e}"));
            match flag {
                "-a" | "--algorithm" => {
                    o.algorithm = crate::named::parse(value).map_err(|e| bad(e.to_string()))?
                }
                "--distance" => o.distance = crate::named::parse(value).map_err(|e| bad(e.to_string()))?,
                "--strength" => o.strength = strength(value).map_err(bad)?,
                "--blur" => o.blur = Some(blur(value).map_err(bad)?),
                "--view" => o.view = value.parse().map_err(bad)?,
                "--max-passes" => o.max_passes = max_passes(value).map_err(bad)?,
                "--shimmer-weight" => o.shimmer_weight = shimmer_weight(value).map_err(bad)?,
                "--eye" => o.eye = crate::named::parse(value).map_err(|e| bad(e.to_string()))?,
                "--calm" => o.calm = calm(value).map_err(bad)?,
                "--row-steps" => o.row_steps = row_steps(value).map_err(bad)?,
                _ => return Err((i, format!("'{flag}' is not a dither option a texture list takes"))),
            }
            i += 2;
        }
        o.mode().map_err(|e| (0, e))?;
        Ok(o)
    }

    /// The mode these options choose, or why they do not fit together.
    pub fn mode(&self) -> Result<Mode, String> {
        let search_options = self.blur.is_some()
            || self.view != View::TV
            || self.max_passes != Search::MAX_PASSES
            || self.shimmer_weight != 0.0
            || self.eye != Eye::Lobes
            || self.calm != 0.0
            || self.row_steps != 0.0;
        match self.algorithm {
            Algorithm::OnePass(m) => {
                if search_options {
                    return Err(format!(
                        "--blur, --view, --eye, --calm, --row-steps, --max-passes and --shimmer-weight are options of -a dbs, not of {m}"
                    ));
                }
                Ok(Mode::OnePass(OnePass {
                    method: m,
                    distance: self.distance,
                    serpentine: self.serpentine,
                    strength: self.strength,
                }))
            }
            Algorithm::Dbs => {
                if self.serpentine || self.strength != Strength::FULL || self.distance != Distance::Srgb {
                    return Err(
                        "--serpentine, --strength and --distance are options of the one-pass algorithms, not of dbs"
                            .to_string(),
                    );
                }
                if self.blur.is_some() && self.view != View::TV {
                    return Err("--blur (one blur for every channel) and --view (the eye at a distance) exclude each other".into());
                }
                if self.blur.is_some() && self.eye != Eye::Lobes {
                    return Err(
                        "--blur (one blur for every channel) and --eye csf exclude each other".into(),
                    );
                }
                Ok(Mode::Dbs(Search {
                    blur: self.blur.unwrap_or(Search::BLUR),
                    channel_blur: match self.blur {
                        Some(_) => None,
                        None => Some(self.view.opponent_sigmas()),
                    },
                    max_passes: self.max_passes,
                    shimmer_weight: self.shimmer_weight,
                    csf: (self.eye == Eye::Csf).then_some(self.view.ppd),
                    calm: self.calm,
                    row_steps: self.row_steps,
                    ..Search::default()
                }))
            }
        }
    }

    /// The one-pass method, if `-a` names one.
    pub fn method(&self) -> Option<Method> {
        match self.algorithm {
            Algorithm::OnePass(m) => Some(m),
            Algorithm::Dbs => None,
        }
    }
}

/// The options in one spelling: `-a NAME`, then each option that is not
/// its default, in the order [`Options::parse`] lists them, numbers as
/// Rust writes them (the shortest that reads back; `--view` as pixels per
/// degree). [`Options::parse`] of its words gives the same options back,
/// so two lines that say the same thing in other words (`--view tv`, the
/// options in another order) are written alike: `dither --stamp` writes
/// it, what decides a texture.
impl std::fmt::Display for Options {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let d = Options::default();
        write!(f, "-a {}", self.algorithm)?;
        if self.distance != d.distance {
            write!(f, " --distance {}", self.distance)?;
        }
        if self.serpentine {
            f.write_str(" --serpentine")?;
        }
        if self.strength != d.strength {
            write!(f, " --strength {}", self.strength.get())?;
        }
        if let Some(b) = self.blur {
            write!(f, " --blur {b}")?;
        }
        if self.view != d.view {
            write!(f, " --view {}", self.view.ppd)?;
        }
        if self.max_passes != d.max_passes {
            write!(f, " --max-passes {}", self.max_passes)?;
        }
        if self.shimmer_weight != d.shimmer_weight {
            write!(f, " --shimmer-weight {}", self.shimmer_weight)?;
        }
        if self.eye != d.eye {
            write!(f, " --eye {}", self.eye)?;
        }
        if self.calm != d.calm {
            write!(f, " --calm {}", self.calm)?;
        }
        if self.row_steps != d.row_steps {
            write!(f, " --row-steps {}", self.row_steps)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_calm_options_parse_and_belong_to_dbs() {
        let o = Options::parse(&[
            "-a",
            "dbs",
            "--eye",
            "csf",
            "--view",
            "near",
            "--calm",
            "20",
            "--row-steps",
            "0.025",
        ])
        .unwrap();
        match o.mode() {
            Ok(Mode::Dbs(s)) => {
                assert_eq!((s.csf, s.calm, s.row_steps), (Some(13.0), 20.0, 0.025));
            }
            m => panic!("{m:?}"),
        }
        // The lobes eye has no csf.
        assert!(
            matches!(Options::parse(&["-a", "dbs"]).unwrap().mode(), Ok(Mode::Dbs(s)) if s.csf.is_none())
        );
        for (line, says) in [
            (&["-a", "atkinson", "--calm", "3"][..], "options of -a dbs"),
            (&["-a", "dbs", "--eye", "sharp"][..], "lobes, csf"),
            (
                &["-a", "dbs", "--eye", "csf", "--blur", "1"][..],
                "exclude each other",
            ),
            (&["-a", "dbs", "--calm", "-1"][..], "out of range"),
            (&["-a", "dbs", "--row-steps", "11"][..], "out of range"),
        ] {
            let e = Options::parse(line).unwrap_err().1;
            assert!(e.contains(says), "{line:?}: {e}");
        }
    }

    #[test]
    fn options_are_written_in_one_spelling_that_reads_back() {
        for (line, written) in [
            ("", "-a floyd-steinberg"),
            ("-a dbs --shimmer-weight 1", "-a dbs --shimmer-weight 1"),
            ("--shimmer-weight 1 -a dbs --view tv", "-a dbs --shimmer-weight 1"),
            (
                "-a dbs --view near --eye csf --calm 20 --row-steps 0.025",
                "-a dbs --view 13 --eye csf --calm 20 --row-steps 0.025",
            ),
            (
                "-a dbs --blur 0.5 --max-passes 3",
                "-a dbs --blur 0.5 --max-passes 3",
            ),
            (
                "-a stucki --serpentine --strength 0.75 --distance oklab",
                "-a stucki --distance oklab --serpentine --strength 0.75",
            ),
            ("-a atkinson --strength 1 --distance srgb", "-a atkinson"),
        ] {
            let tokens: Vec<&str> = line.split_whitespace().collect();
            let o = Options::parse(&tokens).unwrap();
            assert_eq!(o.to_string(), written, "{line}");
            let back: Vec<String> = o.to_string().split_whitespace().map(String::from).collect();
            let back: Vec<&str> = back.iter().map(String::as_str).collect();
            assert_eq!(Options::parse(&back).unwrap(), o, "{line}");
        }
    }

    #[test]
    fn list_options_parse_and_refuse_like_the_command_line() {
        let o = Options::parse(&["-a", "dbs", "--shimmer-weight", "1"]).unwrap();
        assert_eq!(o.algorithm, Algorithm::Dbs);
        assert!(matches!(o.mode(), Ok(Mode::Dbs(s)) if s.shimmer_weight == 1.0));
        // The eye of the view, or one blur for all channels.
        let eye = |t: &[&str]| match Options::parse(t).unwrap().mode() {
            Ok(Mode::Dbs(s)) => s.channel_blur,
            _ => panic!("{t:?}"),
        };
        assert_eq!(eye(&["-a", "dbs"]), Some(View::TV.opponent_sigmas()));
        assert_eq!(
            eye(&["-a", "dbs", "--view", "far"]),
            Some(View::FAR.opponent_sigmas())
        );
        assert_eq!(eye(&["-a", "dbs", "--blur", "0.5"]), None);
        let o = Options::parse(&["-a", "stucki", "--serpentine", "--distance", "oklab"]).unwrap();
        assert!(matches!(o.mode(), Ok(Mode::OnePass(t)) if t.serpentine && t.distance == Distance::Oklab));
        for (tokens, at, needle) in [
            (&["-a", "fancy"][..], 1, "-a fancy: 'fancy' is not one of"),
            (&["--strength", "2"], 1, "--strength 2: out of range 0..1"),
            (&["--blur"], 0, "--blur needs a value"),
            (&["--frobnicate", "1"], 0, "'--frobnicate' is not a dither option"),
            (&["-a", "dbs", "--serpentine"], 0, "not of dbs"),
            (&["--shimmer-weight", "1"], 0, "options of -a dbs"),
            (&["--view", "far"], 0, "options of -a dbs"),
            (
                &["-a", "dbs", "--view", "tele"],
                3,
                "--view tele: 'tele' is not a view",
            ),
            (
                &["-a", "dbs", "--view", "far", "--blur", "1"],
                0,
                "exclude each other",
            ),
        ] {
            let (i, e) = Options::parse(tokens).unwrap_err();
            assert_eq!(i, at, "{tokens:?}");
            assert!(e.contains(needle), "{tokens:?}: {e}");
        }
    }
}
