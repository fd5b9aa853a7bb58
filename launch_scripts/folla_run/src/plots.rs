//! The run's figures as PNG, after the thesis's figures 6.3–6.7:
//! - `map.png`: walls, pedestrians' paths and virtual boxes at a few instants, every reference
//!   trajectory (first plan and each replan), the wheelchair's path (C and P);
//! - `distances.png`: centre distance to each pedestrian over time, with the r_c line;
//! - `velocity.png`: v and ω, the chair's accelerations a and α, and the wheel speeds, each
//!   with its limits;
//! - `tracking_error.png`: ε_tr with ε_max and the replan instants.

use crate::log::RunLog;
use anyhow::{anyhow, Context as _};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Fonts searched, in order (Debian's fonts-dejavu-core, installed by launch_scripts/setup).
const FONT_PATHS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
];

const SIZE: (u32, u32) = (1100, 700);

/// A function drawing one figure onto the whole canvas.
type Figure = fn(&RunLog, &DrawingArea<BitMapBackend, Shift>) -> anyhow::Result<()>;

fn register_font() -> anyhow::Result<()> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        let bytes = FONT_PATHS
            .iter()
            .find_map(|p| std::fs::read(p).ok())
            .ok_or_else(|| {
                format!("no font found (looked at {FONT_PATHS:?}); install fonts-dejavu-core")
            })?;
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
            .map_err(|_| "the font file is not a usable TrueType font".to_string())
    })
    .clone()
    .map_err(|e| anyhow!(e))
}

/// Draws the four figures into `dir`; returns their paths.
pub fn write_all(log: &RunLog, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    register_font()?;
    let figures: [(&str, Figure); 4] = [
        ("map.png", draw_map),
        ("distances.png", draw_distances),
        ("velocity.png", draw_velocity),
        ("tracking_error.png", draw_tracking_error),
    ];
    let mut out = Vec::new();
    for (name, draw) in figures {
        let path = dir.join(name);
        {
            let root = BitMapBackend::new(&path, SIZE).into_drawing_area();
            root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
            draw(log, &root).with_context(|| format!("drawing {name}"))?;
            root.present()
                .map_err(|e| anyhow!("writing {}: {e}", path.display()))?;
        }
        out.push(path);
    }
    Ok(out)
}

/// A chart over time (or the map's metres).
type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A 2-px line with its legend entry.
fn labelled_line(
    chart: &mut Chart,
    pts: Vec<(f64, f64)>,
    color: RGBColor,
    label: impl Into<String>,
) -> anyhow::Result<()> {
    chart
        .draw_series(LineSeries::new(pts, color.stroke_width(2)))
        .map_err(e)?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
    Ok(())
}

/// A dashed limit at `y` over [0, `t_end`], `width` px, with a legend entry when labelled.
fn limit_line(
    chart: &mut Chart,
    y: f64,
    t_end: f64,
    color: RGBColor,
    width: u32,
    label: Option<String>,
) -> anyhow::Result<()> {
    let series = chart
        .draw_series(DashedLineSeries::new(
            vec![(0.0, y), (t_end, y)],
            8,
            5,
            color.stroke_width(width),
        ))
        .map_err(e)?;
    if let Some(label) = label {
        series
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
    }
    Ok(())
}

/// The legend box, in the plots' style.
fn legend<'b>(chart: &mut Chart<'b, 'b>, font_size: u32) -> anyhow::Result<()> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", font_size))
        .draw()
        .map_err(e)
}

fn e<E: std::fmt::Display>(err: E) -> anyhow::Error {
    anyhow!("{err}")
}

/// Pedestrian paths by id, from the ground truth samples.
fn pedestrian_paths(log: &RunLog) -> BTreeMap<u32, Vec<(f64, f64, f64, f64)>> {
    let mut paths: BTreeMap<u32, Vec<(f64, f64, f64, f64)>> = BTreeMap::new();
    for s in &log.samples {
        for &(id, x, y, _, _, r) in &s.pedestrians {
            paths.entry(id).or_default().push((s.t, x, y, r));
        }
    }
    paths
}

