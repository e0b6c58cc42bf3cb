//! A picture of a character's sensors at rest: a short line along each valid sensor's
//! normal, coloured by body part (alternate bones lighter and darker), front and
//! three-quarter views side by side.

use super::raster::{pose_character, render, Camera, Line};
use glam::Vec3;
use image::RgbImage;
use tangent_core::perception::{BodyPart, SensorSet};
use tangent_core::rig::{Character, ProfileBone};

/// The colour of a bone's sensors.
pub fn part_colour(b: ProfileBone) -> [u8; 3] {
    use BodyPart::*;
    let base: [f32; 3] = match BodyPart::of(b) {
        Some(LeftArm) => [235.0, 70.0, 60.0],
        Some(RightArm) => [60.0, 140.0, 240.0],
        Some(LeftLeg) => [245.0, 170.0, 40.0],
        Some(RightLeg) => [40.0, 210.0, 210.0],
        Some(Torso) => [80.0, 200.0, 80.0],
        Some(Head) => [200.0, 90.0, 230.0],
        None => [200.0, 200.0, 200.0],
    };
    let k = if b.index().is_multiple_of(2) {
        1.0
    } else {
        0.6
    };
    base.map(|c| (c * k) as u8)
}

/// Front and three-quarter views (each `width × height`) of `character` at rest with its sensors.
pub fn sensors_image(
    character: &Character,
    sensors: &SensorSet,
    width: u32,
    height: u32,
) -> RgbImage {
    let posed = pose_character(character, &character.skeleton.global_rest);
    let (lo, hi) = character.rest_bounds();
    // Stand the body on the floor (origins are often at the hips).
    let lift = Vec3::new(0.0, -lo.y, 0.0);
    let meshes = posed.draw_meshes(character, [0.75, 0.72, 0.68], lift);
    let len = 0.035 * character.height();
    let lines: Vec<Line> = sensors
        .sensors
        .iter()
        .filter(|s| s.valid)
        .map(|s| {
            let p = s.rest_position + lift;
            Line::new(p, p + s.rest_frame.z_axis * len, part_colour(s.bone))
                .with_width(2.0)
                .with_depth_test(true)
        })
        .collect();
    let (lo, hi) = (lo + lift - Vec3::splat(len), hi + lift + Vec3::splat(len));
    let front = render(&meshes, &lines, &Camera::front(lo, hi), width, height);
    let quarter = render(
        &meshes,
        &lines,
        &Camera::three_quarter(lo, hi),
        width,
        height,
    );
    let mut img = RgbImage::new(2 * width, height);
    image::imageops::replace(&mut img, &front, 0, 0);
    image::imageops::replace(&mut img, &quarter, width as i64, 0);
    img
}
