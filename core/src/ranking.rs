//! Selection (DESIGN.md §4 stage 12): best score first, greedy non-maximum suppression of
//! near-duplicates, then the top k.
//!
//! Two grasps are duplicates when their centers are closer than `min_distance` and their
//! orientations closer than `min_angle`, with T and T·Rz(π) the same orientation (a parallel
//! gripper is symmetric under a half turn about its approach axis: [`symmetric_angle`]).

use std::collections::HashMap;

use crate::constraints::scene::Accepted;
use crate::grasp::{center_distance, symmetric_angle};
use crate::math::Real;
use crate::report::{RejectReason, Rejections};
use rayon::prelude::*;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RankingConfig {
    /// How many grasps to return (the request's `max_grasps`).
    pub max_grasps: usize,
    /// Centers closer than this (m) may be duplicates: 1 cm, half the 2 cm of the coverage
    /// metric, so that distinct returned grasps are still told apart by it.
    pub min_distance: Real,
    /// Orientations closer than this (rad) may be duplicates: 15°, half of the metric's 30°.
    pub min_angle: Real,
}

impl Default for RankingConfig {
    fn default() -> Self {
        Self {
            max_grasps: 10,
            min_distance: 0.01,
            min_angle: 15f64.to_radians(),
        }
    }
}

/// Sorts by score (ties keep the input order, so the result is a function of the input),
/// suppresses duplicates of better grasps (counted under [`RejectReason::Duplicate`]) and keeps the
/// first `max_grasps` of the rest (the others counted under [`RejectReason::BelowTopK`]).
///
/// Every grasp is compared with every better kept grasp whose center lies in a neighboring cell
/// of a grid of `min_distance` cells, so the cost is about linear in the number of grasps.
pub fn rank(
    accepted: Vec<Accepted>,
    config: &RankingConfig,
    rejections: &mut Rejections,
) -> Vec<Accepted> {
    rank_with(
        accepted,
        config,
        rejections,
        RejectReason::BelowTopK,
        |_| Some(()),
    )
    .into_iter()
    .map(|(a, ())| a)
    .collect()
}

/// [`rank`] with a further check run lazily, in rank order, on the survivors of the
/// suppression: `check` returns `None` for a grasp that must not be returned (counted under
/// `failed`), and it is not called once `max_grasps` grasps have passed, so that the check's
/// cost is paid for about `max_grasps` grasps rather than for all of them, and failing grasps
/// do not take top-k places.
pub fn rank_with<T: Send>(
    accepted: Vec<Accepted>,
    config: &RankingConfig,
    rejections: &mut Rejections,
    failed: RejectReason,
    check: impl Fn(&Accepted) -> Option<T> + Sync,
) -> Vec<(Accepted, T)> {
    suppress(accepted, config, rejections).select(config.max_grasps, rejections, failed, check)
}

/// Sorts by score (stable: equal scores stay in input order) and suppresses the duplicates of
/// better grasps, counted under [`RejectReason::Duplicate`]; [`Suppressed::select`] takes the top k.
pub fn suppress(
    mut accepted: Vec<Accepted>,
    config: &RankingConfig,
    rejections: &mut Rejections,
) -> Suppressed {
    accepted.sort_by(|a, b| b.score.total_cmp(&a.score));
    let survivors = suppress_duplicates(&accepted, config, rejections);
    Suppressed {
        accepted,
        survivors,
    }
}

/// Grasps in rank order after the suppression of duplicates.
#[derive(Debug, Clone)]
pub struct Suppressed {
    accepted: Vec<Accepted>,
    /// Indices into `accepted` of the grasps no better one duplicates, in rank order.
    survivors: Vec<usize>,
}