fn draw_map(log: &RunLog, root: &DrawingArea<BitMapBackend, Shift>) -> anyhow::Result<()> {
    let [x0, y0, x1, y1] = log.scenario.world.bounds;
    let pad = 0.3;
    let title = format!("{} ({}) — paths", log.scenario.name, log.variant.name());
    // Equal axis scales: fit the world's aspect ratio into the canvas.
    let (w, h) = (x1 - x0 + 2.0 * pad, y1 - y0 + 2.0 * pad);
    let (cw, ch) = (SIZE.0 as f64 - 80.0, SIZE.1 as f64 - 90.0);
    let scale = (cw / w).min(ch / h);
    let (xr, yr) = (cw / scale, ch / scale);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 24))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(cx - xr / 2.0..cx + xr / 2.0, cy - yr / 2.0..cy + yr / 2.0)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .light_line_style(WHITE)
        .draw()
        .map_err(e)?;

    let wall = ShapeStyle::from(&BLACK).stroke_width(3);
    let border = vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)];
    chart
        .draw_series(std::iter::once(PathElement::new(border, wall)))
        .map_err(e)?;
    for poly in &log.scenario.world.obstacles {
        let pts: Vec<(f64, f64)> = poly.vertices.iter().map(|v| (v.x, v.y)).collect();
        chart
            .draw_series(std::iter::once(Polygon::new(pts, BLACK.mix(0.6).filled())))
            .map_err(e)?;
    }

    // Every reference trajectory, first plan darkest.
    for (i, plan) in log.plans.iter().enumerate() {
        let color = Palette99::pick(i + 2).mix(0.9);
        let pts: Vec<(f64, f64)> = plan
            .trajectory
            .points()
            .iter()
            .map(|p| (p.position.x, p.position.y))
            .collect();
        let label = format!("reference {} (t = {:.1} s, {})", i, plan.t, plan.reason);
        chart
            .draw_series(LineSeries::new(
                pts,
                ShapeStyle::from(&color).stroke_width(2),
            ))
            .map_err(e)?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
    }

    // Pedestrians: paths, and virtual boxes (body and enlarged r_c) at a few instants.
    let peds = pedestrian_paths(log);
    let t_end = log.samples.last().map_or(0.0, |s| s.t);
    let instants: Vec<f64> = (0..=4).map(|i| t_end * i as f64 / 4.0).collect();
    for (id, path) in &peds {
        let color = RGBColor(200, 40, 40);
        let pts: Vec<(f64, f64)> = path.iter().map(|p| (p.1, p.2)).collect();
        chart
            .draw_series(LineSeries::new(pts, color.mix(0.6).stroke_width(1)))
            .map_err(e)?;
        for &t in &instants {
            let Some(p) = path
                .iter()
                .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
            else {
                continue;
            };
            let r_px = |r: f64| (r * scale).round() as i32;
            chart
                .draw_series([
                    Circle::new((p.1, p.2), r_px(p.3), color.mix(0.5).stroke_width(1)),
                    Circle::new(
                        (p.1, p.2),
                        r_px(p.3 + log.limits.robot_radius),
                        color.mix(0.25).stroke_width(1),
                    ),
                ])
                .map_err(e)?;
        }
        if let Some(first) = path.first() {
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{id}"),
                    (first.1, first.2),
                    ("sans-serif", 14),
                )))
                .map_err(e)?;
        }
    }

    // The wheelchair: C solid blue, P dashed cyan.
    let c: Vec<(f64, f64)> = log.samples.iter().map(|s| (s.pose[0], s.pose[1])).collect();
    let p: Vec<(f64, f64)> = log.samples.iter().map(|s| (s.p[0], s.p[1])).collect();
    chart
        .draw_series(LineSeries::new(c, BLUE.stroke_width(3)))
        .map_err(e)?
        .label("wheelchair C")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(3)));
    chart
        .draw_series(DashedLineSeries::new(p, 6, 4, CYAN.stroke_width(2)))
        .map_err(e)?
        .label("point P")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], CYAN.stroke_width(2)));
    let g = log.scenario.goal;
    let s = log.scenario.start;
    chart
        .draw_series([
            TriangleMarker::new((s.x, s.y), 8, GREEN.filled()),
            TriangleMarker::new((g.x, g.y), 8, RED.filled()),
        ])
        .map_err(e)?;
    legend(&mut chart, 14)?;
    Ok(())
}

