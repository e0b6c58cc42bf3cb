//! The timeline: play and pause (space), step (arrow keys), scrub, loop, speed; below it the
//! per-frame strip of penetration % and contact error for copy and solved. Clicking the strip
//! jumps to that frame, so the worst frames are one click away.

use super::state::TangentApp;
use egui_plot::{Legend, Line, Plot, VLine};

pub fn ui(app: &mut TangentApp, ui: &mut egui::Ui) {
    transport(app, ui);
    strip(app, ui);
}

fn transport(app: &mut TangentApp, ui: &mut egui::Ui) {
    let p = &mut app.playback;
    ui.horizontal(|ui| {
        if ui
            .button("|<")
            .on_hover_text("first frame (Home)")
            .clicked()
        {
            p.frame = 0;
        }
        if ui
            .button("<")
            .on_hover_text("previous frame (left arrow)")
            .clicked()
        {
            p.step(-1);
        }
        let label = if p.playing { "Pause" } else { "Play" };
        if ui.button(label).on_hover_text("space").clicked() {
            p.playing = !p.playing;
        }
        if ui
            .button(">")
            .on_hover_text("next frame (right arrow)")
            .clicked()
        {
            p.step(1);
        }
        if ui.button(">|").on_hover_text("last frame (End)").clicked() {
            p.frame = p.frames.saturating_sub(1);
        }
        ui.checkbox(&mut p.looping, "Loop");
        egui::ComboBox::from_id_salt("speed")
            .selected_text(format!("{}×", p.speed))
            .width(60.0)
            .show_ui(ui, |ui| {
                for s in [0.1, 0.25, 0.5, 1.0, 2.0] {
                    ui.selectable_value(&mut p.speed, s, format!("{s}×"));
                }
            });
        let last = p.frames.saturating_sub(1);
        ui.spacing_mut().slider_width = (ui.available_width() - 170.0).max(100.0);
        ui.add(egui::Slider::new(&mut p.frame, 0..=last).text("frame"));
        ui.weak(format!("{:.2} s", p.frame as f32 / p.fps));
    });
}

fn strip(app: &mut TangentApp, ui: &mut egui::Ui) {
    let Some(doc) = &app.doc else { return };
    let copy = &doc.perception().report.copy.per_frame;
    let solved = doc
        .solution
        .as_ref()
        .and_then(|s| s.measures.as_ref())
        .map(|m| &m.per_frame);
    let series = |v: &[f32]| -> Vec<[f64; 2]> {
        v.iter()
            .enumerate()
            .map(|(f, y)| [f as f64, *y as f64])
            .collect()
    };
    let frame = app.playback.frame;
    let mut clicked_frame = None;
    let h = ((ui.available_height() - 8.0) / 2.0).clamp(56.0, 160.0);
    let link = egui::Id::unique("strip_x");
    let copy_color = egui::Color32::from_rgb(217, 158, 128);
    let solved_color = egui::Color32::from_rgb(120, 200, 120);
    for (title, copy_v, solved_v) in [
        (
            "pen. %",
            Some(&copy.penetration_pct[..]),
            solved.map(|s| &s.penetration_pct[..]),
        ),
        (
            "contact",
            copy.contact_error.as_deref(),
            solved.and_then(|s| s.contact_error.as_deref()),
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
                if let Some(v) = copy_v {
                    plot.line(Line::new(format!("copy {title}"), series(v)).color(copy_color));
                }
                if let Some(v) = solved_v {
                    plot.line(Line::new(format!("solved {title}"), series(v)).color(solved_color));
                }
                plot.vline(VLine::new("frame", frame as f64).color(egui::Color32::WHITE));
                plot.pointer_coordinate()
            });
        if resp.response.clicked() || resp.response.dragged() {
            if let Some(p) = resp.inner {
                clicked_frame = Some(p.x.round().max(0.0) as usize);
            }
        }
    }
    if let Some(f) = clicked_frame {
        app.playback.frame = f.min(app.playback.frames.saturating_sub(1));
        app.playback.playing = false;
    }
}
