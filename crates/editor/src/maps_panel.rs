//! The bone map window: each character's profile bones with the joint that plays them,
//! unmapped bones flagged; pick another joint, apply (the scene reloads with the edited maps)
//! and save the map for next time. The edits are the state's (and undoable); the window owns
//! only whether it is open.

use super::command::Command;
use super::document::Side;
use super::files::Dialogs;
use super::state::{EditorState, Work};
use tangent_core::rig::bone_map::{BoneMap, Severity};
use tangent_core::rig::{ProfileBone, Skeleton};

/// The window's own state.
#[derive(Clone, Debug, Default)]
pub struct MapsWindow {
    pub open: bool,
}

pub fn window(
    state: &EditorState,
    win: &mut MapsWindow,
    ctx: &egui::Context,
    dialogs: &mut Dialogs,
    out: &mut Vec<Command>,
) {
    egui::Window::new("Bone maps")
        .open(&mut win.open)
        .default_width(660.0)
        .vscroll(true)
        .show(ctx, |ui| {
            let Some(doc) = state.doc() else {
                ui.weak("no scene");
                return;
            };
            // The actions first, so they stay in view above the long lists.
            let loading = state.is_running(Work::Load);
            if ui
                .add_enabled(
                    state.maps_edited() && !loading,
                    egui::Button::new("Apply maps (reload the scene)"),
                )
                .on_disabled_hover_text(if loading {
                    "wait for the scene being loaded"
                } else {
                    "no map was changed"
                })
                .clicked()
            {
                out.push(Command::ApplyMaps);
            }
            ui.separator();
            ui.horizontal_top(|ui| {
                for side in [Side::Source, Side::Target] {
                    let (skeleton, loaded) = doc.side(side);
                    let map = state.map_draft(side).unwrap_or(loaded);
                    ui.vertical(|ui| {
                        ui.strong(match side {
                            Side::Source => "Source",
                            Side::Target => "Target",
                        });
                        ui.horizontal(|ui| {
                            if ui.button("Re-detect").clicked() {
                                out.push(Command::RedetectMap(side));
                            }
                            if ui
                                .add_enabled(!dialogs.is_open(), egui::Button::new("Save map…"))
                                .clicked()
                            {
                                dialogs.save_map(side);
                            }
                        });
                        // Errors refuse the scene when the maps are applied; warnings
                        // are noted.
                        for finding in map.check(skeleton) {
                            let (colour, tag) = match finding.severity {
                                Severity::Error => (ui.visuals().error_fg_color, "error"),
                                Severity::Warning => (ui.visuals().warn_fg_color, "warning"),
                            };
                            ui.colored_label(colour, format!("{tag}: {}", finding.message));
                        }
                        map_grid(ui, side, skeleton, map, out);
                    });
                }
            });
        });
}

/// One row per profile bone: its joint, chosen from the skeleton; unmapped ones in red.
fn map_grid(
    ui: &mut egui::Ui,
    side: Side,
    skeleton: &Skeleton,
    map: &BoneMap,
    out: &mut Vec<Command>,
) {
    egui::Grid::new(("map", side as usize))
        .striped(true)
        .num_columns(2)
        .show(ui, |ui| {
            for bone in ProfileBone::ALL {
                let joint = map.get(bone);
                if joint.is_none() {
                    ui.colored_label(ui.visuals().error_fg_color, format!("! {}", bone.name()))
                        .on_hover_text("unmapped: this bone gets no sensors and no variables");
                } else {
                    ui.label(bone.name());
                }
                let name = joint.map_or("— unmapped —".to_string(), |j| {
                    skeleton.names[j].clone()
                });
                let mut chosen = joint;
                egui::ComboBox::from_id_salt(("joint", side as usize, bone.index()))
                    .selected_text(name)
                    .width(180.0)
                    .height(300.0)
                    .show_ui(ui, |ui| {
                        ui.selectable_value(&mut chosen, None, "— unmapped —");
                        for (j, n) in skeleton.names.iter().enumerate() {
                            ui.selectable_value(&mut chosen, Some(j), n);
                        }
                    });
                if chosen != joint {
                    out.push(Command::SetMapJoint {
                        side,
                        bone,
                        joint: chosen,
                    });
                }
                ui.end_row();
            }
        });
}