fn draw_distances(log: &RunLog, root: &DrawingArea<BitMapBackend, Shift>) -> anyhow::Result<()> {
    let mut series: BTreeMap<u32, Vec<(f64, f64)>> = BTreeMap::new();
    let mut r_c = log.limits.robot_radius + 0.30;
    for s in &log.samples {
        for &(id, x, y, _, _, r) in &s.pedestrians {
            r_c = log.limits.robot_radius + r;
            series.entry(id).or_default().push((
                s.t,
                ((x - s.pose[0]).powi(2) + (y - s.pose[1]).powi(2)).sqrt(),
            ));
        }
    }
    let t_end = log.samples.last().map_or(1.0, |s| s.t).max(1.0);
    let d_max = series
        .values()
        .flatten()
        .map(|p| p.1)
        .fold(2.0, f64::max)
        .min(12.0);
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!("{} — distance to each pedestrian", log.scenario.name),
            ("sans-serif", 24),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..t_end, 0.0..d_max)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc("centre distance C–pedestrian [m]")
        .draw()
        .map_err(e)?;
    for (i, (id, pts)) in series.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
            .map_err(e)?
            .label(format!("pedestrian {id}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
    }
    limit_line(
        &mut chart,
        r_c,
        t_end,
        RED,
        2,
        Some(format!("r_c = {r_c:.2} m")),
    )?;
    legend(&mut chart, 14)?;
    Ok(())
}

fn draw_velocity(log: &RunLog, root: &DrawingArea<BitMapBackend, Shift>) -> anyhow::Result<()> {
    let (top, rest) = root.split_vertically(SIZE.1 / 3);
    let (middle, bottom) = rest.split_vertically(SIZE.1 / 3);
    draw_acceleration(log, &middle)?;
    let t_end = log.samples.last().map_or(1.0, |s| s.t).max(1.0);
    let v: Vec<(f64, f64)> = log.samples.iter().map(|s| (s.t, s.cmd[0])).collect();
    let w: Vec<(f64, f64)> = log.samples.iter().map(|s| (s.t, s.cmd[1])).collect();
    let vm = log.limits.v_max;
    let wmax = w.iter().map(|p| p.1.abs()).fold(vm, f64::max) * 1.1;
    let mut chart = ChartBuilder::on(&top)
        .caption(
            format!("{} — velocity profile", log.scenario.name),
            ("sans-serif", 22),
        )
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..t_end, -wmax..wmax)
        .map_err(e)?;
    chart
        .configure_mesh()
        .y_desc("v [m/s], ω [rad/s]")
        .draw()
        .map_err(e)?;
    labelled_line(&mut chart, v, BLUE, "v")?;
    labelled_line(&mut chart, w, GREEN, "ω")?;
    limit_line(
        &mut chart,
        vm,
        t_end,
        RED,
        1,
        Some(format!("v_max = {vm:.2} m/s")),
    )?;
    legend(&mut chart, 13)?;

    let lim = log.limits.wheel_speed_max;
    let r: Vec<(f64, f64)> = log.samples.iter().map(|s| (s.t, s.wheels[0])).collect();
    let l: Vec<(f64, f64)> = log.samples.iter().map(|s| (s.t, s.wheels[1])).collect();
    let mut chart = ChartBuilder::on(&bottom)
        .caption("wheel speeds", ("sans-serif", 20))
        .margin(8)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..t_end, -lim * 1.15..lim * 1.15)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc("ω_R, ω_L [rad/s]")
        .draw()
        .map_err(e)?;
    labelled_line(&mut chart, r, BLUE, "ω_R")?;
    labelled_line(&mut chart, l, MAGENTA, "ω_L")?;
    for y in [lim, -lim] {
        limit_line(&mut chart, y, t_end, RED, 1, None)?;
    }
    legend(&mut chart, 13)?;
    Ok(())
}

