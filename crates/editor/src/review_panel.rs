//! The review queue's window: a batch's jobs with their measures (copy / solved), sorted and
//! filtered; selecting one opens it in the views, where it can be rerun with other settings;
//! Accept and Mark for fix are saved beside the summary ([`super::review`]). The window owns
//! only how the list is sorted and filtered.

use super::command::Command;
use super::review::{Order, Review, Show, Verdict};
use super::state::{EditorState, Work};
use tangent_core::batch::summary::{Row, Status};

/// The window's own state.
#[derive(Default)]
pub struct ReviewWindow {
    pub show: Show,
    pub filter: String,
    pub order: Order,
    /// The shown thumbnail's texture, for the image it was made from.
    texture: Option<(std::sync::Arc<image::RgbaImage>, egui::TextureHandle)>,
}

/// `copy / solved` of one measure, or a dash.
fn pair(
    row: &Row,
    get: impl Fn(&tangent_core::batch::summary::RowMeasures) -> Option<f64>,
) -> String {
    let v = |m: Option<&tangent_core::batch::summary::RowMeasures>| {
        m.and_then(&get)
            .map_or("–".to_string(), |x| format!("{x:.2}"))
    };
    format!("{} / {}", v(row.copy.as_ref()), v(row.solved.as_ref()))
}

fn status(row: &Row) -> &'static str {
    match row.status {
        Status::Done => "done",
        Status::Skipped => "done before",
        Status::Failed => "failed",
    }
}

pub fn window(
    state: &EditorState,
    win: &mut ReviewWindow,
    ctx: &egui::Context,
    out: &mut Vec<Command>,
) {
    let Some(review) = state.review() else { return };
    let mut open = true;
    egui::Window::new("Batch review")
        .open(&mut open)
        .default_width(720.0)
        .default_height(420.0)
        .show(ctx, |ui| contents(state, review, win, ui, out));
    if !open {
        out.push(Command::CloseBatch);
    }
}

