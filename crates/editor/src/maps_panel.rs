//! The bone map window: each character's profile bones with the joint that plays them,
//! unmapped bones flagged; pick another joint, apply (the scene reloads with the edited maps)
//! and save the map for next time.

use super::document::Side;
use super::state::TangentApp;
use std::path::Path;
use tangent_core::retarget::scene::MapOverride;
use tangent_core::rig::bone_map::BoneMap;
use tangent_core::rig::{ProfileBone, Skeleton};

pub fn window(app: &mut TangentApp, ctx: &egui::Context) {
    let mut open = app.show_maps;
    egui::Window::new("Bone maps")
        .open(&mut open)
        .default_width(660.0)
        .vscroll(true)
        .show(ctx, |ui| {
            let Some(doc) = &app.doc else {
                ui.weak("no scene");
                return;
            };
            let scene = doc.loaded.scene.clone();
            let mut save_request = None;
            // The actions first, so they stay in view above the long lists.
            let changed = [&scene.source_map, &scene.target_map]
                .iter()
                .zip(&app.map_edit)
                .any(|(m, e)| e.as_ref().is_some_and(|e| e != *m));
            if ui
                .add_enabled(changed, egui::Button::new("Apply maps (reload the scene)"))
                .clicked()
            {
                app.maps.source = app.map_edit[0].clone().map(MapOverride::Map);
                app.maps.target = app.map_edit[1].clone().map(MapOverride::Map);
                app.start_load(ctx);
            }
            ui.separator();
            ui.horizontal_top(|ui| {
                for (k, (side, skeleton, map)) in [
                    (Side::Source, &scene.source.skeleton, &scene.source_map),
                    (Side::Target, &scene.target.skeleton, &scene.target_map),
                ]
                .into_iter()
                .enumerate()
                {
                    ui.vertical(|ui| {
                        ui.strong(match side {
                            Side::Source => "Source",
                            Side::Target => "Target",
                        });
                        let edit = app.map_edit[k].get_or_insert_with(|| map.clone());
                        ui.horizontal(|ui| {
                            if ui.button("Re-detect").clicked() {
                                *edit = BoneMap::detect(skeleton);
                            }
                            if ui.button("Save map…").clicked() {
                                save_request = Some(side);
                            }
                        });
                        for problem in edit.check(skeleton) {
                            ui.colored_label(ui.visuals().warn_fg_color, problem);
                        }
                        map_grid(ui, k, skeleton, edit);
                    });
                }
            });
            if let Some(side) = save_request {
                app.dialog_save_map(side, ctx);
            }
        });
    app.show_maps = open;
}

/// One row per profile bone: its joint, chosen from the skeleton; unmapped ones in red.
fn map_grid(ui: &mut egui::Ui, k: usize, skeleton: &Skeleton, map: &mut BoneMap) {
    egui::Grid::new(("map", k))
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
                egui::ComboBox::from_id_salt(("joint", k, bone.index()))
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
                    map.set(bone, chosen);
                }
                ui.end_row();
            }
        });
}

/// Write the map of `side` (edited or as loaded) to `path`.
pub fn save_map(app: &mut TangentApp, side: Side, path: &Path) {
    let Some(doc) = &app.doc else { return };
    let s = &doc.loaded.scene;
    let (k, skeleton, loaded) = match side {
        Side::Source => (0, &s.source.skeleton, &s.source_map),
        Side::Target => (1, &s.target.skeleton, &s.target_map),
    };
    let map = app.map_edit[k].as_ref().unwrap_or(loaded);
    match tangent_core::io::bone_map_file::save_bone_map(map, skeleton, path) {
        Ok(()) => app.info(format!("saved bone map {}", path.display())),
        Err(e) => app.error(e.to_string()),
    }
}
