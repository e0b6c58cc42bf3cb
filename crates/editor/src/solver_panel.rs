//! The solver panel: perception settings (sensor density, pair selection), every loss weight,
//! iterations; Run, Stop, Reset to copy; progress, the loss curve per term, and the measures of
//! source, copy and solved. It reads the state and pushes commands.

use super::command::Command;
use super::state::{EditorState, Work};
use egui_plot::{Legend, Line, Plot};
use tangent_core::perception::{BodyPart, PartGroup};
use tangent_core::retarget::objective::{Term, Weights};
use tangent_core::retarget::problem::RetargetSettings;
use tangent_core::retarget::report::Measures;

pub fn ui(state: &EditorState, ui: &mut egui::Ui, out: &mut Vec<Command>) {
    ui.heading("Solver");
    run_controls(state, ui, out);
    ui.separator();
    measures_table(state, ui);
    ui.separator();
    loss_curve(state, ui);
    ui.separator();
    egui::CollapsingHeader::new("Overlays")
        .default_open(true)
        .show(ui, |ui| super::viewport::overlay_toggles(state, ui, out));
    // The sliders edit a copy; a change goes out as one command.
    let mut settings = state.settings().clone();
    egui::CollapsingHeader::new("Loss weights")
        .default_open(true)
        .show(ui, |ui| weights_ui(&mut settings.weights, ui));
    egui::CollapsingHeader::new("Sensors and pairs")
        .default_open(false)
        .show(ui, |ui| perception_ui(&mut settings, ui));
    egui::CollapsingHeader::new("Solver")
        .default_open(false)
        .show(ui, |ui| {
            let d = RetargetSettings::default();
            slider(
                ui,
                &mut settings.solve.iterations,
                1..=500,
                "Iterations",
                d.solve.iterations,
                false,
            );
            ui.checkbox(
                &mut settings.do_no_harm.enabled,
                "Do no harm: blend back frames worse than the copy",
            )
            .on_hover_text(
                "after a run, frames worse than the copy on any measure (beyond the \
                 tolerances of the preset's do_no_harm) are blended towards the copy",
            );
            if ui.button("Reset all settings").clicked() {
                settings = RetargetSettings::default();
            }
        });
    if settings != *state.settings() {
        out.push(Command::SetSettings(Box::new(settings)));
    }
}

fn run_controls(state: &EditorState, ui: &mut egui::Ui, out: &mut Vec<Command>) {
    let doc = state.doc();
    let running = state.solver().is_some() || state.run_pending();
    ui.horizontal(|ui| {
        let can_run = doc.is_some() && !running && !state.is_running(Work::Load);
        if ui
            .add_enabled(can_run, egui::Button::new("Run"))
            .on_hover_text("Optimise the target's motion from the current solution")
            .clicked()
        {
            out.push(Command::Run);
        }
        if ui
            .add_enabled(state.solver().is_some(), egui::Button::new("Stop"))
            .clicked()
        {
            out.push(Command::Stop);
        }
        let has_solution = doc.is_some_and(|d| d.solution.is_some());
        if ui
            .add_enabled(has_solution && !running, egui::Button::new("Reset to copy"))
            .clicked()
        {
            out.push(Command::ResetToCopy);
        }
    });
    if let Some(run) = state.solver().filter(|r| r.in_windows()) {
        let bar = match run.windows {
            None => egui::ProgressBar::new(0.0)
                .text("starting the windows…")
                .animate(true),
            Some(w) if w.landed >= w.windows => egui::ProgressBar::new(1.0)
                .text(format!(
                    "{} windows landed: checking the joined clip against the copy…",
                    w.windows
                ))
                .animate(true),
            Some(w) => {
                let text = if w.landed == 0 {
                    format!(
                        "solving {} frames in {} windows, the first in flight…",
                        w.frames, w.windows
                    )
                } else {
                    let left = w.elapsed_s / w.landed as f64 * (w.windows - w.landed) as f64;
                    format!(
                        "window {}/{} landed · {} frames · {:.1} s · about {left:.0} s left",
                        w.landed, w.windows, w.frames, w.elapsed_s
                    )
                };
                egui::ProgressBar::new(w.landed as f32 / w.windows.max(1) as f32).text(text)
            }
        };
        ui.add(bar);
    } else if let Some(run) = state.solver() {
        let total = run.iterations.max(1);
        let (it, loss, secs) = run.last.unwrap_or((run.iteration_offset, f64::NAN, 0.0));
        let done = it.saturating_sub(run.iteration_offset);
        let text = if run.last.is_none() && run.coarse_first() {
            "starting from a solve of every few frames…".to_string()
        } else if done == 0 {
            "starting…".to_string()
        } else {
            // At the cap at the latest: the solve usually converges sooner.
            let left = secs / done as f64 * total.saturating_sub(done) as f64;
            format!(
                "iteration {done}/{total} · loss {loss:.4} · {secs:.1} s · at most {left:.0} s left"
            )
        };
        ui.add(egui::ProgressBar::new(done as f32 / total as f32).text(text));
    } else if state.run_pending() {
        ui.add(
            egui::ProgressBar::new(0.0)
                .text("building sensors and pairs…")
                .animate(true),
        );
    } else if let Some(sol) = doc.and_then(|d| d.solution.as_ref()) {
        // The coarse solve it started from, when there was one.
        let coarse = |r: &tangent_core::retarget::solver::SolveResult| {
            let mut s = String::new();
            if r.coarse_iterations > 0 {
                s += &format!(" (+ {} on every few frames first)", r.coarse_iterations);
            }
            if sol.windows > 0 {
                s += &format!(" over {} windows", sol.windows);
            }
            s
        };
        match &sol.result {
            Some(r) if state.options().hide_timings => ui.label(format!(
                "solved: {} iterations{}, loss {} to {} ({:?})",
                r.iterations,
                coarse(r),
                loss(r.initial),
                loss(r.total),
                r.stop
            )),
            Some(r) => ui.label(format!(
                "solved: {} iterations{} in {:.1} s, loss {} to {} ({:?})",
                r.iterations,
                coarse(r),
                r.seconds,
                loss(r.initial),
                loss(r.total),
                r.stop
            )),
            None => ui.label(format!("stopped after {} iterations", sol.iterations)),
        };
        // What the check after the run took back (the strip shades those frames).
        if let Some(h) = &sol.harm {
            let frames = h.weight.len();
            match h.summary(frames) {
                Some(line) => {
                    ui.colored_label(ui.visuals().warn_fg_color, format!("Warning: {line}"));
                }
                None => {
                    ui.weak("checked against the copy: no frame is worse");
                }
            }
        }
    } else {
        ui.weak("not solved yet: the target shows the skeletal copy");
    }
    if let Some(line) = doc.and_then(|d| d.given_up().and_then(|g| g.summary())) {
        ui.colored_label(ui.visuals().warn_fg_color, format!("Warning: {line}"))
            .on_hover_text("shaded on the contact strip");
    }
}

