//! The figures of one run: its paths (with a comparison run's pursuer) and, for Stage 3, the
//! paper's Figures 5–10. Every title and legend with a number takes it from the runs' data.

use crate::figures::{Chart, Series, Stroke, palette};
use chauffeur::recording::{RecordedRun, curve_window};
use chauffeur::robot::SlipRobot;
use chauffeur::scenario::{PursuerKind, Scenario};
use chauffeur::trajectory::TrajectoryRow as Sample;

/// The paths of both players in the plane, with the start and the ends of each phase marked,
/// and optionally a reference pursuer path (Stage 1's).
pub fn paths_figure(title: &str, scenario: &Scenario, samples: &[Sample], reference: Option<&[Sample]>) -> Chart {
    let mut c = Chart::new(title, "x (m)", "y (m)").with(Series::new(
        "pursuer (Pc)",
        samples.iter().map(|s| (s.px, s.py)).collect(),
        palette::BLUE,
        Stroke::Dashed,
    ));
    if scenario.evader.speed > 0.0 {
        c = c.with(Series::new("evader", samples.iter().map(|s| (s.ex, s.ey)).collect(), palette::RED, Stroke::Solid));
    }
    if let Some(r) = reference {
        c = c.with(Series::new(
            "Stage 1 pursuer (kinematic)",
            r.iter().map(|s| (s.px, s.py)).collect(),
            palette::GREEN,
            Stroke::Solid,
        ));
    }
    // Phase changes: where the pursuer switches between straight and curve, both players.
    let marks: Vec<&Sample> =
        samples.windows(2).filter(|w| w[0].segment != w[1].segment).map(|w| &w[1]).chain(samples.first()).collect();
    if marks.len() > 1 || samples.first().is_some_and(|s| s.segment.is_some()) {
        c = c.with(Series::new(
            "start and phase changes",
            marks.iter().flat_map(|s| [(s.px, s.py), (s.ex, s.ey)]).collect(),
            palette::GREY,
            Stroke::Points,
        ));
    }
    c.equal_aspect = true;
    c
}

fn window(samples: &[Sample], w: (f64, f64)) -> impl Iterator<Item = &Sample> {
    samples.iter().filter(move |s| s.t >= w.0 && s.t <= w.1)
}

fn series(samples: &[Sample], w: (f64, f64), f: impl Fn(&Sample) -> Option<f64>) -> Vec<(f64, f64)> {
    window(samples, w).filter_map(|s| f(s).map(|y| (s.t, y))).collect()
}

/// Figures 5–10 of a near-optimal run, with Stage 2 (`feedback`) and Stage 1 (`classical`) runs
/// from the same start for comparison.
pub fn stage3_figures(
    near: &RecordedRun,
    feedback: &RecordedRun,
    classical: &RecordedRun,
) -> Vec<(&'static str, Chart)> {
    let n = &near.samples;
    let fb = &feedback.samples;
    let w = curve_window(n).unwrap_or((0.0, near.summary.end_time));
    let span = format!("curve segment {:.2}–{:.2} s", w.0, w.1);
    let mu = near.scenario.surface.mu;
    let peak = SlipRobot::new(near.scenario.robot, near.scenario.surface).lateral_peak();
    let limit = near.scenario.pursuer.torque_limit;
    let hline = |y: f64| vec![(w.0, y), (w.1, y)];
    let fig5 = paths_figure(
        &format!("Fig. 5: near-optimal pursuit–evasion paths, pursuer on μ = {mu} (Stage 3)"),
        &near.scenario,
        n,
        Some(&classical.samples),
    );
    let fig6 =
        Chart::new(format!("Fig. 6: lateral traction F3 in the {span}"), "time t (s)", "lateral traction F3 (N)")
            .with(Series::new("F3, extremum seeking (true)", series(n, w, |s| s.f3), palette::BLUE, Stroke::Solid))
            .with(Series::new("F̂3, observer estimate", series(n, w, |s| s.f3_hat), palette::ORANGE, Stroke::Dashed))
            .with(Series::new("F3, feedback control (Stage 2)", series(fb, w, |s| s.f3), palette::GREEN, Stroke::Solid))
            .with(Series::new(
                format!("traction peak ±μ·M·g = ±{peak:.1} N"),
                hline(-peak),
                palette::GREY,
                Stroke::Dashed,
            ))
            .with(Series::new("", hline(peak), palette::GREY, Stroke::Dashed));
    let fig7 = Chart::new(format!("Fig. 7: forward speed in the {span}"), "time t (s)", "forward speed v (m/s)")
        .with(Series::new("v, near-optimal", series(n, w, |s| s.v), palette::BLUE, Stroke::Solid))
        .with(Series::new("desired speed", hline(near.scenario.game.pursuer_speed), palette::GREY, Stroke::Dashed));
    let fig8 = Chart::new(
        format!("Fig. 8: lateral slip velocity in the {span}"),
        "time t (s)",
        "lateral slip velocity η̇ (m/s)",
    )
    .with(Series::new("η̇, extremum seeking", series(n, w, |s| s.eta_dot), palette::BLUE, Stroke::Solid))
    .with(Series::new(
        "η̇, feedback control (Stage 2)",
        series(fb, w, |s| s.eta_dot),
        palette::GREEN,
        Stroke::Solid,
    ));
    let fig9 = Chart::new(format!("Fig. 9: wheel spin rates in the {span}"), "time t (s)", "wheel spin rate θ̇ (rad/s)")
        .with(Series::new("θ̇1 (right wheel)", series(n, w, |s| s.omega1), palette::BLUE, Stroke::Solid))
        .with(Series::new("θ̇2 (left wheel)", series(n, w, |s| s.omega2), palette::RED, Stroke::Solid));
    let fig10 = Chart::new(format!("Fig. 10: wheel torques in the {span}"), "time t (s)", "wheel torque τ (N·m)")
        .with(Series::new("τ1 (right wheel)", series(n, w, |s| s.tau1), palette::BLUE, Stroke::Solid))
        .with(Series::new("τ2 (left wheel)", series(n, w, |s| s.tau2), palette::RED, Stroke::Solid))
        .with(Series::new(format!("bound ±{limit} N·m"), hline(limit), palette::GREY, Stroke::Dashed))
        .with(Series::new("", hline(-limit), palette::GREY, Stroke::Dashed));
    vec![
        ("fig5_paths", fig5),
        ("fig6_lateral_traction", fig6),
        ("fig7_speed", fig7),
        ("fig8_lateral_slip_velocity", fig8),
        ("fig9_wheel_spin", fig9),
        ("fig10_torques", fig10),
    ]
}

