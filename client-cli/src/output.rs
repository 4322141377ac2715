//! The human-readable plan report.

use std::fmt::Write;

use grasp_api::rest as dto;

fn v3(v: [f64; 3]) -> String {
    format!("({:+.3}, {:+.3}, {:+.3})", v[0], v[1], v[2])
}

/// `8.12 J / 2.41 s / (+0.12 -1.40 ...)`, or `-` when the server ran no robot check.
fn robot_column(g: &dto::Grasp) -> String {
    match (g.joints, g.energy_j, g.duration_s) {
        (Some(q), Some(e), Some(t)) => {
            let q: Vec<String> = q.iter().map(|v| format!("{v:+.2}")).collect();
            format!("{e:.2} J / {t:.2} s / ({})", q.join(" "))
        }
        _ => "-".to_owned(),
    }
}

pub fn table(r: &dto::PlanResponse) -> String {
    let mut out = String::new();
    // Writing to a String cannot fail.
    let _ = write_table(&mut out, r);
    out
}

fn write_table(out: &mut String, r: &dto::PlanResponse) -> std::fmt::Result {
    writeln!(
        out,
        "model {} {} ({} params); {} candidates, {} grasps",
        r.model.name,
        r.model.version,
        r.model.params,
        r.candidates,
        r.grasps.len()
    )?;
    let c = &r.cloud;
    writeln!(
        out,
        "cloud: {} points in, {} non-finite dropped, {} after crop, {} table inliers, {} after voxel, {} used",
        c.input_points,
        c.dropped_non_finite,
        c.after_crop,
        c.table_inliers,
        c.after_voxel,
        c.points_used
    )?;
    writeln!(
        out,
        "{:>4}  {:>6}  {:>8}  {:<26}  {:<26}  {:<26}  UR5: energy J / duration s / joints rad",
        "rank", "score", "width_mm", "position (m)", "approach", "base point (m)"
    )?;
    for (i, g) in r.grasps.iter().enumerate() {
        // The approach is the TCP frame's +z: the third column of the row-major rotation.
        let approach = [g.pose[2], g.pose[6], g.pose[10]];
        writeln!(
            out,
            "{:>4}  {:>6.3}  {:>8.1}  {:<26}  {:<26}  {:<26}  {}",
            i + 1,
            g.score,
            g.width * 1e3,
            v3(g.position),
            v3(approach),
            v3(g.base_point),
            robot_column(g)
        )?;
    }
    // Largest counts first, then by name: the same order over both transports.
    let mut rejected: Vec<_> = r.rejected.0.iter().filter(|(_, n)| *n > 0).collect();
    rejected.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let rejected: Vec<String> = rejected.iter().map(|(k, n)| format!("{k} {n}")).collect();
    writeln!(
        out,
        "rejected: {}",
        if rejected.is_empty() {
            "none".to_owned()
        } else {
            rejected.join(", ")
        }
    )?;
    let timings: Vec<String> = r
        .timings_ms
        .0
        .iter()
        .map(|(stage, ms)| format!("{stage} {ms:.1}"))
        .collect();
    let total: f64 = r.timings_ms.sum();
    writeln!(
        out,
        "timings (ms): {} (total {total:.1})",
        timings.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use grasp_api::rest::OrderedMap;

    use super::*;

    #[test]
    fn table_shows_grasps_rejections_and_timings() {
        let r = dto::PlanResponse {
            grasps: vec![dto::Grasp {
                pose: [
                    1.0, 0.0, 0.0, 0.1, 0.0, 1.0, 0.0, 0.2, 0.0, 0.0, 1.0, 0.5, 0.0, 0.0, 0.0, 1.0,
                ],
                position: [0.1, 0.2, 0.5],
                orientation_wxyz: [1.0, 0.0, 0.0, 0.0],
                width: 0.0425,
                score: 0.9,
                base_point: [0.1, 0.2, 0.465],
                joints: Some([0.1, -1.5, 1.6, -1.7, -1.57, 0.0]),
                energy_j: Some(8.125),
                duration_s: Some(2.5),
                peak_torque_nm: Some([1.0; 6]),
                trajectory: None,
                task: None,
                id: 0,
                pose_in_base: None,
                pre_grasp_approach: dto::GripperTranslation {
                    direction: [0.0, 0.0, 1.0],
                    desired_distance_m: 0.1,
                    min_distance_m: 0.045,
                },
                post_grasp_retreat: dto::GripperTranslation {
                    direction: [0.0, 0.0, -1.0],
                    desired_distance_m: 0.1,
                    min_distance_m: 0.045,
                },
                contacts: Vec::new(),
            }],
            rejected: OrderedMap(vec![
                ("too_wide".into(), 2),
                ("no_contact".into(), 5),
                ("duplicate".into(), 0),
            ]),
            candidates: 8,
            cloud: dto::CloudStats {
                input_points: 10,
                dropped_non_finite: 1,
                after_crop: 9,
                table_inliers: 3,
                after_voxel: 6,
                points_used: 6,
            },
            table: None,
            timings_ms: OrderedMap(vec![("sanitize".into(), 1.0), ("crop".into(), 2.0)]),
            model: dto::Model {
                name: "geometric".into(),
                version: "1".into(),
                params: 0,
                fallback: false,
            },
            task_frame: None,
            object_pose: None,
            registration: None,
            no_task_frame_reason: None,
            rejected_grasps: Vec::new(),
            header: None,
            base_frame_id: None,
        };
        let text = table(&r);
        assert!(
            text.contains("   1   0.900      42.5  (+0.100, +0.200, +0.500)"),
            "{text}"
        );
        assert!(text.contains("(+0.000, +0.000, +1.000)"), "{text}");
        assert!(
            text.contains("8.12 J / 2.50 s / (+0.10 -1.50 +1.60 -1.70 -1.57 +0.00)"),
            "{text}"
        );
        assert!(
            text.contains("rejected: no_contact 5, too_wide 2\n"),
            "{text}"
        );
        assert!(
            text.contains("timings (ms): sanitize 1.0, crop 2.0 (total 3.0)"),
            "{text}"
        );
    }
}