/// One row per measure; columns Source, Copy, Solved.
fn measures_table(state: &EditorState, ui: &mut egui::Ui) {
    let Some(doc) = state.doc() else {
        ui.weak("loading…");
        return;
    };
    let report = &doc.perception().report;
    let solved = doc.solution.as_ref().and_then(|s| s.measures.as_ref());
    let measuring = state.is_running(Work::Measure);
    ui.strong("Measures");
    egui::Grid::new("measures")
        .striped(true)
        .num_columns(4)
        .show(ui, |ui| {
            ui.label("");
            ui.label("Source");
            ui.label("Copy");
            ui.label("Solved");
            ui.end_row();
            type Get = fn(&Measures) -> Option<f32>;
            let rows: [(&str, &str, Get); 12] = [
                ("Penetration", "%", |m| Some(m.penetration_pct)),
                ("Contact error", "", |m| m.contact_error),
                ("Pose change", "°", |m| m.pose_change_deg),
                ("Jitter", "m/s²", |m| Some(m.jitter)),
                ("Foot skating", "cm/s", |m| m.foot_skating_cm_s),
                ("Floating", "cm", |m| {
                    m.floor.as_ref().and_then(|f| f.floating_cm)
                }),
                ("Sinking", "cm", |m| {
                    m.floor.as_ref().and_then(|f| f.sinking_cm)
                }),
                ("Fidelity mean", "°", |m| {
                    m.fidelity.as_ref().map(|f| f.mean_deg)
                }),
                ("Fidelity p95", "°", |m| {
                    m.fidelity.as_ref().map(|f| f.p95_deg)
                }),
                ("Whole-body tilt", "°", |m| {
                    m.fidelity.as_ref().map(|f| f.tilt_deg)
                }),
                // Where it stands against the performer, in leg lengths (floats or sinks).
                ("Feet off the floor p95", "%", |m| {
                    m.fidelity
                        .as_ref()
                        .and_then(|f| f.placement.ground)
                        .map(|g| g.p95_pct)
                }),
                ("Hips height p95", "%", |m| {
                    m.fidelity
                        .as_ref()
                        .and_then(|f| f.placement.root_height)
                        .map(|g| g.p95_pct)
                }),
            ];
            for (name, unit, get) in rows {
                let help = match name {
                    "Feet off the floor p95" => Some(
                        "the lowest foot over the floor against the performer's, in % of leg \
                         length, over the frames the performer stands on its floor",
                    ),
                    "Hips height p95" => Some(
                        "the hips over the floor against the performer's, in % of leg length, \
                         over the frames the performer's feet leave its floor (– when they \
                         never do)",
                    ),
                    _ => None,
                };
                let label = ui.label(name);
                if let Some(help) = help {
                    label.on_hover_text(help);
                }
                let cell = |ui: &mut egui::Ui, m: Option<&Measures>, key: &str| {
                    let text = match m.and_then(get) {
                        Some(v) => format!("{v:.2}{unit}"),
                        None => "–".into(),
                    };
                    ui.label(text).on_hover_text(key.to_string());
                };
                cell(ui, Some(&report.source), "source");
                cell(ui, Some(&report.copy), "copy");
                if solved.is_none() && measuring {
                    ui.spinner();
                } else {
                    cell(ui, solved, "solved");
                }
                ui.end_row();
            }
        });
    // Fidelity: bone directions against the performer (source: the motion worn by the source
    // body; copy and solved: on the target). A warning names the worst bones.
    for (name, m) in [
        ("source", Some(&report.source)),
        ("copy", Some(&report.copy)),
        ("solved", solved),
    ] {
        if let Some(w) = m
            .and_then(|m| m.fidelity.as_ref())
            .and_then(tangent_core::retarget::report::fidelity_warning)
        {
            ui.colored_label(
                ui.visuals().warn_fg_color,
                format!("Warning: the {name} {w}"),
            );
        }
    }
    ui.weak(format!(
        "reference: {} · faces {} at frame 0",
        report.references.performer, report.facing.performer
    ))
    .on_hover_text(format!(
        "source: {}\ntarget: {}\n{}",
        report.references.source,
        report.references.target,
        report.notes.join("\n")
    ));
    ui.weak(format!(
        "{} pairs ({} hand contacts) · {} sensors, {} valid on source, {} on target",
        report.pairs,
        report.contact_pairs,
        report.sensors.total,
        report.sensors.source_valid,
        report.sensors.target_valid
    ));
}

