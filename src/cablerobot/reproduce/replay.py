"""An interactive 3-D replay of a run for ``report.html``: self-contained, no network.

The run is subsampled into frames (platform attachment points, end-effector centre, obstacle
centres) and embedded as JSON beside a small script that draws it on a canvas with a
perspective projection: a time slider chooses the frame, dragging rotates, the wheel zooms.
The robot, its cables, the end-effector sphere, the obstacles and their safety spheres are drawn,
with the path so far.
"""

import html
import json

import numpy as np

from ..core.rotation import rotation_matrix

_SCRIPT = r"""
(function () {
  const root = document.getElementById("__ID__");
  const data = JSON.parse(root.querySelector("script[type='application/json']").textContent);
  const canvas = root.querySelector("canvas");
  const slider = root.querySelector("input");
  const label = root.querySelector(".replay-time");
  const ctx = canvas.getContext("2d");
  let yaw = 0.7, pitch = 0.5, zoom = 1.0, drag = null;
  const c = data.center;
  function project(p) {
    const x = p[0] - c[0], y = p[1] - c[1], z = (p[2] - c[2]) * data.up;
    const cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
    const x1 = cy * x - sy * y, y1 = sy * x + cy * y;
    const y2 = cp * y1 - sp * z, z2 = sp * y1 + cp * z;
    const s = zoom * canvas.height / (2.6 * data.extent);
    return [canvas.width / 2 + s * x1, canvas.height / 2 - s * z2, y2];
  }
  function radius(p, r) {
    const s = zoom * canvas.height / (2.6 * data.extent);
    return Math.max(1, s * r);
  }
  function circle(p, r, fill, stroke) {
    const q = project(p);
    ctx.beginPath();
    ctx.arc(q[0], q[1], radius(p, r), 0, 2 * Math.PI);
    if (fill) { ctx.fillStyle = fill; ctx.fill(); }
    if (stroke) { ctx.strokeStyle = stroke; ctx.stroke(); }
  }
  function line(a, b, color, width) {
    const p = project(a), q = project(b);
    ctx.beginPath(); ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]);
    ctx.strokeStyle = color; ctx.lineWidth = width || 1; ctx.stroke(); ctx.lineWidth = 1;
  }
  function draw() {
    const k = Number(slider.value), f = data.frames[k];
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    for (let i = 0; i + 1 <= k; i++) line(data.frames[i].p, data.frames[i + 1].p, "#1f77b4", 2);
    data.obstacles.forEach(function (o, j) {
      if (data.rr) circle(f.o[j], data.rr, "rgba(255,165,0,0.10)", "rgba(255,140,0,0.5)");
      circle(f.o[j], o, "rgba(220,20,20,0.85)", "#800");
    });
    data.anchors.forEach(function (a, i) { line(a, f.b[i], "#555", 1); });
    for (let i = 0; i < f.b.length; i++) line(f.b[i], f.b[(i + 1) % f.b.length], "#1f77b4", 1);
    circle(f.p, data.ee, null, "rgba(31,119,180,0.6)");
    label.textContent = "t = " + f.t.toFixed(2) + " s";
    root.dataset.frame = String(k);
    root.dataset.ex = project(f.p)[0].toFixed(1);
    root.dataset.ey = project(f.p)[1].toFixed(1);
  }
  slider.addEventListener("input", draw);
  canvas.addEventListener("mousedown", function (e) { drag = [e.clientX, e.clientY]; });
  window.addEventListener("mouseup", function () { drag = null; });
  window.addEventListener("mousemove", function (e) {
    if (!drag) return;
    yaw += 0.01 * (e.clientX - drag[0]); pitch += 0.01 * (e.clientY - drag[1]);
    drag = [e.clientX, e.clientY]; draw();
  });
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault(); zoom *= Math.exp(-0.001 * e.deltaY); draw();
  });
  draw();
})();
"""


def replay_html(scenario, result, element_id, frames=120, title=""):
    """An HTML fragment: the canvas, the slider and the embedded frames of ``result``.

    Parameters
    ----------
    scenario : Scenario
    result : Result
    element_id : str
        Unique id of the fragment's root element.
    frames : int
        Frames sampled evenly over the whole run.
    """
    robot = scenario.robot
    ks = np.unique(np.linspace(0, len(result.t) - 1, frames).astype(int))
    out = []
    for k in ks:
        X = result.X[k]
        R = rotation_matrix(X[3:6])
        tips = X[:3] + robot.attachments @ R.T
        out.append({
            "t": round(float(result.t[k]), 4),
            "p": np.round(X[:3], 5).tolist(),
            "b": np.round(tips, 5).tolist(),
            "o": [np.round(ob.center(result.t[k]), 5).tolist() for ob in scenario.obstacles],
        })  # fmt: skip
    pts = np.vstack([robot.anchors, result.X[:, :3]])
    center = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    extent = float(np.max(pts.max(axis=0) - pts.min(axis=0))) or 1.0
    down = np.asarray(robot.gravity, float)
    up = -1.0 if down[2] > 0 else 1.0  # draw the robot with its own gravity pointing down
    data = {
        "frames": out,
        "anchors": np.round(robot.anchors, 5).tolist(),
        "obstacles": [float(ob.radius) for ob in scenario.obstacles],
        "rr": float(scenario.avoidance.safety_radius) if scenario.avoidance else 0.0,
        "ee": float(robot.ee_radius),
        "center": center.round(5).tolist(),
        "extent": extent,
        "up": up,
    }
    e = html.escape
    return (
        f"<div class='replay' id='{e(element_id)}' data-frame='0'>"
        f"<p><b>Interactive replay: {e(title or scenario.name)}</b> — drag to rotate, wheel to "
        "zoom; the slider is time.</p>"
        "<canvas width='640' height='480' style='border:1px solid #ccc'></canvas><br>"
        f"<input type='range' min='0' max='{len(out) - 1}' value='0' style='width:640px'>"
        "<span class='replay-time'></span>"
        f"<script type='application/json'>{json.dumps(data)}</script>"
        f"<script>{_SCRIPT.replace('__ID__', element_id)}</script></div>"
    )
