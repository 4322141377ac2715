//! ICP fine registration (the paper's Stage 2: eqs. 2.10–2.11, pseudocode lines 17–28; Besl &
//! McKay 1992). Each iteration pairs every transformed model point with its nearest scene point
//! (pairs farther than the maximum correspondence distance are dropped), stops when the error
//! changes by less than ε, and otherwise composes the closed-form step ΔT ∘ T (line 26).
//! Point-to-plane (Chen & Medioni 1992, linearized as in Low 2004) is an option.

use super::kabsch::rigid_transform;
use crate::cloud::PointCloud;
use crate::cloud::index::PointIndex;
use crate::error::{Error, Result};
use crate::math::{Point, Pose, Real, Rotation, Vector, na};

/// The error each step minimizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IcpMethod {
    /// Σ ‖y − (R z + t)‖², solved by SVD (eq. 2.11): the paper's choice.
    PointToPoint,
    /// Σ ((R z + t − y)·n_y)², linearized for small angles; needs scene normals. Converges in
    /// fewer iterations on smooth surfaces because points may slide along them.
    PointToPlane,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcpConfig {
    /// K of pseudocode line 17.
    pub max_iterations: usize,
    /// ε of line 23, on E = the mean squared correspondence distance (m²). The pseudocode's E is
    /// the sum (eq. 2.10); the mean makes ε independent of the number of points.
    pub convergence: Real,
    /// Correspondences farther apart than this (m) are dropped, and fitness counts the model
    /// points within it.
    pub max_correspondence_distance: Real,
    pub method: IcpMethod,
    /// When set, a pair also needs (R·n_model)·n_scene ≥ this cosine (normal compatibility,
    /// Pulli 1999): 0 drops the pairs between the model's far side and the visible surface,
    /// which a partial view otherwise matches when the gate is wider than the object's
    /// thickness. Needs model and scene normals. Off in the paper's plain ICP.
    pub normal_gate: Option<Real>,
    /// The camera position in the scene frame. When set, model points whose posed normal faces
    /// away from it are left out of the pairing and of the fitness (back-face culling, as in
    /// visibility-aware ICP for single views): a partial view shows only the camera-facing half of
    /// the object, and within the gate of a thin part (the 16 mm lever bar) the hidden back
    /// side otherwise pairs with the front surface and drags the pose towards the camera (on the
    /// registration benchmark's normal-noise door lever views: 7–8 mm of translation error at
    /// ~1° of rotation error). Needs model normals.
    pub viewpoint: Option<Point>,
}

impl Default for IcpConfig {
    fn default() -> Self {
        Self {
            max_iterations: 50,
            // (30 µm)²: far below the 1–3 mm depth noise of the sensor model (DESIGN.md §8), so the
            // last steps change the pose by less than the noise can resolve.
            convergence: 1e-9,
            max_correspondence_distance: 0.01,
            method: IcpMethod::PointToPoint,
            normal_gate: None,
            viewpoint: None,
        }
    }
}