impl Suppressed {
    /// The first `max_grasps` survivors that pass `check`, in rank order; the failing ones are
    /// counted under `failed` and those never checked under [`RejectReason::BelowTopK`].
    ///
    /// A suppressor need not pass `check`: NMS picks the local best, the check only decides
    /// whether it is returned. The check runs on the next `max_grasps − kept` survivors at once,
    /// in parallel: exactly the grasps a one-at-a-time walk in rank order would check, so the
    /// answer is the same at any thread count.
    pub fn select<T: Send>(
        self,
        max_grasps: usize,
        rejections: &mut Rejections,
        failed: RejectReason,
        check: impl Fn(&Accepted) -> Option<T> + Sync,
    ) -> Vec<(Accepted, T)> {
        let Suppressed {
            accepted,
            survivors,
        } = self;
        let mut kept: Vec<(usize, T)> = Vec::new();
        let mut next = 0;
        while kept.len() < max_grasps && next < survivors.len() {
            let end = (next + max_grasps - kept.len()).min(survivors.len());
            let batch = &survivors[next..end];
            next = end;
            let checked: Vec<Option<T>> = batch.par_iter().map(|&i| check(&accepted[i])).collect();
            for (&i, result) in batch.iter().zip(checked) {
                match result {
                    Some(t) => kept.push((i, t)),
                    None => rejections.add(failed),
                }
            }
        }
        rejections.add_n(RejectReason::BelowTopK, survivors.len() - next);
        let mut slots: Vec<Option<Accepted>> = accepted.into_iter().map(Some).collect();
        kept.into_iter()
            .filter_map(|(i, t)| slots[i].take().map(|a| (a, t)))
            .collect()
    }
}

/// Greedy non-maximum suppression over `accepted` in rank order: the indices of the grasps that
/// no better one duplicates, in rank order (the others counted under
/// [`RejectReason::Duplicate`]).
fn suppress_duplicates(
    accepted: &[Accepted],
    config: &RankingConfig,
    rejections: &mut Rejections,
) -> Vec<usize> {
    let cell = config.min_distance.max(1e-6);
    let key = |a: &Accepted| {
        let t = a.grasp.pose.translation.vector;
        [t.x, t.y, t.z].map(|v| (v / cell).floor() as i64)
    };
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    let mut survivors = Vec::new();
    for (i, a) in accepted.iter().enumerate() {
        let k = key(a);
        let duplicate = neighbors(k).any(|c| {
            grid.get(&c).is_some_and(|members| {
                members
                    .iter()
                    .any(|&j| is_duplicate(&accepted[j], a, config))
            })
        });
        if duplicate {
            rejections.add(RejectReason::Duplicate);
            continue;
        }
        grid.entry(k).or_default().push(i);
        survivors.push(i);
    }
    survivors
}

/// Score difference below which [`prefer_low_energy`] treats two grasps as tied: 0.05 of the
/// [0, 1] score, about the spread of scores of one contact's neighboring candidates (a few mm
/// or a few degrees apart), where a score difference says little and the motion cost is a
/// better reason to choose.
pub const ENERGY_TIE_TOLERANCE: Real = 0.05;

/// Energy as a tie-breaker over a list already in ranking order (best score
/// first). The list is cut into groups from the top: a group is the first remaining item and
/// every following item whose score is within `tolerance` of that first item's score
/// (s_first − s ≤ tolerance); each group is put in ascending energy (equal energies keep the
/// score order), and the groups keep their order. So a grasp is only passed by one whose
/// score is at most `tolerance` below the group head's, never by a clearly worse one, and the
/// set of items is unchanged.
pub fn prefer_low_energy<T>(
    items: &mut [T],
    tolerance: Real,
    score: impl Fn(&T) -> Real,
    energy: impl Fn(&T) -> Real,
) {
    let mut start = 0;
    while start < items.len() {
        let head = score(&items[start]);
        let len = items[start..]
            .iter()
            .take_while(|item| head - score(item) <= tolerance)
            .count()
            .max(1);
        items[start..start + len].sort_by(|a, b| energy(a).total_cmp(&energy(b)));
        start += len;
    }
}