fn contents(
    state: &EditorState,
    review: &Review,
    win: &mut ReviewWindow,
    ui: &mut egui::Ui,
    out: &mut Vec<Command>,
) {
    let s = &review.summary;
    let folder = review.folder.file_name().map_or_else(
        || review.folder.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    ui.label(format!(
        "{folder} · {} jobs: {} done, {} done before, {} failed · {} reviewed",
        s.rows.len(),
        s.counts.done,
        s.counts.skipped,
        s.counts.failed,
        review.reviewed()
    ))
    .on_hover_text(review.folder.display().to_string());
    ui.horizontal(|ui| {
        ui.label("Show");
        egui::ComboBox::from_id_salt("review_show")
            .selected_text(win.show.label())
            .show_ui(ui, |ui| {
                for v in Show::ALL {
                    ui.selectable_value(&mut win.show, v, v.label());
                }
            });
        ui.label("Sort");
        egui::ComboBox::from_id_salt("review_order")
            .selected_text(win.order.label())
            .show_ui(ui, |ui| {
                for v in Order::ALL {
                    ui.selectable_value(&mut win.order, v, v.label());
                }
            })
            .response
            .on_hover_text(&s.order);
        ui.label("Filter");
        ui.add(egui::TextEdit::singleline(&mut win.filter).desired_width(140.0));
    });
    let visible = review.visible(win.show, &win.filter, win.order);
    let loading = state.is_running(Work::Load);
    ui.horizontal(|ui| {
        let selected = review.selected;
        // Marked only once it is open in the views.
        let has = selected.is_some() && !loading;
        if ui
            .add_enabled(has, egui::Button::new("Accept"))
            .on_hover_text("the result is good (saved in the batch's review.json)")
            .clicked()
        {
            out.extend(selected.map(|i| Command::MarkBatchJob(i, Some(Verdict::Accepted))));
        }
        if ui
            .add_enabled(has, egui::Button::new("Mark for fix"))
            .clicked()
        {
            out.extend(selected.map(|i| Command::MarkBatchJob(i, Some(Verdict::Fix))));
        }
        if ui
            .add_enabled(has, egui::Button::new("Clear mark"))
            .clicked()
        {
            out.extend(selected.map(|i| Command::MarkBatchJob(i, None)));
        }
        // The next job in the list not reviewed yet, after the one open.
        let after = selected.and_then(|i| visible.iter().position(|&v| v == i));
        let next = visible
            .iter()
            .enumerate()
            .filter(|(k, _)| after.is_none_or(|a| *k > a))
            .map(|(_, &i)| i)
            .find(|&i| review.verdict(i).is_none());
        if ui
            .add_enabled(
                next.is_some() && !loading,
                egui::Button::new("Next not reviewed"),
            )
            .clicked()
        {
            out.extend(next.map(Command::OpenBatchJob));
        }
    });
    thumbnail(review, win, ui);
    ui.separator();
    // Fixed columns, and only the rows in view are laid out: a library's batch has thousands.
    const COLUMNS: [(&str, f32); 7] = [
        ("mark", 64.0),
        ("job", 150.0),
        ("status", 80.0),
        ("penetration % copy / solved", 170.0),
        ("contact error copy / solved", 170.0),
        ("pose change °", 90.0),
        ("s", 50.0),
    ];
    let cell = |ui: &mut egui::Ui, k: usize, text: egui::WidgetText| {
        ui.add_sized(
            [COLUMNS[k].1, ui.spacing().interact_size.y],
            egui::Label::new(text).truncate(),
        )
    };
    ui.horizontal(|ui| {
        for (k, (h, _)) in COLUMNS.iter().enumerate() {
            cell(ui, k, egui::RichText::new(*h).strong().into());
        }
    });
    if visible.is_empty() {
        ui.weak("no job matches");
    }
    let row_height = ui.spacing().interact_size.y + ui.spacing().item_spacing.y;
    egui::ScrollArea::vertical().show_rows(ui, row_height, visible.len(), |ui, range| {
        for &i in &visible[range] {
            let row = &s.rows[i];
            ui.horizontal(|ui| {
                cell(ui, 0, review.verdict(i).map_or("", Verdict::label).into());
                let picked = review.selected == Some(i);
                let label = ui
                    .add_enabled_ui(!loading, |ui| {
                        ui.add_sized(
                            [COLUMNS[1].1, ui.spacing().interact_size.y],
                            egui::Button::selectable(picked, &row.id),
                        )
                    })
                    .inner
                    .on_hover_text(format!(
                        "{} wearing {} onto {}",
                        row.source_file, row.motion_file, row.target_file
                    ));
                if label.clicked() && !picked {
                    out.push(Command::OpenBatchJob(i));
                }
                let st = cell(ui, 2, status(row).into());
                if let Some(e) = &row.error {
                    st.on_hover_text(e);
                }
                cell(ui, 3, pair(row, |m| Some(m.penetration_pct)).into());
                cell(ui, 4, pair(row, |m| m.contact_error).into());
                let pose = row
                    .solved
                    .as_ref()
                    .and_then(|m| m.pose_change_deg)
                    .map_or("–".into(), |x| format!("{x:.1}"));
                cell(ui, 5, pose.into());
                cell(
                    ui,
                    6,
                    row.seconds.map_or("–".into(), |x| format!("{x:.1}")).into(),
                );
            });
        }
    });
}

/// The selected job's thumbnail (the copy's worst frame, copy beside solved), once read.
fn thumbnail(review: &Review, win: &mut ReviewWindow, ui: &mut egui::Ui) {
    let Some((row, img)) = review
        .thumbnail
        .as_ref()
        .filter(|(row, _)| review.selected == Some(*row))
    else {
        return;
    };
    if win
        .texture
        .as_ref()
        .is_none_or(|(shown, _)| !std::sync::Arc::ptr_eq(shown, img))
    {
        let size = [img.width() as usize, img.height() as usize];
        let color = egui::ColorImage::from_rgba_unmultiplied(size, img.as_raw());
        let tex = ui
            .ctx()
            .load_texture("batch thumbnail", color, egui::TextureOptions::LINEAR);
        win.texture = Some((img.clone(), tex));
    }
    if let Some((_, tex)) = &win.texture {
        let size = tex.size_vec2();
        let scale = (ui.available_width().min(480.0) / size.x).min(1.0);
        let frame = review.summary.rows[*row]
            .thumbnail_frame
            .map_or(String::new(), |f| format!(" (frame {f})"));
        ui.image((tex.id(), size * scale))
            .on_hover_text(format!("the copy's worst frame{frame}: copy beside solved"));
    }
}