/// The loss per term over iterations, log scale.
fn loss_curve(state: &EditorState, ui: &mut egui::Ui) {
    let Some(doc) = state.doc() else { return };
    if doc.history.is_empty() {
        return;
    }
    let log = |v: f64| v.max(1e-9).log10();
    Plot::new("loss")
        .height(190.0)
        .legend(
            Legend::default()
                .text_style(egui::TextStyle::Small)
                .background_alpha(0.5),
        )
        .y_axis_label("log10 loss")
        .x_axis_label("iteration")
        .allow_scroll(false)
        .show(ui, |plot| {
            let total: Vec<[f64; 2]> = doc
                .history
                .iter()
                .map(|p| [p.iteration as f64, log(p.total)])
                .collect();
            plot.line(Line::new("total", total).width(2.0));
            for t in Term::ALL {
                let name = t.name();
                if doc.history.iter().all(|p| p.terms[t] <= 0.0) {
                    continue;
                }
                let pts: Vec<[f64; 2]> = doc
                    .history
                    .iter()
                    .map(|p| [p.iteration as f64, log(p.terms[t])])
                    .collect();
                plot.line(Line::new(name, pts));
            }
        });
}

/// A slider with the default in its hover text and a `default` button beside it that puts it
/// back. `log`: logarithmic, with three decimals (the loss weights).
fn slider<N>(
    ui: &mut egui::Ui,
    v: &mut N,
    range: std::ops::RangeInclusive<N>,
    label: &str,
    default: N,
    log: bool,
) where
    N: egui::emath::Numeric + std::fmt::Display,
{
    ui.horizontal(|ui| {
        // A preset or session may hold values past the slider's range: showing them must
        // not change them.
        let mut s = egui::Slider::new(v, range)
            .text(label)
            .clamping(egui::SliderClamping::Never);
        if log {
            s = s
                .logarithmic(true)
                .custom_formatter(|x, _| format!("{x:.3}"));
        }
        ui.add(s);
        // The default, always in view; pressing it puts the value back.
        if ui
            .add_enabled(
                *v != default,
                egui::Button::new(format!("default {default}")).small(),
            )
            .on_hover_text("reset to the default")
            .clicked()
        {
            *v = default;
        }
    });
}

fn weights_ui(w: &mut Weights, ui: &mut egui::Ui) {
    let d = Weights::default();
    // 0 switches a term off; the log slider's lowest value stands for it.
    type Field = fn(&mut Weights) -> &mut f64;
    let rows: [(&str, Field, f64); 8] = [
        ("DMI", |w| &mut w.dmi, d.dmi),
        ("End effectors", |w| &mut w.end_effector, d.end_effector),
        ("Closeness", |w| &mut w.closeness, d.closeness),
        ("Contact", |w| &mut w.contact, d.contact),
        ("Penetration", |w| &mut w.penetration, d.penetration),
        ("Smoothness", |w| &mut w.smoothness, d.smoothness),
        ("Foot plant", |w| &mut w.foot, d.foot),
        ("Trust region", |w| &mut w.trust, d.trust),
    ];
    for (label, get, default) in rows {
        slider(ui, get(w), 0.0..=2000.0, label, default, true);
    }
}

