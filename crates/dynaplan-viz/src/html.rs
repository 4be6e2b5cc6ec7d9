//! One self-contained page that animates a plan: both arms and the cuboids over time, with play,
//! pause and a time slider. No network, no libraries: the per-step drawing is embedded as JSON
//! and a few lines of script move SVG polylines.
//!
//! The page starts at the step in its URL's fragment (`plan.html#t=12`), and exposes
//! `showStep(t)`, so that a headless browser can take pictures at chosen times.

use std::fmt::Write as _;

use dynaplan_core::{Plan, Roadmap};
use dynaplan_robot::World;

use crate::svg::{CUBE_EDGES, RenderError, Scene, escape};

/// Pixel points of one polyline as JSON.
fn points(points: &[(f64, f64)]) -> String {
    let inner: Vec<String> = points
        .iter()
        .map(|(x, y)| format!("[{x:.1},{y:.1}]"))
        .collect();
    format!("[{}]", inner.join(","))
}

/// The animation page of `plan` on `roadmap` in `world`, titled `title`, one panel of
/// `panel_px` pixels per view.
pub fn render_html(
    world: &World,
    roadmap: &Roadmap,
    plan: &Plan,
    title: &str,
    panel_px: f64,
) -> Result<String, RenderError> {
    let scene = Scene::new(world, roadmap, plan)?;
    let mut views_json = Vec::new();
    for view in &scene.views {
        let frame = scene.frame(view, panel_px);
        let px = |p| frame.px(view, p, 0.0, 0.0);
        let cuboids: Vec<String> = scene
            .cuboids
            .iter()
            .flat_map(|c| {
                CUBE_EDGES
                    .iter()
                    .map(|&(a, b)| points(&[px(&c[a]), px(&c[b])]))
            })
            .collect();
        let steps: Vec<String> = scene
            .steps
            .iter()
            .map(|s| {
                let ego: Vec<_> = s.ego.iter().map(px).collect();
                let obstacles: Vec<String> = s
                    .obstacles
                    .iter()
                    .map(|o| points(&o.iter().map(px).collect::<Vec<_>>()))
                    .collect();
                format!(
                    r#"{{"ego":{},"obstacles":[{}]}}"#,
                    points(&ego),
                    obstacles.join(",")
                )
            })
            .collect();
        views_json.push(format!(
            r#"{{"name":"{}","cuboids":[{}],"steps":[{}]}}"#,
            view.name,
            cuboids.join(","),
            steps.join(",")
        ));
    }
    let data = format!(
        r#"{{"start":{},"obstacles":{},"views":[{}]}}"#,
        scene.start,
        scene.steps[0].obstacles.len(),
        views_json.join(",")
    );
    let mut page = String::new();
    let _ = write!(
        page,
        r##"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body{{font-family:sans-serif;margin:12px;background:#fff}}
svg{{border:1px solid #ccc;margin-right:8px;background:#fff}}
.ego{{fill:none;stroke:#222;stroke-width:4;stroke-linejoin:round}}
.obstacle{{fill:none;stroke:#1f5fbf;stroke-width:4;stroke-linejoin:round}}
.trace{{fill:none;stroke:#d33;stroke-width:1.5;stroke-dasharray:3 2}}
.cuboid{{fill:none;stroke:#888;stroke-width:1}}
</style></head><body>
<div id="title">{title}</div>
<div id="panels"></div>
<div><button id="play">play</button>
<input id="slider" type="range" min="0" value="0" style="width:50%">
<span id="time"></span></div>
<script id="plan-data" type="application/json">{data}</script>
<script>
const data = JSON.parse(document.getElementById('plan-data').textContent);
const NS = 'http://www.w3.org/2000/svg';
const size = {panel_px};
const last = data.views[0].steps.length - 1;
const panels = data.views.map(view => {{
  const svg = document.createElementNS(NS, 'svg');
  svg.setAttribute('width', size); svg.setAttribute('height', size);
  const line = cls => {{ const p = document.createElementNS(NS, 'polyline');
    p.setAttribute('class', cls); svg.appendChild(p); return p; }};
  view.cuboids.forEach(c => line('cuboid').setAttribute('points', c.map(p => p.join(',')).join(' ')));
  const trace = line('trace');
  const obstacles = Array.from({{length: data.obstacles}}, () => line('obstacle'));
  const ego = line('ego');
  const tip = document.createElementNS(NS, 'circle');
  tip.setAttribute('r', 5); tip.setAttribute('fill', '#d33'); svg.appendChild(tip);
  const label = document.createElement('div'); label.textContent = view.name;
  const box = document.createElement('div'); box.style.display = 'inline-block';
  box.appendChild(svg); box.appendChild(label);
  document.getElementById('panels').appendChild(box);
  return {{view, trace, obstacles, ego, tip}};
}});
const slider = document.getElementById('slider');
slider.max = last;
function showStep(i) {{
  i = Math.max(0, Math.min(last, Math.round(i)));
  slider.value = i;
  document.getElementById('time').textContent = 't = ' + (data.start + i);
  for (const p of panels) {{
    const s = p.view.steps[i];
    const pts = a => a.map(q => q.join(',')).join(' ');
    p.ego.setAttribute('points', pts(s.ego));
    s.obstacles.forEach((o, k) => p.obstacles[k].setAttribute('points', pts(o)));
    p.trace.setAttribute('points', pts(p.view.steps.slice(0, i + 1).map(t => t.ego[t.ego.length - 1])));
    const e = s.ego[s.ego.length - 1];
    p.tip.setAttribute('cx', e[0]); p.tip.setAttribute('cy', e[1]);
  }}
  return i;
}}
let timer = null;
document.getElementById('play').onclick = () => {{
  if (timer) {{ clearInterval(timer); timer = null; document.getElementById('play').textContent = 'play'; return; }}
  document.getElementById('play').textContent = 'pause';
  timer = setInterval(() => {{ const i = Number(slider.value) + 1;
    if (i > last) {{ showStep(0); }} else {{ showStep(i); }} }}, 150);
}};
slider.oninput = () => showStep(Number(slider.value));
const m = /t=(\d+)/.exec(location.hash);
showStep(m ? Number(m[1]) - data.start : 0);
</script></body></html>
"##,
        title = escape(title),
    );
    Ok(page)
}