/// The chair's accelerations a and α as the report's comfort figures read them (window
/// differences of the twist's window means, `folla_sim::comfort`), here from the recorded
/// samples, with ±a_max, ±α_max and −a_brake.
fn draw_acceleration(log: &RunLog, area: &DrawingArea<BitMapBackend, Shift>) -> anyhow::Result<()> {
    let lim = &log.limits;
    let t_end = log.samples.last().map_or(1.0, |s| s.t).max(1.0);
    let mut meter = folla_sim::comfort::ComfortMeter::new(lim.a_max);
    let (mut a, mut alpha) = (Vec::new(), Vec::new());
    let mut last_t = None;
    for s in &log.samples {
        let dt = last_t.map_or(0.0, |t0| s.t - t0);
        last_t = Some(s.t);
        if let Some((ai, alpha_i)) = meter.observe(s.t, dt, s.cmd[0], s.cmd[1]) {
            a.push((s.t, ai));
            alpha.push((s.t, alpha_i));
        }
    }
    let top = a
        .iter()
        .chain(&alpha)
        .map(|p| p.1.abs())
        .fold(lim.alpha_max.max(lim.a_brake), f64::max)
        * 1.15;
    let mut chart = ChartBuilder::on(area)
        .caption("the chair's accelerations", ("sans-serif", 20))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..t_end, -top..top)
        .map_err(e)?;
    chart
        .configure_mesh()
        .y_desc("a [m/s²], α [rad/s²]")
        .draw()
        .map_err(e)?;
    labelled_line(&mut chart, a, BLUE, "a")?;
    labelled_line(&mut chart, alpha, GREEN, "α")?;
    let dashed = [
        (lim.a_max, RED, format!("±a_max = {:.2} m/s²", lim.a_max)),
        (
            lim.alpha_max,
            MAGENTA,
            format!("±α_max = {:.2} rad/s²", lim.alpha_max),
        ),
    ];
    for (y, color, label) in dashed {
        limit_line(&mut chart, y, t_end, color, 1, Some(label))?;
        limit_line(&mut chart, -y, t_end, color, 1, None)?;
    }
    chart
        .draw_series(DashedLineSeries::new(
            vec![(0.0, -lim.a_brake), (t_end, -lim.a_brake)],
            3,
            4,
            BLACK.stroke_width(1),
        ))
        .map_err(e)?
        .label(format!("a_brake = {:.2} m/s² (emergency)", lim.a_brake))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    legend(&mut chart, 13)?;
    Ok(())
}

fn draw_tracking_error(
    log: &RunLog,
    root: &DrawingArea<BitMapBackend, Shift>,
) -> anyhow::Result<()> {
    let pts: Vec<(f64, f64)> = log
        .steps
        .iter()
        .filter_map(|s| s.tracking_error.map(|e| (s.t, e)))
        .collect();
    let t_end = log.samples.last().map_or(1.0, |s| s.t).max(1.0);
    let em = log.limits.epsilon_max;
    let y_max = pts.iter().map(|p| p.1).fold(em, f64::max) * 1.2;
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!(
                "{} — tracking error (ε_max = {em} m, {} replans)",
                log.scenario.name,
                log.replan_times.len()
            ),
            ("sans-serif", 24),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..t_end, 0.0..y_max)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc("ε_tr = |P − P_ref(t)| [m]")
        .draw()
        .map_err(e)?;
    labelled_line(&mut chart, pts, BLUE, "ε_tr")?;
    limit_line(&mut chart, em, t_end, RED, 2, Some("ε_max".into()))?;
    for &t in &log.replan_times {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(t, 0.0), (t, y_max)],
                BLACK.mix(0.7).stroke_width(2),
            )))
            .map_err(e)?;
    }
    if !log.replan_times.is_empty() {
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
            .map_err(e)?
            .label("replan")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    }
    legend(&mut chart, 14)?;
    Ok(())
}