fn perception_ui(s: &mut RetargetSettings, ui: &mut egui::Ui) {
    let d = RetargetSettings::default();
    let ps = &mut s.perception;
    ui.label("Sensor density (per bone)");
    slider(
        ui,
        &mut ps.sensors.l_count,
        1..=12,
        "along the bone",
        d.perception.sensors.l_count,
        false,
    );
    slider(
        ui,
        &mut ps.sensors.phi_count,
        1..=16,
        "around the bone",
        d.perception.sensors.phi_count,
        false,
    );
    ui.separator();
    ui.label("Pair selection: which parts observe which");
    pair_grid(&mut ps.pairs.groups, ui);
    if ui.small_button("Paper's groups").clicked() {
        ps.pairs.groups = tangent_core::perception::PairSettings::paper_groups();
    }
    slider(
        ui,
        &mut ps.pairs.targets_per_part,
        1..=60,
        "L (targets per part)",
        d.perception.pairs.targets_per_part,
        false,
    );
    slider(
        ui,
        &mut ps.pairs.nearest_share,
        0.0..=1.0,
        "nearest share",
        d.perception.pairs.nearest_share,
        false,
    );
    slider(
        ui,
        &mut ps.contact_radius_arm_diameters,
        0.1..=3.0,
        "contact radius (arm diameters)",
        d.perception.contact_radius_arm_diameters,
        false,
    );
    ui.weak("Changing these rebuilds sensors and pairs in the background.");
}

/// A checkbox per (observer part, target part).
fn pair_grid(groups: &mut Vec<PartGroup>, ui: &mut egui::Ui) {
    let short = |p: BodyPart| match p {
        BodyPart::LeftArm => "L arm",
        BodyPart::RightArm => "R arm",
        BodyPart::LeftLeg => "L leg",
        BodyPart::RightLeg => "R leg",
        BodyPart::Torso => "torso",
        BodyPart::Head => "head",
    };
    egui::Grid::new("pair_grid").num_columns(7).show(ui, |ui| {
        ui.weak("observer sees:");
        for t in BodyPart::ALL {
            ui.weak(short(t));
        }
        ui.end_row();
        for o in BodyPart::ALL {
            ui.label(short(o));
            for t in BodyPart::ALL {
                if o == t {
                    ui.label("");
                    continue;
                }
                let mut on = groups
                    .iter()
                    .any(|g| g.observer == o && g.targets.contains(&t));
                let resp = ui.checkbox(&mut on, "").on_hover_text(format!(
                    "{} observes {}",
                    o.name(),
                    t.name()
                ));
                if resp.changed() {
                    set_pair(groups, o, t, on);
                }
            }
            ui.end_row();
        }
    });
}

/// Switch "observer sees target" on or off, keeping groups tidy (no empty groups).
pub fn set_pair(groups: &mut Vec<PartGroup>, observer: BodyPart, target: BodyPart, on: bool) {
    match groups.iter_mut().find(|g| g.observer == observer) {
        Some(g) => {
            g.targets.retain(|t| *t != target);
            if on {
                g.targets.push(target);
            }
        }
        None if on => groups.push(PartGroup {
            observer,
            targets: vec![target],
        }),
        None => {}
    }
    groups.retain(|g| !g.targets.is_empty());
}

/// A loss to four places, or "–" where it was not evaluated (a solve cancelled during its
/// first evaluation).
fn loss(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4}")
    } else {
        "–".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_loss_not_evaluated_reads_as_a_dash() {
        assert_eq!(loss(0.123456), "0.1235");
        assert_eq!(loss(f64::NAN), "–");
    }

    #[test]
    fn pair_switches_add_and_remove_targets() {
        let mut g = tangent_core::perception::PairSettings::paper_groups();
        set_pair(&mut g, BodyPart::LeftArm, BodyPart::Head, false);
        assert!(!g
            .iter()
            .any(|x| x.observer == BodyPart::LeftArm && x.targets.contains(&BodyPart::Head)));
        set_pair(&mut g, BodyPart::Head, BodyPart::Torso, true);
        assert!(g
            .iter()
            .any(|x| x.observer == BodyPart::Head && x.targets == [BodyPart::Torso]));
        set_pair(&mut g, BodyPart::Head, BodyPart::Torso, false);
        assert!(
            !g.iter().any(|x| x.observer == BodyPart::Head),
            "empty groups go"
        );
    }
}
