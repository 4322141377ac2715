//! The finger stepping shared by the shape and the cloud variants of the closing simulation, so
//! that both quantize the motion identically (DESIGN.md §7: 1 mm steps).

use crate::eval::verdict::ClosingOutcome;
use crate::math::Real;
use crate::scene::{Label, Obstacle};

/// The two fingers, in the order of [`GripperGeometry::parts`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// At x = −w/2; advances towards +x.
    Left,
    /// At x = +w/2; advances towards −x.
    Right,
}

impl Side {
    pub const BOTH: [Side; 2] = [Side::Left, Side::Right];

    pub fn index(self) -> usize {
        match self {
            Side::Left => 0,
            Side::Right => 1,
        }
    }

    /// Direction of travel along the TCP x axis.
    pub fn advance(self) -> Real {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// What a finger meets at a position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Touch {
    Free,
    /// It touches one object (`None`: an unlabeled cloud).
    Object(Option<Label>),
    Collision(Option<Obstacle>),
}

/// Where both pads stopped: pad x (TCP frame) and the object each touches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Locked {
    pub pad_x: [Real; 2],
    pub objects: [Option<Label>; 2],
}

/// The most steps a closing from `half_open` can take: each finger can travel at most the full
/// opening before it meets the other pad. Also what a request's work budget counts.
pub fn max_steps(half_open: Real, step: Real) -> usize {
    (2.0 * half_open / step).ceil() as usize + 1
}

/// The closing loop shared by the shape and the cloud variants, so that both quantize the motion
/// identically. `touch(side, pad_x)` says what the finger with its pad at `pad_x` (TCP frame)
/// meets. Returns the locked pads, or the outcome that ended the closing.
pub fn close_fingers(
    half_open: Real,
    step: Real,
    mut touch: impl FnMut(Side, Real) -> Touch,
) -> Result<Locked, ClosingOutcome> {
    let mut pad = [-half_open, half_open];
    let mut locked: [Option<Option<Label>>; 2] = [None, None];
    for _ in 0..max_steps(half_open, step) {
        if locked.iter().all(Option::is_some) {
            break;
        }
        let mut next = pad;
        for side in Side::BOTH {
            if locked[side.index()].is_none() {
                next[side.index()] += side.advance() * step;
            }
        }
        // The pads must not pass each other: the last move ends where they meet (the midpoint
        // when both move, the stopped pad otherwise).
        let met = next[0] >= next[1];
        if met {
            let meet = match locked {
                [None, None] => 0.5 * (pad[0] + pad[1]),
                [Some(_), _] => pad[0],
                [_, Some(_)] => pad[1],
            };
            next = [meet, meet];
            for side in Side::BOTH {
                if locked[side.index()].is_some() {
                    next[side.index()] = pad[side.index()];
                }
            }
        }
        for side in Side::BOTH {
            let i = side.index();
            if locked[i].is_some() {
                continue;
            }
            match touch(side, next[i]) {
                Touch::Free => pad[i] = next[i],
                Touch::Object(label) => locked[i] = Some(label),
                Touch::Collision(hit) => return Err(ClosingOutcome::Collision(hit)),
            }
        }
        if met && locked.iter().any(Option::is_none) {
            return Err(ClosingOutcome::NoContact);
        }
    }
    match locked {
        [Some(a), Some(b)] => Ok(Locked {
            pad_x: pad,
            objects: [a, b],
        }),
        _ => Err(ClosingOutcome::NoContact),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    #[test]
    fn the_closing_loop_stops_within_one_step_of_an_interval() {
        // A 1-D object [a, b] on the closing axis; fingers are boxes of thickness t.
        let (half, step, t) = (0.0425, 0.001, 0.01);
        let mut rng = SplitMix64::new(1);
        for _ in 0..500 {
            let a = rng.range(-0.04, 0.04);
            let b = (a + rng.range(0.0005, 0.03)).min(0.042);
            let touch = |side: Side, x: Real| {
                let (lo, hi) = match side {
                    Side::Left => (x - t, x),
                    Side::Right => (x, x + t),
                };
                if lo <= b && hi >= a {
                    Touch::Object(Some(1))
                } else {
                    Touch::Free
                }
            };
            let locked = close_fingers(half, step, touch).unwrap();
            let [l, r] = locked.pad_x;
            assert!(l < a && a - l <= step + 1e-12, "left {l} vs {a}");
            assert!(r > b && r - b <= step + 1e-12, "right {r} vs {b}");
        }
        assert_eq!(
            close_fingers(half, step, |_, _| Touch::Free),
            Err(ClosingOutcome::NoContact)
        );
    }
}
