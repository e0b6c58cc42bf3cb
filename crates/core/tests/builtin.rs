//! The built-in bodies and motions in assets/: names resolve, bodies load with full bone
//! maps, and everything fits the size budget. No ../shared needed.

use std::path::Path;
use tangent_core::io::builtin::{self, Kind, BUILTINS};
use tangent_core::io::load;
use tangent_core::rig::BoneMap;

#[test]
fn every_builtin_body_loads_and_maps_every_profile_bone() {
    for (name, kind, _, _) in BUILTINS {
        if *kind != Kind::Body {
            continue;
        }
        let spec = format!("builtin:{name}");
        let a = load::load_character(Path::new(&spec)).unwrap_or_else(|e| panic!("{e}"));
        let c = &a.character;
        let map = BoneMap::detect(&c.skeleton);
        assert_eq!(map.unmapped(), vec![], "{spec}");
        assert!(
            c.skeleton.len() >= 20,
            "{spec}: {} joints",
            c.skeleton.len()
        );
        let tris = c.triangle_count();
        assert!(
            (10_000..=30_000).contains(&tris),
            "{spec}: {tris} triangles"
        );
        let (lo, _) = c.rest_bounds();
        assert!(lo.y.abs() < 0.01, "{spec}: feet at {}", lo.y);
    }
}

#[test]
fn builtin_bodies_differ_in_build() {
    let height = |n: &str| {
        load::load_character(Path::new(n))
            .unwrap()
            .character
            .height()
    };
    let (slim, heavy, child) = (
        height("builtin:slim"),
        height("builtin:heavy"),
        height("builtin:child"),
    );
    assert!(child < 0.8 * slim, "child {child} m vs slim {slim} m");
    // The heavy body is wider at the belly than the slim one.
    let width = |n: &str| {
        let c = load::load_character(Path::new(n)).unwrap().character;
        let (lo, hi) = c.rest_bounds();
        let y = lo.y + 0.6 * (hi.y - lo.y);
        let zs: Vec<f32> = c.meshes[0]
            .positions
            .iter()
            .filter(|p| (p.y - y).abs() < 0.02 && p.x.abs() < 0.12)
            .map(|p| p.z)
            .collect();
        zs.iter().copied().fold(f32::NEG_INFINITY, f32::max)
            - zs.iter().copied().fold(f32::INFINITY, f32::min)
    };
    let (ws, wh) = (width("builtin:slim"), width("builtin:heavy"));
    assert!(wh > 1.25 * ws, "belly depth heavy {wh} vs slim {ws}");
    let _ = heavy;
}

#[test]
fn unknown_builtin_is_an_error_listing_the_names() {
    let e = load::load_character(Path::new("builtin:giant"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("builtin:giant") && e.contains("builtin:slim") && e.contains("builtin:clap"),
        "{e}"
    );
}

#[test]
fn all_assets_stay_under_20_mb() {
    fn size(dir: &Path) -> u64 {
        std::fs::read_dir(dir)
            .map(|rd| {
                rd.flatten()
                    .map(|e| {
                        if e.path().is_dir() {
                            size(&e.path())
                        } else {
                            e.metadata().map(|m| m.len()).unwrap_or(0)
                        }
                    })
                    .sum()
            })
            .unwrap_or(0)
    }
    let total = size(&builtin::assets_dir());
    assert!(total < 20 * 1024 * 1024, "assets are {total} bytes");
}
