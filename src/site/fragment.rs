//! The page's URL fragment: what it shows, for links and for tests.
//!
//! `#pos=X,Y&theta=T&keys=F6 L3&scale=N&engine=NAME&map&still&bare`, every
//! part optional, in any order:
//! - `pos=X,Y` (squares, as `preview --pos`) and `theta=T` (0..63): the
//!   pose; what is not given is the world's start.
//! - `keys=SCRIPT`: `walk`'s joystick script played from that pose; the
//!   page shows the pose after every input, with `Animate` at the frame
//!   after the last (what `walk --keys "SCRIPT W"` shows last).
//! - `scale=N` (1..8), `engine=NAME` (as `preview --engine`).
//! - `map`: the map from above beside the frame (as `walk --minimap`).
//! - `still`: the clock stands: no `Animate`, no joystick, until the
//!   fragment changes (a still picture, for embedding and for tests).
//! - `bare`: only the frame, at the page's top-left corner.
//!
//! The page decodes the fragment's `%` escapes before it comes here.

use crate::fixed::Fx;
use crate::raycast::Engine;
use crate::walk::{Input, parse_keys};
use std::path::Path;

/// The largest `scale=`: as `preview --scale`.
pub const MAX_SCALE: u32 = 8;

/// What a fragment asks for.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Fragment {
    /// `pos=X,Y`, in 8.8.
    pub pos: Option<(Fx, Fx)>,
    /// `theta=T`.
    pub theta: Option<u8>,
    /// `keys=SCRIPT`, the inputs.
    pub keys: Option<Vec<Input>>,
    /// `scale=N`.
    pub scale: Option<u32>,
    /// `engine=NAME`.
    pub engine: Option<Engine>,
    /// `map`.
    pub map: bool,
    /// `still`.
    pub still: bool,
    /// `bare`.
    pub bare: bool,
}

const PARTS: &str = "pos, theta, keys, scale, engine, map, still, bare";

/// Parses a fragment (without its `#`, `%` escapes decoded). The error is
/// one line naming the part.
pub fn parse(fragment: &str) -> Result<Fragment, String> {
    let mut f = Fragment::default();
    let mut seen: Vec<&str> = Vec::new();
    for part in fragment.split('&').filter(|p| !p.is_empty()) {
        let (name, value) = match part.split_once('=') {
            Some((n, v)) => (n, Some(v)),
            None => (part, None),
        };
        if seen.contains(&name) {
            return Err(format!("'{name}' is given twice"));
        }
        seen.push(name);
        let needs = || value.ok_or_else(|| format!("'{name}' needs a value ({name}=...)"));
        let flag = |v: Option<&str>| match v {
            None => Ok(true),
            Some(_) => Err(format!("'{part}': '{name}' takes no value")),
        };
        match name {
            "pos" => f.pos = Some(position(needs()?).map_err(|e| format!("'{part}': {e}"))?),
            "theta" => {
                let v = needs()?;
                let t = v
                    .trim()
                    .parse::<u8>()
                    .ok()
                    .filter(|&t| t < 64)
                    .ok_or_else(|| format!("'{part}': theta is not a whole number 0..63"))?;
                f.theta = Some(t);
            }
            "keys" => {
                let v = needs()?;
                f.keys = Some(parse_keys(Path::new("keys"), v).map_err(|e| e.to_string())?);
            }
            "scale" => {
                let v = needs()?;
                let s = v
                    .trim()
                    .parse::<u32>()
                    .ok()
                    .filter(|s| (1..=MAX_SCALE).contains(s))
                    .ok_or_else(|| format!("'{part}': the scale is not a whole number 1..{MAX_SCALE}"))?;
                f.scale = Some(s);
            }
            "engine" => {
                let v = needs()?;
                f.engine = Some(crate::named::parse(v.trim()).map_err(|e| format!("'{part}': {e}"))?);
            }
            "map" => f.map = flag(value)?,
            "still" => f.still = flag(value)?,
            "bare" => f.bare = flag(value)?,
            _ => return Err(format!("'{name}' is not one of {PARTS}")),
        }
    }
    Ok(f)
}

/// `X,Y` in squares, each within the 8.8 range a position has (0..256).
fn position(s: &str) -> Result<(Fx, Fx), String> {
    let (x, y) = s
        .split_once(',')
        .ok_or_else(|| "the position is not X,Y".to_string())?;
    let one = |v: &str| -> Result<Fx, String> {
        let v: f64 = v
            .trim()
            .parse()
            .map_err(|_| format!("'{}' is not a number", v.trim()))?;
        if !(0.0..256.0).contains(&v) {
            return Err(format!("{v} is outside the map's 0..256 squares"));
        }
        Ok(Fx::from_f64(v))
    };
    Ok((one(x)?, one(y)?))
}

/// The fragment that shows `pose` after the `keys` (none: the pose alone),
/// with the view's `scale` and `engine`: a link to what the page shows.
pub fn link(pose: (Fx, Fx, u8), keys: Option<&str>, scale: u32, engine: Engine) -> String {
    let (x, y, theta) = pose;
    let mut s = format!("pos={},{}&theta={theta}", x.to_f64(), y.to_f64());
    if let Some(k) = keys {
        s.push_str("&keys=");
        s.push_str(k);
    }
    s.push_str(&format!("&scale={scale}&engine={engine}"));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_part_reads() {
        let f = parse("pos=2.5,3.5&theta=16&keys=F6 L3&scale=2&engine=robust&map&still&bare").unwrap();
        assert_eq!(f.pos, Some((Fx(640), Fx(896))));
        assert_eq!(f.theta, Some(16));
        assert_eq!(f.keys.as_ref().map(Vec::len), Some(9));
        assert_eq!((f.scale, f.engine), (Some(2), Some(Engine::Robust)));
        assert!(f.map && f.still && f.bare);
        assert_eq!(parse("").unwrap(), Fragment::default());
        assert!(parse("&&bare&").unwrap().bare);
    }

    #[test]
    fn bad_fragments_say_what_is_wrong() {
        for (text, needle) in [
            ("pos=2.5", "'pos=2.5': the position is not X,Y"),
            ("pos=a,1", "'a' is not a number"),
            ("pos=300,1", "outside the map"),
            ("theta=64", "'theta=64': theta is not a whole number 0..63"),
            ("theta", "'theta' needs a value"),
            ("keys=F2 X3", "keys:1:4: 'X3': unknown key 'X'"),
            ("scale=9", "the scale is not a whole number 1..8"),
            ("engine=fast", "'engine=fast': 'fast' is not one of fixed"),
            ("bare=1", "'bare' takes no value"),
            ("zoom=2", "'zoom' is not one of pos, theta"),
            ("scale=2&scale=3", "'scale' is given twice"),
        ] {
            let e = parse(text).unwrap_err();
            assert!(e.contains(needle), "{text}: {e}");
            assert!(!e.contains('\n'), "{e}");
        }
    }

    #[test]
    fn a_link_reads_back() {
        let l = link((Fx(640), Fx(1011), 7), Some("F3 L2"), 3, Engine::Exact);
        let f = parse(&l).unwrap();
        assert_eq!(
            (f.pos, f.theta, f.scale, f.engine),
            (Some((Fx(640), Fx(1011))), Some(7), Some(3), Some(Engine::Exact))
        );
        assert_eq!(f.keys.map(|k| k.len()), Some(5));
    }
}