/// |F3| against time since the start of the first curve, for two slipping runs on the same
/// surface, with the traction peak: how fast each climbs to it.
pub fn climb_figure(a: &RecordedRun, b: &RecordedRun) -> Chart {
    let peak = SlipRobot::new(a.scenario.robot, a.scenario.surface).lateral_peak();
    let trace = |r: &RecordedRun| {
        let Some((t0, t1)) = curve_window(&r.samples) else { return Vec::new() };
        series(&r.samples, (t0, t1), |s| s.f3.map(f64::abs)).into_iter().map(|(t, f)| (t - t0, f)).collect()
    };
    let (ta, tb) = (trace(a), trace(b));
    let end = ta.last().map_or(0.0, |p| p.0).max(tb.last().map_or(0.0, |p| p.0));
    Chart::new(
        format!("Lateral traction from the start of the first curve, μ = {}", a.scenario.surface.mu),
        "time since the curve started (s)",
        "lateral traction |F3| (N)",
    )
    .with(Series::new(a.scenario.name.clone(), ta, palette::BLUE, Stroke::Solid))
    .with(Series::new(b.scenario.name.clone(), tb, palette::GREEN, Stroke::Solid))
    .with(Series::new(
        format!("traction peak μ·M·g = {peak:.1} N"),
        vec![(0.0, peak), (end, peak)],
        palette::GREY,
        Stroke::Dashed,
    ))
}

/// The figure name and title of a run's paths, from its scenario: the paper's figure numbers
/// for the Stage 1 and 2 presets, the pursuer and the surface for any run.
pub fn paths_figure_name(scenario: &Scenario) -> (&'static str, String) {
    let surface = format!("pursuer on μ = {}", scenario.surface.mu);
    match (scenario.name.as_str(), scenario.pursuer.kind) {
        ("classical", PursuerKind::Classical) => {
            ("fig1_paths", "Fig. 1: classical pursuit–evasion paths (Stage 1)".into())
        }
        ("feedback", PursuerKind::Feedback) => {
            ("fig4_paths", format!("Fig. 4: paths, {surface} by feedback linearization (Stage 2)"))
        }
        (name, PursuerKind::Classical) => ("paths", format!("Paths: {name} (kinematic pursuer)")),
        (name, _) => ("paths", format!("Paths: {name}, {surface}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use chauffeur::run::{Counterparts, record};

    #[test]
    fn captions_follow_the_runs_surface_and_torque_bound() {
        let mut s = chauffeur::scenario::preset("near-optimal").unwrap();
        s.solver.nodes = 101;
        s.game.time_limit = 12.0;
        s.surface.mu = 0.7;
        s.pursuer.torque_limit = 2.0;
        let near = record(s, None).unwrap();
        let refs = Counterparts::of(&near).unwrap();
        let figs = stage3_figures(&near, refs.feedback.as_ref().unwrap(), refs.classical.as_ref().unwrap());
        let chart = |stem: &str| &figs.iter().find(|f| f.0 == stem).unwrap().1;
        assert!(chart("fig5_paths").title.contains("μ = 0.7"), "{}", chart("fig5_paths").title);
        let labels = |stem: &str| chart(stem).series.iter().map(|x| x.label.clone()).collect::<Vec<_>>();
        assert!(labels("fig10_torques").iter().any(|l| l == "bound ±2 N·m"), "{:?}", labels("fig10_torques"));
        // The traction peak on μ = 0.7: μ·M·g = 0.7 · 17 · 9.81 = 116.7 N.
        assert!(
            labels("fig6_lateral_traction").iter().any(|l| l.contains("116.7 N")),
            "{:?}",
            labels("fig6_lateral_traction")
        );
        // The curve window in the titles is the run's own.
        let (a, b) = curve_window(&near.samples).unwrap();
        assert!(chart("fig6_lateral_traction").title.contains(&format!("{a:.2}–{b:.2} s")));
        let (_, title) = paths_figure_name(&near.scenario);
        assert!(title.contains("μ = 0.7"), "{title}");
        let mut fb = near.scenario.clone();
        fb.name = "feedback".into();
        fb.pursuer.kind = chauffeur::scenario::PursuerKind::Feedback;
        assert_eq!(paths_figure_name(&fb).1, "Fig. 4: paths, pursuer on μ = 0.7 by feedback linearization (Stage 2)");
    }
}
