//! The animated page: its embedded data is the plan step by step, and in a real browser
//! (headless Chromium, when installed) the ego arm is drawn in different places at the start
//! and at the arrival.

use std::path::Path;
use std::process::Command;

use dynaplan_viz::render_html;
use serde_json::Value;

fn embedded(page: &str) -> Value {
    let open = r#"<script id="plan-data" type="application/json">"#;
    let start = page.find(open).unwrap() + open.len();
    let end = start + page[start..].find("</script>").unwrap();
    serde_json::from_str(&page[start..end]).unwrap()
}

#[test]
fn the_page_embeds_every_step_of_the_plan() {
    let (instance, plan) = dynaplan_testkit::solved_small("2arms");
    let page = render_html(
        &instance.world,
        instance.problem.roadmap(),
        &plan,
        "a & b",
        300.0,
    )
    .unwrap();
    assert!(page.starts_with("<!DOCTYPE html>") && page.contains("a &amp; b"));
    assert!(!page.contains("<script src"), "self-contained");
    let data = embedded(&page);
    let views = data["views"].as_array().unwrap();
    assert_eq!(views.len(), 1, "planar arms: one view");
    let steps = views[0]["steps"].as_array().unwrap();
    let (start, end) = (plan.waypoints[0].time, plan.arrival_time().unwrap());
    assert_eq!(steps.len(), end - start + 1);
    assert_eq!(data["start"], start);
    assert_ne!(
        steps[0]["ego"],
        steps[steps.len() - 1]["ego"],
        "the ego moves"
    );
    assert_eq!(
        steps[0]["obstacles"].as_array().unwrap().len(),
        instance.world.obstacles().len()
    );
}

/// Positions of the ego's dark strokes in a PNG screenshot.
fn dark_pixels(path: &Path) -> Vec<(u32, u32)> {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let mut out = Vec::new();
    for y in 0..info.height {
        for x in 0..info.width {
            let i = (y as usize * info.line_size) + x as usize * channels;
            let (r, g, b) = (buf[i], buf[i + 1], buf[i + 2]);
            // the ego's stroke (#222), not the text (drawn outside the panels' rows we sample)
            if r < 70 && g < 70 && b < 70 && y > 40 && y < 340 {
                out.push((x, y));
            }
        }
    }
    out
}

#[test]
fn in_a_browser_the_arm_is_elsewhere_at_the_arrival() {
    let chromium = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| Command::new(c).arg("--version").output().is_ok());
    let Some(chromium) = chromium else {
        assert!(
            std::env::var_os("DYNAPLAN_REQUIRE_CHROMIUM").is_none(),
            "DYNAPLAN_REQUIRE_CHROMIUM is set but no Chromium is installed"
        );
        eprintln!("skipped: no headless Chromium on this machine");
        return;
    };
    let (instance, plan) = dynaplan_testkit::solved_small("2arms");
    let page = render_html(
        &instance.world,
        instance.problem.roadmap(),
        &plan,
        "t",
        300.0,
    )
    .unwrap();
    let dir = std::env::temp_dir().join(format!("dynaplan-html-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let html = dir.join("plan.html");
    std::fs::write(&html, page).unwrap();
    let shot = |t: usize, name: &str| {
        let png = dir.join(name);
        let out = Command::new(chromium)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--hide-scrollbars",
                "--window-size=420,420",
            ])
            .arg(format!("--screenshot={}", png.display()))
            .arg(format!("file://{}#t={t}", html.display()))
            .output()
            .unwrap();
        assert!(png.exists(), "{}", String::from_utf8_lossy(&out.stderr));
        dark_pixels(&png)
    };
    let first = shot(plan.waypoints[0].time, "start.png");
    let last = shot(plan.arrival_time().unwrap(), "arrival.png");
    assert!(first.len() > 100 && last.len() > 100, "the arm is drawn");
    let moved = first.iter().filter(|p| !last.contains(p)).count();
    assert!(
        moved > first.len() / 4,
        "{moved} of {} ego pixels moved",
        first.len()
    );
    std::fs::remove_dir_all(&dir).ok();
}