impl IcpConfig {
    pub fn validate(&self) -> Result<()> {
        if self.max_iterations == 0
            || !(self.convergence.is_finite() && self.convergence >= 0.0)
            || !(self.max_correspondence_distance.is_finite()
                && self.max_correspondence_distance > 0.0)
        {
            return Err(Error::invalid(
                "icp",
                format!(
                    "max_iterations ({}) and max_correspondence_distance ({}) must be positive, \
                     convergence ({}) non-negative",
                    self.max_iterations, self.max_correspondence_distance, self.convergence
                ),
            ));
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcpResult {
    /// Maps model coordinates into the scene.
    pub pose: Pose,
    /// Fraction of model points with a scene point within the maximum correspondence distance;
    /// with a viewpoint, of the model points facing it.
    pub fitness: Real,
    /// Root mean square distance of those correspondences (m); 0 when there are none.
    pub rmse: Real,
    /// Steps ΔT applied.
    pub iterations: usize,
    /// True when |E − E_prev| < ε stopped the loop (not K, nor running out of correspondences).
    pub converged: bool,
}

/// The scene side of ICP: points, optional normals and their k-d tree, built once and reused
/// for every hypothesis.
#[derive(Debug)]
pub struct IcpTarget<'a> {
    points: &'a [Point],
    normals: Option<&'a [Vector]>,
    index: PointIndex,
}

impl<'a> IcpTarget<'a> {
    pub fn new(scene: &'a PointCloud) -> Self {
        let index = PointIndex::new(scene.points()).expect("a PointCloud is never empty");
        Self {
            points: scene.points(),
            normals: scene.normals(),
            index,
        }
    }
}

struct Correspondences {
    model: Vec<Point>,
    scene: Vec<usize>,
    /// Mean squared distance.
    mse: Real,
    /// Model points considered (all, or those facing the viewpoint).
    considered: usize,
}

/// Which model points take part: the gates of [`IcpConfig`] with their normals resolved.
#[derive(Clone, Copy)]
struct Gates<'a> {
    max_d2: Real,
    /// (cosine, scene normals): see [`IcpConfig::normal_gate`].
    normal: Option<(Real, &'a [Vector])>,
    viewpoint: Option<Point>,
    /// Model normals, present whenever one of the two gates above is set.
    model_normals: Option<&'a [Vector]>,
}

fn correspond(
    source: &[Point],
    target: &IcpTarget<'_>,
    pose: &Pose,
    gates: &Gates<'_>,
) -> Correspondences {
    let mut c = Correspondences {
        model: Vec::with_capacity(source.len()),
        scene: Vec::with_capacity(source.len()),
        mse: 0.0,
        considered: 0,
    };
    let mut sum = 0.0;
    for (k, p) in source.iter().enumerate() {
        let q = pose * p;
        let n = gates.model_normals.map(|n| pose * n[k]);
        // Culled before the k-d tree query: about half of a closed model, and the query is
        // the cost of the whole loop.
        if let (Some(eye), Some(n)) = (gates.viewpoint, n)
            && n.dot(&(q - eye)) >= 0.0
        {
            continue;
        }
        c.considered += 1;
        let nn = target.index.nearest_one(&q);
        if nn.distance_squared > gates.max_d2 {
            continue;
        }
        let compatible = match (gates.normal, n) {
            (Some((cos, scene_n)), Some(n)) => n.dot(&scene_n[nn.index]) >= cos,
            _ => true,
        };
        if compatible {
            c.model.push(q);
            c.scene.push(nn.index);
            sum += nn.distance_squared;
        }
    }
    if !c.model.is_empty() {
        c.mse = sum / c.model.len() as Real;
    }
    c
}

/// Refines `init` (T_coarse of pseudocode line 14 or 16) by ICP of `source` (model points,
/// with their normals for the optional normal gate) against `target`.
pub fn icp(
    source: &[Point],
    source_normals: Option<&[Vector]>,
    target: &IcpTarget<'_>,
    init: &Pose,
    config: &IcpConfig,
) -> Result<IcpResult> {
    config.validate()?;
    if source.len() < 3 {
        return Err(Error::invalid(
            "model_cloud",
            format!("ICP needs at least 3 model points, got {}", source.len()),
        ));
    }
    let normals =
        match config.method {
            IcpMethod::PointToPoint => None,
            IcpMethod::PointToPlane => Some(target.normals.ok_or_else(|| {
                Error::invalid("cloud", "point-to-plane ICP needs scene normals")
            })?),
        };
    let model_normals = source_normals.filter(|n| n.len() == source.len());
    let normal = match config.normal_gate {
        None => None,
        Some(cos) => match (model_normals, target.normals) {
            (Some(_), Some(s)) => Some((cos, s)),
            _ => {
                return Err(Error::invalid(
                    "icp.normal_gate",
                    "needs one normal per model point and scene normals",
                ));
            }
        },
    };
    if config.viewpoint.is_some() && model_normals.is_none() {
        return Err(Error::invalid(
            "icp.viewpoint",
            "visibility culling needs one normal per model point",
        ));
    }
    let gates = Gates {
        max_d2: config.max_correspondence_distance.powi(2),
        normal,
        viewpoint: config.viewpoint,
        model_normals: (normal.is_some() || config.viewpoint.is_some())
            .then_some(model_normals)
            .flatten(),
    };
    let mut pose = *init;
    let mut previous = Real::INFINITY;
    let mut iterations = 0;
    let mut converged = false;
    let mut current = correspond(source, target, &pose, &gates);
    for _ in 0..config.max_iterations {
        if current.model.len() < 3 {
            break;
        }
        if (current.mse - previous).abs() < config.convergence {
            converged = true;
            break;
        }
        let step = match normals {
            None => {
                let scene: Vec<Point> = current.scene.iter().map(|&i| target.points[i]).collect();
                rigid_transform(&current.model, &scene)
            }
            Some(n) => point_to_plane_step(&current, target.points, n),
        };
        let Some(step) = step else {
            break;
        };
        pose = step * pose;
        iterations += 1;
        previous = current.mse;
        current = correspond(source, target, &pose, &gates);
    }
    Ok(IcpResult {
        pose,
        fitness: current.model.len() as Real / current.considered.max(1) as Real,
        rmse: current.mse.sqrt(),
        iterations,
        converged,
    })
}

/// One linearized point-to-plane step: with R ≈ I + [ω]ₓ the residual of a pair is
/// (p − q)·n + ω·(p × n) + t·n; the normal equations of the 6 unknowns (ω, t) are solved by
/// Cholesky. `None` when they are singular (e.g. all correspondences on one plane).
fn point_to_plane_step(c: &Correspondences, points: &[Point], normals: &[Vector]) -> Option<Pose> {
    let mut ata = na::Matrix6::<Real>::zeros();
    let mut atb = na::Vector6::<Real>::zeros();
    for (p, &j) in c.model.iter().zip(&c.scene) {
        let (q, n) = (points[j], normals[j]);
        let cross = p.coords.cross(&n);
        let row = na::Vector6::new(cross.x, cross.y, cross.z, n.x, n.y, n.z);
        let r = (p - q).dot(&n);
        ata += row * row.transpose();
        atb -= row * r;
    }
    let x = ata.cholesky()?.solve(&atb);
    if !x.iter().all(|v| v.is_finite()) {
        return None;
    }
    let rotation = Rotation::from_scaled_axis(Vector::new(x[0], x[1], x[2]));
    Some(Pose::from_parts(
        na::Translation3::new(x[3], x[4], x[5]),
        rotation,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use crate::testing;

    fn perturbation(degrees: Real, meters: Real, rng: &mut SplitMix64) -> Pose {
        Pose::from_parts(
            na::Translation3::from(rng.unit_vector() * meters),
            Rotation::from_scaled_axis(rng.unit_vector() * degrees.to_radians()),
        )
    }

    // Pseudocode Stage 2 alone: from a 15° / 3 cm error on a noisy partial view. The thin lever
    // (16 mm bar) with point-to-point steps (the paper's), the box with both methods.
    #[test]
    fn converges_from_15_degrees_and_3_cm_on_a_noisy_partial_view() {
        type Surface = fn(u64) -> PointCloud;
        let lever: Surface = |s| testing::lever_cloud(3000, s);
        let boxy: Surface = |s| testing::box_cloud([0.1, 0.07, 0.05], 3000, s);
        let cases = [
            ("lever", lever, IcpMethod::PointToPoint, None),
            ("box", boxy, IcpMethod::PointToPoint, None),
            ("box", boxy, IcpMethod::PointToPlane, None),
        ];
        let mut rates = Vec::new();
        for (name, surface, method, normal_gate) in cases {
            let mut successes = 0;
            let model = surface(1);
            for seed in 0..10 {
                let mut rng = SplitMix64::new(100 + seed);
                let truth = testing::random_pose(&mut rng);
                let scene = testing::view(&surface(500 + seed), &truth, 0.001, &mut rng);
                // Right-multiplied: a turn about the object's own origin, not the camera's.
                let init = truth * perturbation(15.0, 0.03, &mut rng);
                let config = IcpConfig {
                    max_correspondence_distance: 0.05,
                    max_iterations: 100,
                    method,
                    normal_gate,
                    ..IcpConfig::default()
                };
                let target = IcpTarget::new(&scene);
                // Coarse then fine, as `register` does: the wide gate pulls the model in, the
                // narrow one drops the far side of the model, which has no twin in the view.
                let coarse = icp(model.points(), model.normals(), &target, &init, &config).unwrap();
                let fine_config = IcpConfig {
                    max_correspondence_distance: 0.005,
                    ..config
                };
                let fine = icp(
                    model.points(),
                    model.normals(),
                    &target,
                    &coarse.pose,
                    &fine_config,
                )
                .unwrap();
                let (rot, trans) = testing::pose_error(&fine.pose, &truth);
                if rot < 2f64.to_radians() && trans < 0.005 {
                    successes += 1;
                    assert!(fine.rmse < 0.003, "{fine:?}");
                }
            }
            eprintln!("icp {name} {method:?} gate {normal_gate:?}: {successes}/10 from 15° / 3 cm");
            rates.push(successes);
        }
        // The lever (the task object) must converge. On the box a 3 cm shift is more than half
        // its 5 cm edge, and views that show one face leave the slide along it unconstrained:
        // measured 5/10 point-to-point (with or without the normal gate), 8/10 point-to-plane;
        // the floor of 4 guards against regressions only. `register` starts ICP from PPF poses, far closer than this.
        assert!(rates[0] >= 9 && rates[1] >= 4 && rates[2] >= 4, "{rates:?}");
    }

    #[test]
    fn exact_copy_converges_to_the_truth_with_full_fitness() {
        let mut rng = SplitMix64::new(5);
        let model = testing::box_cloud([0.1, 0.07, 0.05], 1500, 3);
        let truth = testing::random_pose(&mut rng);
        let (points, normals) = model.clone().into_parts();
        let moved: Vec<Point> = points.iter().map(|p| truth * p).collect();
        let moved_normals: Vec<Vector> = normals.unwrap().iter().map(|n| truth * n).collect();
        let scene = PointCloud::new(moved)
            .unwrap()
            .with_normals(moved_normals)
            .unwrap();
        let target = IcpTarget::new(&scene);
        let init = truth * perturbation(5.0, 0.005, &mut rng);
        let r = icp(model.points(), None, &target, &init, &IcpConfig::default()).unwrap();
        let (rot, trans) = testing::pose_error(&r.pose, &truth);
        assert!(r.converged && r.fitness == 1.0, "{r:?}");
        assert!(rot < 1e-4 && trans < 1e-5, "{rot} {trans}");
    }

    #[test]
    fn point_to_plane_needs_scene_normals_and_bad_configs_are_refused() {
        let scene = PointCloud::new(vec![
            Point::origin(),
            Point::new(1.0, 0.0, 0.0),
            Point::new(0.0, 1.0, 0.0),
        ])
        .unwrap();
        let target = IcpTarget::new(&scene);
        let config = IcpConfig {
            method: IcpMethod::PointToPlane,
            ..IcpConfig::default()
        };
        let err = icp(scene.points(), None, &target, &Pose::identity(), &config).unwrap_err();
        assert!(err.to_string().contains("normals"), "{err}");
        let bad = IcpConfig {
            max_correspondence_distance: -1.0,
            ..IcpConfig::default()
        };
        assert!(icp(scene.points(), None, &target, &Pose::identity(), &bad).is_err());
    }
}
