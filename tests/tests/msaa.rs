//! Multisampled anti-aliasing of the camera view against the analytic coverage of the
//! same triangles: a white emissive square turned 20° over black, rendered with the
//! Clamp tone map, so a pixel's linear value is the share of it the square covers. At
//! `msaa=4` the edge pixels match the exact area of the square inside each pixel (the
//! polygon clipped to the pixel); at `msaa=1` every pixel is all or nothing.

use engine::glam::{Vec2, Vec3};
use engine::scene::{parse_scene, Scene};
use scene_tests::{out_dir, require_gpu, srgb_to_linear};
use std::path::Path;

const SIZE: (u32, u32) = (96, 64);

fn square_scene(msaa: u32) -> Scene {
    let text = format!(
        r#"(
    settings: (tonemap: Clamp, msaa: {msaa}, ambient: (intensity: 0.0)),
    entities: [
        (
            name: "square",
            transform: (rotation_deg: (90.0, 0.0, 20.0), scale: (1.2, 1.0, 1.2)),
            mesh: Some(Primitive(Plane)),
            material: Some((base_color: Some((0.0, 0.0, 0.0, 1.0)), emissive: Some((1.0, 1.0, 1.0)), double_sided: Some(true))),
        ),
        (name: "camera", transform: (translation: (0.0, 0.0, 3.0), look_at: Some((0.0, 0.0, 0.0))), camera: Some((fov_y_deg: 40.0))),
    ],
)"#
    );
    let path = Path::new("msaa_square.ron");
    Scene::from_file(path, &parse_scene(path, &text).unwrap()).unwrap()
}

/// Area of the convex polygon `poly` inside the axis-aligned square [x, x+1] x [y, y+1]
/// (Sutherland-Hodgman against its four edges, then the shoelace formula).
fn area_in_pixel(poly: &[Vec2], x: f32, y: f32) -> f32 {
    let mut points = poly.to_vec();
    let edges: [(Vec2, f32); 4] = [
        (Vec2::X, x),
        (Vec2::NEG_X, -(x + 1.0)),
        (Vec2::Y, y),
        (Vec2::NEG_Y, -(y + 1.0)),
    ];
    for (normal, offset) in edges {
        let inside = |p: Vec2| p.dot(normal) >= offset;
        let mut clipped = Vec::new();
        for i in 0..points.len() {
            let (a, b) = (points[i], points[(i + 1) % points.len()]);
            if inside(a) {
                clipped.push(a);
            }
            if inside(a) != inside(b) {
                let t = (offset - a.dot(normal)) / (b - a).dot(normal);
                clipped.push(a + (b - a) * t);
            }
        }
        points = clipped;
        if points.is_empty() {
            return 0.0;
        }
    }
    let twice: f32 = (0..points.len())
        .map(|i| points[i].perp_dot(points[(i + 1) % points.len()]))
        .sum();
    twice.abs() * 0.5
}

/// Per pixel (row-major), the share of it the square covers.
fn coverage(scene: &Scene) -> Vec<f32> {
    let view = scene_tests::camera_view(scene, None, SIZE).unwrap();
    let square = scene_tests::entity_named(scene, "square");
    let model = scene
        .world
        .get::<&engine::components::GlobalTransform>(square)
        .unwrap()
        .0;
    let corners = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)].map(|(x, z)| {
        let ndc = view
            .view_proj()
            .project_point3(model.transform_point3(Vec3::new(x, 0.0, z)));
        Vec2::new((ndc.x * 0.5 + 0.5) * SIZE.0 as f32, (0.5 - ndc.y * 0.5) * SIZE.1 as f32)
    });
    (0..SIZE.1)
        .flat_map(|y| (0..SIZE.0).map(move |x| (x, y)))
        .map(|(x, y)| area_in_pixel(&corners, x as f32, y as f32))
        .collect()
}

fn rendered(gpu: &engine::gpu::Gpu, msaa: u32) -> (Vec<f32>, Vec<f32>) {
    let scene = square_scene(msaa);
    let image = scene_tests::render(gpu, &scene, None, SIZE).unwrap();
    image.save(out_dir().join(format!("msaa_{msaa}.png"))).unwrap();
    let values = image.pixels().map(|p| srgb_to_linear(p.0[0])).collect();
    (values, coverage(&scene))
}

#[test]
fn edges_match_the_analytic_coverage_at_4x_and_are_hard_at_1x() {
    let gpu = require_gpu!();
    let (values, cover) = rendered(&gpu, 4);
    let edge: Vec<(f32, f32)> = values
        .iter()
        .zip(&cover)
        .filter(|(_, c)| **c > 0.02 && **c < 0.98)
        .map(|(v, c)| (*v, *c))
        .collect();
    assert!(edge.len() > 100, "the square has edges: {}", edge.len());
    let mean_error = edge.iter().map(|(v, c)| (v - c).abs()).sum::<f32>() / edge.len() as f32;
    let inside = values
        .iter()
        .zip(&cover)
        .filter(|(_, c)| **c >= 0.999)
        .all(|(v, _)| *v > 0.99);
    let outside = values
        .iter()
        .zip(&cover)
        .filter(|(_, c)| **c <= 0.001)
        .all(|(v, _)| *v < 0.01);
    eprintln!(
        "4x: {} edge pixels, mean |value - coverage| {mean_error:.3}",
        edge.len()
    );
    assert!(mean_error <= 0.1, "{mean_error}");
    assert!(inside && outside, "away from the edges: all or nothing");
    // Intermediate values: the samples really resolve.
    assert!(edge.iter().filter(|(v, _)| *v > 0.1 && *v < 0.9).count() * 2 > edge.len());

    let (values, cover) = rendered(&gpu, 1);
    let hard = values.iter().all(|v| *v < 0.01 || *v > 0.99);
    let edge_error = values
        .iter()
        .zip(&cover)
        .filter(|(_, c)| **c > 0.02 && **c < 0.98)
        .map(|(v, c)| (v - c).abs())
        .sum::<f32>()
        / edge.len() as f32;
    eprintln!("1x: mean |value - coverage| on the same edges {edge_error:.3}");
    assert!(hard, "without MSAA every pixel is 0 or 1");
    assert!(edge_error > 0.2, "and the edges are off by far more: {edge_error}");
}