/// `soak.png`: the resident set and the planner's graph over the soak, with the growth bound
/// over the warm-up level, and a mark at each goal reached (green) or aborted (red).
pub fn write_soak(report: &crate::soak::SoakReport, dir: &Path) -> anyhow::Result<PathBuf> {
    register_font()?;
    let path = dir.join("soak.png");
    {
        let root = BitMapBackend::new(&path, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        draw_soak(report, &root)?;
        root.present()
            .map_err(|err| anyhow!("writing {}: {err}", path.display()))?;
    }
    Ok(path)
}

fn draw_soak(
    report: &crate::soak::SoakReport,
    root: &DrawingArea<BitMapBackend, Shift>,
) -> anyhow::Result<()> {
    use crate::soak::Outcome;
    let (top, bottom) = root.split_vertically(SIZE.1 / 2);
    let t_end = report.summary.sim_s.max(1.0) / 60.0;
    let mib: Vec<(f64, f64)> = report
        .samples
        .iter()
        .filter_map(|s| Some((s.t_s / 60.0, s.rss_kib? as f64 / 1024.0)))
        .collect();
    let bound = report
        .summary
        .rss_warm_kib
        .map(|w| (w + report.bounds.rss_growth_kib) as f64 / 1024.0);
    let y_max = mib.iter().map(|p| p.1).chain(bound).fold(1.0, f64::max) * 1.1;
    let mut chart = ChartBuilder::on(&top)
        .caption(
            format!(
                "soak seed {} — {} goals, {} reached",
                report.options.seed, report.summary.goals, report.summary.reached
            ),
            ("sans-serif", 22),
        )
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, 0.0..y_max)
        .map_err(e)?;
    chart
        .configure_mesh()
        .y_desc("resident set [MiB]")
        .draw()
        .map_err(e)?;
    labelled_line(&mut chart, mib, BLUE, "RSS")?;
    if let Some(b) = bound {
        limit_line(
            &mut chart,
            b,
            t_end,
            RED,
            1,
            Some("warm-up + growth bound".into()),
        )?;
    }
    let marks = |reached: bool| -> Vec<(f64, f64)> {
        report
            .legs
            .iter()
            .filter(|l| matches!(l.outcome, Outcome::Reached { .. }) == reached)
            .filter(|l| l.outcome != Outcome::Unfinished)
            .map(|l| (l.end_s / 60.0, y_max * 0.04))
            .collect()
    };
    for (reached, color) in [(true, GREEN), (false, RED)] {
        chart
            .draw_series(
                marks(reached)
                    .into_iter()
                    .map(|p| Circle::new(p, 3, color.filled())),
            )
            .map_err(e)?;
    }
    legend(&mut chart, 13)?;

    let nodes: Vec<(f64, f64)> = report
        .samples
        .iter()
        .map(|s| (s.t_s / 60.0, s.planner_nodes as f64))
        .collect();
    let cap = report.bounds.planner_nodes as f64;
    let mut chart = ChartBuilder::on(&bottom)
        .caption("planner graph", ("sans-serif", 20))
        .margin(8)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, 0.0..cap * 1.15)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("simulated time [min]")
        .y_desc("nodes")
        .draw()
        .map_err(e)?;
    labelled_line(&mut chart, nodes, BLUE, "nodes")?;
    limit_line(
        &mut chart,
        cap,
        t_end,
        RED,
        1,
        Some(format!("max_nodes = {cap:.0}")),
    )?;
    legend(&mut chart, 13)?;
    Ok(())
}
