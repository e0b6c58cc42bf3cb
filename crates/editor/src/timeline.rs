//! The timeline: play and pause (space), step (arrow keys), scrub, loop, speed; below it the
//! per-frame strip of penetration %, contact error and the lowest foot point's height (cm) for
//! copy and solved. Shaded on it: the
//! frames the do-no-harm check blended towards the copy (on the penetration plot) and the
//! frames with source contacts given up as out of reach (on the contact plot). Clicking the
//! strip jumps to that frame, so the worst frames are one click away.

use super::command::Command;
use super::state::EditorState;
use egui_plot::{Legend, Line, Plot, Span, VLine};

pub fn ui(state: &EditorState, ui: &mut egui::Ui, out: &mut Vec<Command>) {
    transport(state, ui, out);
    strip(state, ui, out);
}

fn transport(state: &EditorState, ui: &mut egui::Ui, out: &mut Vec<Command>) {
    let p = state.playback();
    ui.horizontal(|ui| {
        if ui
            .button("|<")
            .on_hover_text("first frame (Home)")
            .clicked()
        {
            out.push(Command::Seek(0));
        }
        if ui
            .button("<")
            .on_hover_text("previous frame (left arrow)")
            .clicked()
        {
            out.push(Command::Step(-1));
        }
        let label = if p.playing { "Pause" } else { "Play" };
        if ui.button(label).on_hover_text("space").clicked() {
            out.push(Command::TogglePlay);
        }
        if ui
            .button(">")
            .on_hover_text("next frame (right arrow)")
            .clicked()
        {
            out.push(Command::Step(1));
        }
        if ui.button(">|").on_hover_text("last frame (End)").clicked() {
            out.push(Command::Seek(Command::LAST_FRAME));
        }
        let mut looping = p.looping;
        if ui.checkbox(&mut looping, "Loop").changed() {
            out.push(Command::SetLooping(looping));
        }
        let mut speed = p.speed;
        egui::ComboBox::from_id_salt("speed")
            .selected_text(format!("{}×", p.speed))
            .width(60.0)
            .show_ui(ui, |ui| {
                for s in [0.1, 0.25, 0.5, 1.0, 2.0] {
                    ui.selectable_value(&mut speed, s, format!("{s}×"));
                }
            });
        if speed != p.speed {
            out.push(Command::SetSpeed(speed));
        }
        let last = p.frames.saturating_sub(1);
        ui.spacing_mut().slider_width = (ui.available_width() - 170.0).max(100.0);
        let mut frame = p.frame;
        if ui
            .add(egui::Slider::new(&mut frame, 0..=last).text("frame"))
            .changed()
        {
            out.push(Command::Seek(frame));
        }
        ui.weak(format!("{:.2} s", p.frame as f32 / p.fps));
    });
}

fn strip(state: &EditorState, ui: &mut egui::Ui, out: &mut Vec<Command>) {
    let Some(doc) = state.doc() else { return };
    let copy = &doc.perception().report.copy.per_frame;
    let solved = doc
        .solution
        .as_ref()
        .and_then(|s| s.measures.as_ref())
        .map(|m| &m.per_frame);
    // Frame runs to shade, per plot: (first, one past the last, hover text).
    let blended: Vec<(usize, usize, String)> = doc
        .solution
        .as_ref()
        .and_then(|s| s.harm.as_ref())
        .map(|h| {
            h.blended
                .iter()
                .map(|r| {
                    let why: Vec<&str> = r.why.iter().map(|w| w.describe()).collect();
                    (
                        r.start,
                        r.end,
                        format!(
                            "blended towards the copy (weight down to {:.2}): {}",
                            r.min_weight,
                            why.join("; ")
                        ),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    let given_up: Vec<(usize, usize, String)> = doc
        .given_up()
        .map(|g| g.frames.as_slice())
        .unwrap_or_default()
        .iter()
        .map(|&(a, b)| {
            (
                a,
                b,
                "contact given up: out of the target's reach".to_string(),
            )
        })
        .collect();
    let series = |v: &[f32]| -> Vec<[f64; 2]> {
        v.iter()
            .enumerate()
            .map(|(f, y)| [f as f64, *y as f64])
            .collect()
    };
    let frame = state.playback().frame;
    let mut clicked_frame = None;
    // Three plots share the panel's height, spacing included, so that they never ask the
    // panel to grow (a growing panel would change the views' size every frame).
    let gap = ui.spacing().item_spacing.y;
    let h = ((ui.available_height() - 3.0 * gap) / 3.0)
        .floor()
        .clamp(36.0, 160.0);
    let link = egui::Id::unique("strip_x");
    let copy_color = egui::Color32::from_rgb(217, 158, 128);
    let solved_color = egui::Color32::from_rgb(120, 200, 120);
    let no_spans: Vec<(usize, usize, String)> = Vec::new();
    let shade = egui::Color32::from_rgba_unmultiplied(230, 200, 60, 40);
    for (title, copy_v, solved_v, spans) in [
        (
            "pen. %",
            Some(&copy.penetration_pct[..]),
            solved.map(|s| &s.penetration_pct[..]),
            &blended,
        ),
        (
            "contact",
            copy.contact_error.as_deref(),
            solved.and_then(|s| s.contact_error.as_deref()),
            &given_up,
        ),
        (
            "foot cm",
            Some(&copy.lowest_foot_cm[..]).filter(|v| !v.is_empty()),
            solved
                .map(|s| &s.lowest_foot_cm[..])
                .filter(|v| !v.is_empty()),
            &no_spans,
        ),
    ] {
        let resp = Plot::new(title)
            .height(h)
            .link_axis(link, [true, false])
            .legend(Legend::default())
            .y_axis_label(title)
            .allow_scroll(false)
            .allow_drag(false)
            .allow_zoom(false)
            .allow_boxed_zoom(false)
            .show_x(true)
            .show(ui, |plot| {
                for (a, b, text) in spans {
                    plot.span(
                        Span::new(text.clone(), (*a as f64 - 0.5)..=(*b as f64 - 0.5))
                            .fill(shade)
                            .border_width(0.0),
                    );
                }
                if let Some(v) = copy_v {
                    plot.line(Line::new(format!("copy {title}"), series(v)).color(copy_color));
                }
                if let Some(v) = solved_v {
                    plot.line(Line::new(format!("solved {title}"), series(v)).color(solved_color));
                }
                plot.vline(VLine::new("", frame as f64).color(egui::Color32::WHITE));
                plot.pointer_coordinate()
            });
        if resp.response.clicked() || resp.response.dragged() {
            if let Some(p) = resp.inner {
                clicked_frame = Some(p.x.round().max(0.0) as usize);
            }
        }
    }
    if let Some(f) = clicked_frame {
        out.push(Command::Seek(f));
        out.push(Command::Play(false));
    }
}
