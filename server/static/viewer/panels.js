// The page's HTML panels: the grasp list, the rejection toggles, the task summary and the stage
// timings chart. Every value from the server goes in as text, never as markup.

import { cssColor, reasonColor, scoreColor } from "/viewer/scene.js";

function element(tag, { text, className, style } = {}, children = []) {
  const e = document.createElement(tag);
  if (text !== undefined) e.textContent = text;
  if (className) e.className = className;
  if (style) Object.assign(e.style, style);
  for (const child of children) e.append(child);
  return e;
}

const fixed = (value, digits) => (Number.isFinite(value) ? value.toFixed(digits) : "–");

function swatch(color) {
  return element("span", { className: "swatch", style: { background: cssColor(color) } });
}

/** A short account of how a grasp meets the task (eq. 2.13 of the planner's paper). */
export function taskText(task) {
  if (!task) return "–";
  return (
    `${fixed(task.force_angle_deg, 1)}° · lever ${fixed(task.lever_arm_m, 3)} m · ` +
    `τ ${fixed(task.torque_nm, 2)} N·m · feasibility ${fixed(task.feasibility, 2)}`
  );
}

/**
 * The grasp table: one row per grasp with its score, width, friction (the exact μ force closure
 * needs, from /evaluate), energy, duration, joints and task assessment.
 */
export function renderGraspList(body, grasps, verdicts, selected, onSelect) {
  body.replaceChildren(
    ...grasps.map((g, i) => {
      const verdict = verdicts?.[i];
      let friction = "–";
      if (verdict) {
        friction = Number.isFinite(verdict.min_mu) ? verdict.min_mu.toFixed(2) : verdict.reason;
      }
      const joints = Array.isArray(g.joints) ? g.joints.map((j) => j.toFixed(2)).join(" ") : "–";
      const row = element("tr", { className: i === selected ? "selected grasp-row" : "grasp-row" }, [
        element("td", {}, [swatch(scoreColor(g.score)), document.createTextNode(String(i + 1))]),
        element("td", { text: fixed(g.score, 3) }),
        element("td", { text: fixed(g.width * 1000, 1) }),
        element("td", { text: friction }),
        element("td", { text: fixed(g.energy_j, 1) }),
        element("td", { text: fixed(g.duration_s, 2) }),
        element("td", { text: joints }),
        element("td", { text: taskText(g.task) }),
      ]);
      row.dataset.index = String(i);
      row.addEventListener("click", () => onSelect(i));
      return row;
    }),
  );
  body.querySelector("tr.selected")?.scrollIntoView({ block: "nearest" });
}

/** One toggle per rejection reason that rejected anything, each with its colour and counts. */
export function renderRejections(container, response, shown, onToggle) {
  if (!response) {
    container.textContent = "no plan yet";
    return;
  }
  const reasons = Object.keys(response.rejected ?? {});
  const returned = {};
  for (const r of response.rejected_grasps ?? []) returned[r.reason] = (returned[r.reason] ?? 0) + 1;
  const rows = reasons
    .map((reason, index) => ({ reason, index, count: response.rejected[reason] }))
    .filter(({ count }) => count > 0)
    .map(({ reason, index, count }) => {
      const box = element("input");
      box.type = "checkbox";
      box.checked = shown.has(reason);
      box.dataset.reason = reason;
      box.disabled = !returned[reason];
      box.addEventListener("change", () => onToggle(reason, box.checked));
      const label = element("label", { className: "reason" }, [
        box,
        swatch(reasonColor(index)),
        element("span", { text: reason }),
        element("span", {
          className: "count",
          text: returned[reason] ? `${returned[reason]} of ${count} drawn` : `${count}, none returned`,
        }),
      ]);
      return label;
    });
  const header = element("div", {
    text: `${response.candidates} candidates, ${response.grasps.length} returned`,
  });
  container.replaceChildren(header, ...rows);
  if (rows.length === 0) container.append(element("div", { text: "no candidate was rejected" }));
}

/** Horizontal bars of milliseconds per stage, one chart per endpoint called. */
export function renderTimings(container, charts) {
  const present = charts.filter((c) => c.timings && Object.keys(c.timings).length);
  if (present.length === 0) {
    container.textContent = "nothing timed yet";
    return;
  }
  const longest = Math.max(...present.flatMap((c) => Object.values(c.timings)), 1e-9);
  container.replaceChildren(
    ...present.flatMap(({ title, timings }) => {
      const total = Object.values(timings).reduce((a, b) => a + b, 0);
      return [
        element("div", { className: "chart-title", text: `${title} (${total.toFixed(1)} ms)` }),
        ...Object.entries(timings).map(([stage, ms]) =>
          element("div", { className: "bar-row" }, [
            element("span", { className: "bar-label", text: stage }),
            element("div", { className: "bar", style: { width: `${(100 * ms) / longest}%` } }),
            element("span", { className: "bar-ms", text: `${ms.toFixed(1)} ms` }),
          ]),
        ),
      ];
    }),
  );
}

/** The task frame, the registration and why a frame could not be placed. */
export function renderTask(container, plan, registered) {
  const lines = [];
  if (plan?.task_frame) {
    const f = plan.task_frame;
    lines.push(`task frame (${f.source}) at [${f.origin.map((c) => c.toFixed(3)).join(", ")}]`);
    lines.push("axes: red force direction, blue rotation axis, green their normal");
  } else if (plan?.no_task_frame_reason) {
    lines.push(`no task frame: ${plan.no_task_frame_reason}`);
  } else {
    lines.push("pick: no task frame");
  }
  if (plan?.registration) {
    const r = plan.registration;
    lines.push(
      `plan registered ${r.model_id} (cyan): fitness ${fixed(r.fitness, 3)}, ` +
        `rmse ${fixed(r.rmse * 1000, 1)} mm, ${r.iterations} ICP steps` +
        (r.converged ? "" : ", not converged"),
    );
  }
  if (registered) {
    lines.push(
      `/register ${registered.model_id} (orange): fitness ${fixed(registered.fitness, 3)}, ` +
        `rmse ${fixed(registered.rmse * 1000, 1)} mm, ${registered.hypotheses.length} hypotheses, ` +
        `${registered.scene_points} scene points`,
    );
  }
  container.replaceChildren(...lines.map((text) => element("div", { text })));
}
