"""The training loss (eqs. 2.3-2.4, models/NETWORK_CONTRACT.md):

    L = BCE_w(score) + lambda_pose * L_pose + lambda_width * L_width,   lambda_pose = 0.5

- BCE_w: eq. 2.3 (mean over all points) with positive points weighted by `pos_weight` to offset
  the class imbalance (contact points are a minority); pos_weight = 1 is eq. 2.3 exactly.
- L_pose, on positive points only (label_score = 1 and label_count > 0), the minimum over the
  point's valid label grasps g of  ||b_hat - b_g|| (m)  +  angle(R_hat, R_g)  (rad),  where the angle is
  also minimized over R_g and R_g.Rz(pi): a parallel gripper is the same grasp turned by 180 deg
  about its approach axis (docs/DESIGN.md §2); the base point lies on that axis, so it is invariant.
- L_width: |w_hat - w_g*| / 0.085 for the grasp g* that attains the pose minimum (normalized by the
  max opening, so it is dimensionless like the angle).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

from model import MAX_WIDTH

LAMBDA_POSE = 0.5  # eq. 2.4, the paper's choice (Fig. 7a)


def rz_pi(q: torch.Tensor) -> torch.Tensor:
    """q * (0, 0, 0, 1): the same grasp turned by pi about its own z axis. (w,x,y,z) -> (-z,y,-x,w)."""
    w, x, y, z = q.unbind(-1)
    return torch.stack([-z, y, -x, w], dim=-1)


def quat_angle(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Rotation angle between unit quaternions, 4 asin(min(|a - b|, |a + b|) / 2): exact
    (|a - b| = 2 sin(theta / 4) on the near hemisphere) and, unlike 2 acos|a.b|, with a bounded
    gradient at theta = 0."""
    d_minus = torch.sqrt(((a - b) ** 2).sum(-1) + 1e-12)
    d_plus = torch.sqrt(((a + b) ** 2).sum(-1) + 1e-12)
    return 4.0 * torch.asin(torch.clamp(torch.minimum(d_minus, d_plus) * 0.5, max=1.0))


def grasp_loss(
    raw: tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor],
    xyz: torch.Tensor,
    labels: dict[str, torch.Tensor],
    pos_weight: float,
    lambda_width: float = 1.0,
    trans_weight: float = 1.0,
) -> tuple[torch.Tensor, dict[str, float]]:
    """Returns the total loss and its terms (floats, plus error stats for logging).
    `trans_weight` multiplies the translation error (m) inside L_pose; 1 is the contract's
    L_pose = ||b_hat - b|| + angle, where 1 cm weighs as much as 0.57 deg."""
    score_logit, base_offset, quat, width_logit = raw
    target = labels["score"]
    bce = F.binary_cross_entropy_with_logits(
        score_logit, target, pos_weight=torch.tensor(pos_weight, dtype=score_logit.dtype)
    )
    count = labels["count"]
    positive = (target > 0.5) & (count > 0)  # [B, N]
    g = labels["base"].shape[2]
    base_hat = (xyz + base_offset)[positive]  # [P, 3]
    quat_hat = quat[positive]  # [P, 4]
    if base_hat.shape[0] > 0:
        base = labels["base"][positive]  # [P, G, 3]
        q = labels["quat"][positive]
        q = q / torch.linalg.norm(q, dim=-1, keepdim=True).clamp_min(1e-12)
        trans = torch.sqrt(((base_hat[:, None, :] - base) ** 2).sum(-1) + 1e-12)  # [P, G]
        qh = quat_hat[:, None, :].expand_as(q)
        rot = torch.minimum(quat_angle(qh, q), quat_angle(qh, rz_pi(q)))
        cost = trans_weight * trans + rot
        valid = torch.arange(g)[None, :] < count[positive][:, None]
        cost = torch.where(valid, cost, torch.full_like(cost, float("inf")))
        best = cost.argmin(dim=1, keepdim=True)
        pose = cost.gather(1, best).squeeze(1)  # [P]
        width_hat = torch.sigmoid(width_logit[positive]) * MAX_WIDTH
        width_t = labels["width"][positive].gather(1, best).squeeze(1)
        width_err = (width_hat - width_t).abs()
        l_pose = pose.mean()
        l_width = width_err.mean() / MAX_WIDTH
        trans_best = trans.gather(1, best).squeeze(1)
        rot_best = rot.gather(1, best).squeeze(1)
        stats = {
            "trans_m": float(trans_best.detach().mean()),
            "rot_deg": float(torch.rad2deg(rot_best.detach().mean())),
            "width_mae_m": float(width_err.detach().mean()),
        }
    else:
        l_pose = score_logit.sum() * 0.0
        l_width = score_logit.sum() * 0.0
        stats = {"trans_m": float("nan"), "rot_deg": float("nan"), "width_mae_m": float("nan")}
    total = bce + LAMBDA_POSE * l_pose + lambda_width * l_width
    terms = {
        "loss": float(total.detach()),
        "bce": float(bce.detach()),
        "pose": float(l_pose.detach()),
        "width": float(l_width.detach()),
        "positives": int(positive.sum()),
        **stats,
    }
    return total, terms