fn is_duplicate(a: &Accepted, b: &Accepted, config: &RankingConfig) -> bool {
    center_distance(&a.grasp.pose, &b.grasp.pose) < config.min_distance
        && symmetric_angle(&a.grasp.pose, &b.grasp.pose) < config.min_angle
}

/// The 27 cells around (and including) `k`.
fn neighbors(k: [i64; 3]) -> impl Iterator<Item = [i64; 3]> {
    (-1..=1).flat_map(move |dx| {
        (-1..=1).flat_map(move |dy| {
            (-1..=1).map(move |dz| {
                [
                    k[0].saturating_add(dx),
                    k[1].saturating_add(dy),
                    k[2].saturating_add(dz),
                ]
            })
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraints::scene::Contact;
    use crate::grasp::Grasp;
    use crate::math::{Point, Pose, Rotation, UnitVector, Vector, na};
    use crate::rng::SplitMix64;

    fn accepted(pose: Pose, score: Real) -> Accepted {
        let contact = Contact {
            point: Point::origin(),
            normal: UnitVector::new_normalize(Vector::x()),
            cone_angle: 0.0,
            points: 1,
            observed: true,
        };
        Accepted {
            grasp: Grasp {
                pose,
                width: 0.04,
                score,
            },
            friction: 0.0,
            quality: score,
            score,
            contacts: [contact; 2],
            span: (0.0, 0.0),
        }
    }

    fn pose(t: [Real; 3], r: [Real; 3]) -> Pose {
        Pose::from_parts(
            na::Translation3::new(t[0], t[1], t[2]),
            Rotation::from_euler_angles(r[0], r[1], r[2]),
        )
    }

    #[test]
    fn a_grasp_and_its_half_turn_twin_are_kept_once() {
        let a = accepted(pose([0.1, 0.0, 0.3], [0.2, 0.1, 0.4]), 0.9);
        let mut twin = a;
        twin.grasp = a.grasp.flipped();
        twin.score = 0.8;
        let mut rej = Rejections::default();
        let out = rank(vec![twin, a], &RankingConfig::default(), &mut rej);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].score, 0.9);
        assert_eq!(rej.get(RejectReason::Duplicate), 1);
    }

    #[test]
    fn grasps_apart_in_position_or_angle_are_both_kept() {
        let base = accepted(pose([0.0, 0.0, 0.3], [0.0, 0.0, 0.0]), 0.9);
        let moved = accepted(pose([0.012, 0.0, 0.3], [0.0, 0.0, 0.0]), 0.8);
        let turned = accepted(pose([0.0, 0.0, 0.3], [0.0, 0.0, 0.3]), 0.7);
        let near = accepted(pose([0.005, 0.0, 0.3], [0.0, 0.0, 0.2]), 0.6);
        let mut rej = Rejections::default();
        let out = rank(
            vec![near, turned, moved, base],
            &RankingConfig::default(),
            &mut rej,
        );
        let scores: Vec<Real> = out.iter().map(|a| a.score).collect();
        assert_eq!(scores, vec![0.9, 0.8, 0.7]);
        assert_eq!(rej.get(RejectReason::Duplicate), 1);
    }

    #[test]
    fn top_k_cuts_the_rest_and_ties_keep_the_input_order() {
        let list: Vec<Accepted> = (0..6)
            .map(|i| accepted(pose([0.05 * i as Real, 0.0, 0.0], [0.0; 3]), 0.5))
            .collect();
        let mut rej = Rejections::default();
        let config = RankingConfig {
            max_grasps: 4,
            ..RankingConfig::default()
        };
        let out = rank(list.clone(), &config, &mut rej);
        assert_eq!(out, list[..4].to_vec());
        assert_eq!(rej.get(RejectReason::BelowTopK), 2);
        assert_eq!(rej.get(RejectReason::Duplicate), 0);
    }

    #[test]
    fn failing_grasps_do_not_take_top_k_places_and_the_check_stops_at_k() {
        let list: Vec<Accepted> = (0..8)
            .map(|i| {
                accepted(
                    pose([0.05 * i as Real, 0.0, 0.0], [0.0; 3]),
                    0.9 - 0.1 * i as Real,
                )
            })
            .collect();
        let mut rej = Rejections::default();
        let config = RankingConfig {
            max_grasps: 3,
            ..RankingConfig::default()
        };
        let calls = std::sync::atomic::AtomicUsize::new(0);
        // Odd ranks fail: the best three passing are ranks 0, 2 and 4.
        let out = rank_with(list, &config, &mut rej, RejectReason::Unreachable, |a| {
            calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let rank = ((0.9 - a.score) / 0.1).round() as usize;
            rank.is_multiple_of(2).then_some(rank)
        });
        let ranks: Vec<usize> = out.iter().map(|(_, r)| *r).collect();
        assert_eq!(ranks, vec![0, 2, 4]);
        assert_eq!(calls.into_inner(), 5);
        assert_eq!(rej.get(RejectReason::Unreachable), 2);
        assert_eq!(rej.get(RejectReason::BelowTopK), 3);
    }

    #[test]
    fn energy_breaks_ties_only_within_the_tolerance() {
        // (score, energy) in ranking order. Groups at tolerance 0.05: {0.90, 0.87, 0.86},
        // {0.80, 0.78}, {0.60}.
        let mut items = vec![
            (0.90, 30.0),
            (0.87, 10.0),
            (0.86, 20.0),
            (0.80, 5.0),
            (0.78, 50.0),
            (0.60, 1.0),
        ];
        prefer_low_energy(&mut items, 0.05, |x| x.0, |x| x.1);
        assert_eq!(
            items,
            vec![
                (0.87, 10.0),
                (0.86, 20.0),
                (0.90, 30.0),
                (0.80, 5.0),
                (0.78, 50.0),
                (0.60, 1.0),
            ]
        );
        // Tolerance 0 keeps the score order (distinct scores); equal energies keep it too.
        let mut same = vec![(0.9, 1.0), (0.9, 1.0), (0.5, 0.0)];
        let before = same.clone();
        prefer_low_energy(&mut same, 0.0, |x| x.0, |x| x.1);
        assert_eq!(same, before);
        let mut distinct = vec![(0.9, 3.0), (0.8, 2.0), (0.7, 1.0)];
        let before = distinct.clone();
        prefer_low_energy(&mut distinct, 0.0, |x| x.0, |x| x.1);
        assert_eq!(distinct, before);
        // A wide tolerance sorts everything by energy.
        prefer_low_energy(&mut distinct, 1.0, |x| x.0, |x| x.1);
        assert_eq!(distinct, vec![(0.7, 1.0), (0.8, 2.0), (0.9, 3.0)]);
    }

    // Oracle: the grid must find exactly the duplicates an all-pairs greedy pass finds.
    #[test]
    fn grid_suppression_matches_all_pairs() {
        let mut rng = SplitMix64::new(8);
        let list: Vec<Accepted> = (0..400)
            .map(|_| {
                let t = [
                    0.05 * rng.uniform(),
                    0.05 * rng.uniform(),
                    0.02 * rng.uniform(),
                ];
                let r = [
                    rng.range(-0.4, 0.4),
                    rng.range(-0.4, 0.4),
                    rng.range(-3.2, 3.2),
                ];
                accepted(pose(t, r), (rng.below(20) as Real) / 20.0)
            })
            .collect();
        let config = RankingConfig {
            max_grasps: 1000,
            ..RankingConfig::default()
        };
        let mut rej = Rejections::default();
        let got = rank(list.clone(), &config, &mut rej);

        let mut sorted = list;
        sorted.sort_by(|a, b| b.score.total_cmp(&a.score));
        let mut want: Vec<Accepted> = Vec::new();
        for a in sorted {
            if !want.iter().any(|k| is_duplicate(k, &a, &config)) {
                want.push(a);
            }
        }
        assert!(rej.get(RejectReason::Duplicate) > 50);
        assert_eq!(got, want);
    }
}
