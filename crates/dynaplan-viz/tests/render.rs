//! Pictures of real plans: the planar arms get one view in their plane, the iiwa two; each
//! panel shows the ego at its snapshot time, where the timeline puts it exactly on the plan.

use dynaplan_core::Plan;
use dynaplan_viz::{RenderOptions, Timeline, render_svg};

#[test]
fn the_timeline_is_the_plan_at_its_waypoints_and_between_them() {
    let (instance, plan) = dynaplan_testkit::solved_small("2arms");
    let roadmap = instance.problem.roadmap();
    let timeline = Timeline::new(&instance.world, roadmap, &plan);
    for w in &plan.waypoints {
        assert_eq!(timeline.ego_configuration(w.time), roadmap.vertex(w.vertex));
    }
    let (start, end) = timeline.span();
    assert_eq!(end, plan.arrival_time().unwrap());
    // every interpolated pose is one the world calls free: the plan was validated pose by pose
    for t in start..=end {
        let q = timeline.ego_configuration(t);
        assert!(instance.world.is_free(&q, t).unwrap(), "step {t}");
    }
}

fn count(svg: &str, needle: &str) -> usize {
    svg.matches(needle).count()
}

#[test]
fn planar_arms_get_one_view_and_the_iiwa_two() {
    for (env, views) in [("2arms", 1), ("kuka7", 2)] {
        let (instance, plan) = dynaplan_testkit::solved_small(env);
        let options = RenderOptions {
            snapshots: 5,
            title: format!("{env} <SIPP>"),
            ..RenderOptions::default()
        };
        let svg = render_svg(&instance.world, instance.problem.roadmap(), &plan, &options).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert_eq!(count(&svg, r#"class="snapshot""#), 5 * views, "{env}");
        assert_eq!(count(&svg, r#"class="ego""#), 5 * views, "{env}");
        let obstacles = instance.world.obstacles().len();
        assert_eq!(count(&svg, r#"class="obstacle""#), 5 * views * obstacles);
        assert_eq!(
            count(&svg, r#"class="cuboid""#),
            5 * views * 12 * instance.world.cuboids().len()
        );
        assert!(svg.contains("&lt;SIPP&gt;"), "the title is escaped");
        let arrival = plan.arrival_time().unwrap();
        assert!(svg.contains(&format!(r#"data-time="{arrival}""#)));
        // every drawn point lies on the page
        let (w, h) = (5.0 * 220.0, 28.0 + 238.0 * views as f64);
        for pts in svg.split(r#"points=""#).skip(1) {
            for xy in pts.split('"').next().unwrap().split_whitespace() {
                let (x, y) = xy.split_once(',').unwrap();
                let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
                assert!(
                    (0.0..=w).contains(&x) && (0.0..=h).contains(&y),
                    "{env}: {xy}"
                );
            }
        }
    }
}

#[test]
fn an_empty_plan_is_an_error() {
    let (instance, _) = dynaplan_testkit::solved_small("2arms");
    let empty = Plan::new(Vec::new());
    assert!(
        render_svg(
            &instance.world,
            instance.problem.roadmap(),
            &empty,
            &RenderOptions::default()
        )
        .is_err()
    );
}
