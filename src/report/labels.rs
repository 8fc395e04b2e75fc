//! Where a scatter plot's labels go: beside their markers, over no other
//! label and no marker, inside the plot. Greedy, in the order given: each
//! label tries eight places around its marker, near first, then the same
//! farther out (joined to its marker by a line); the first free one wins.
//! A label with no free place at all takes the least crowded one. Bounded:
//! [`RINGS`] rings x 8 places per label.

/// How far out a label may go: rings of places around its marker, each a
/// label's height (and 4 pixels) beyond the last.
pub const RINGS: i32 = 8;

/// A box in pixels: left, top, right, bottom (right and bottom excluded).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rect {
    /// Left edge.
    pub x0: i32,
    /// Top edge.
    pub y0: i32,
    /// Right edge (excluded).
    pub x1: i32,
    /// Bottom edge (excluded).
    pub y1: i32,
}

impl Rect {
    /// Whether the two boxes share a pixel.
    pub fn overlaps(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }

    /// Whether `self` lies inside `area`.
    pub fn inside(&self, area: &Rect) -> bool {
        self.x0 >= area.x0 && self.y0 >= area.y0 && self.x1 <= area.x1 && self.y1 <= area.y1
    }

    /// The pixels the two boxes share.
    fn shared(&self, o: &Rect) -> i64 {
        let w = (self.x1.min(o.x1) - self.x0.max(o.x0)).max(0) as i64;
        let h = (self.y1.min(o.y1) - self.y0.max(o.y0)).max(0) as i64;
        w * h
    }
}

/// A marker's box: the square around a point of radius `r`.
pub fn marker(p: (i32, i32), r: i32) -> Rect {
    Rect {
        x0: p.0 - r,
        y0: p.1 - r,
        x1: p.0 + r + 1,
        y1: p.1 + r + 1,
    }
}

/// The boxes of labels of `sizes` (width, height) for the points `at`
/// (marker radius `r`), kept clear of one another, of every box in
/// `markers` and of the edges of `area`.
pub fn place(at: &[(i32, i32)], sizes: &[(i32, i32)], r: i32, markers: &[Rect], area: &Rect) -> Vec<Rect> {
    let mut placed: Vec<Rect> = Vec::with_capacity(at.len());
    for (&(px, py), &(w, h)) in at.iter().zip(sizes) {
        let mut best: Option<(i64, Rect)> = None;
        'rings: for ring in 1..=RINGS {
            let gap = r + 3 + (ring - 1) * (h + 4);
            // Right, left, above, below, then the four corners.
            let places = [
                (px + gap, py - h / 2),
                (px - gap - w, py - h / 2),
                (px - w / 2, py - gap - h),
                (px - w / 2, py + gap),
                (px + gap, py - gap - h + h / 2),
                (px - gap - w, py - gap - h + h / 2),
                (px + gap, py + gap - h / 2),
                (px - gap - w, py + gap - h / 2),
            ];
            for (x, y) in places {
                let b = Rect {
                    x0: x,
                    y0: y,
                    x1: x + w,
                    y1: y + h,
                };
                let crowd: i64 = placed.iter().chain(markers).map(|o| b.shared(o)).sum::<i64>()
                    + if b.inside(area) { 0 } else { 1 << 30 };
                if crowd == 0 {
                    best = Some((0, b));
                    break 'rings;
                }
                if best.is_none_or(|(c, _)| crowd < c) {
                    best = Some((crowd, b));
                }
            }
        }
        placed.push(best.map(|(_, b)| b).unwrap_or(Rect {
            x0: px,
            y0: py,
            x1: px + w,
            y1: py + h,
        }));
    }
    placed
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tight cluster of points, as the one-pass algorithms make on the
    /// error-against-time plot: every label finds a free place inside.
    #[test]
    fn labels_in_a_cluster_overlap_nothing() {
        let area = Rect {
            x0: 60,
            y0: 40,
            x1: 880,
            y1: 500,
        };
        let mut rng = crate::rng::Rng::new(5);
        for _ in 0..50 {
            let at: Vec<(i32, i32)> = (0..12)
                .map(|_| (300 + rng.below(120) as i32, 200 + rng.below(80) as i32))
                .collect();
            let sizes: Vec<(i32, i32)> = (0..12).map(|_| (40 + rng.below(90) as i32, 16)).collect();
            let markers: Vec<Rect> = at.iter().map(|&p| marker(p, 5)).collect();
            let boxes = place(&at, &sizes, 5, &markers, &area);
            for (i, b) in boxes.iter().enumerate() {
                assert!(b.inside(&area), "{b:?}");
                assert!(markers.iter().all(|m| !b.overlaps(m)), "label {i} over a marker");
                assert!(
                    boxes[..i].iter().all(|o| !b.overlaps(o)),
                    "label {i} over another"
                );
            }
        }
    }

    #[test]
    fn a_label_at_the_edge_stays_inside() {
        let area = Rect {
            x0: 0,
            y0: 0,
            x1: 200,
            y1: 100,
        };
        let b = place(&[(195, 50)], &[(80, 16)], 5, &[marker((195, 50), 5)], &area);
        assert!(b[0].inside(&area) && b[0].x1 <= 190, "{:?}", b[0]);
    }
}
