//! The texture list's `animate VALUE=T1,T2,.../N` line: `Animate()` of the
//! seed's main loop (§5.3.3) cycles a map value's key entries through
//! textures. The list says what cycles; [`crate::walk::animate`] applies it.

use crate::c64::{MAX_TEXTURE, MIN_TEXTURE};
use crate::map::KEY_ENTRIES;

/// `Animate()`: a map value whose key entries (x and y side alike) step
/// through a cycle of textures, one step every `every` frames. The seed
/// reserves value 127 ("animated texture", appendix A.3).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Animation {
    /// The map value, 1..127.
    pub value: u8,
    /// The textures of the cycle, in order.
    pub textures: Vec<u8>,
    /// Frames each texture is shown.
    pub every: u32,
}

impl Animation {
    /// Parses `VALUE=T1,T2,...[/EVERY]` (EVERY defaults to 1), e.g.
    /// `127=48,49,50,51/4`.
    pub fn parse(s: &str) -> std::result::Result<Animation, String> {
        let (value, rest) = s
            .split_once('=')
            .ok_or_else(|| format!("'{s}' is not VALUE=T1,T2,.../EVERY"))?;
        let value = value
            .trim()
            .parse::<u8>()
            .ok()
            .filter(|v| (1..KEY_ENTRIES as u8).contains(v))
            .ok_or_else(|| format!("map value '{}' is not 1..127", value.trim()))?;
        let (list, every) = match rest.split_once('/') {
            Some((l, e)) => {
                let e = e
                    .trim()
                    .parse::<u32>()
                    .ok()
                    .filter(|e| (1..=10_000).contains(e))
                    .ok_or_else(|| format!("frames per step '{}' is not 1..10000", e.trim()))?;
                (l, e)
            }
            None => (rest, 1),
        };
        let mut textures = Vec::new();
        for t in list.split(',') {
            let n = t
                .trim()
                .parse::<u8>()
                .ok()
                .filter(|n| (MIN_TEXTURE..=MAX_TEXTURE).contains(n))
                .ok_or_else(|| {
                    format!(
                        "texture '{}' is not a number {MIN_TEXTURE}..{MAX_TEXTURE}",
                        t.trim()
                    )
                })?;
            textures.push(n);
        }
        Ok(Animation {
            value,
            textures,
            every,
        })
    }

    /// The texture shown at `frame`: step `frame / every` of the cycle.
    pub fn texture_at(&self, frame: usize) -> u8 {
        self.textures[(frame / self.every as usize) % self.textures.len()]
    }
}

impl std::fmt::Display for Animation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let t: Vec<String> = self.textures.iter().map(u8::to_string).collect();
        write!(f, "{}={}/{}", self.value, t.join(","), self.every)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn animations_cycle_every_n_frames() {
        let a = Animation::parse("127=48,49,50,51/4").unwrap();
        assert_eq!((a.value, a.every), (127, 4));
        let shown: Vec<u8> = (0..18).map(|f| a.texture_at(f)).collect();
        assert_eq!(
            shown,
            [
                48, 48, 48, 48, 49, 49, 49, 49, 50, 50, 50, 50, 51, 51, 51, 51, 48, 48
            ]
        );
        assert_eq!(Animation::parse("5=7").unwrap().every, 1);
        assert_eq!(a.to_string(), "127=48,49,50,51/4");
        for (s, needle) in [
            ("127", "not VALUE=T1"),
            ("0=1", "map value '0' is not 1..127"),
            ("128=1", "map value '128'"),
            ("127=1,0", "texture '0' is not a number 1..236"),
            ("127=1/0", "frames per step '0'"),
        ] {
            let e = Animation::parse(s).unwrap_err();
            assert!(e.contains(needle), "{e}");
        }
    }
}
