//! Fitting a probe's proxy box to its room, and measuring how wrong a proxy box is.
//!
//! Input: the static opaque geometry (`static_geometry.rs`) and a probe's bake point C
//! (and, for the error, its proxy box). Both start from rays cast from C in directions
//! spread evenly over the sphere (a Fibonacci lattice).
//!
//! **Fit.** A room's walls are the large planes facing C. The box's yaw is the
//! area-weighted mean orientation of the wall-like surfaces hit (angles taken four times
//! over, so walls 90° apart agree), refined on the walls within 5° of it; floors stay
//! level (a yaw-only box). Then for each of the box's six sides the hits whose surface
//! faces back to C along that axis are grouped into planes (2 cm apart at most), each
//! weighted by the area its rays stand for (t² / cos). The side's wall is the nearest
//! plane of wall size (4 m², or half the side's largest plane in a small room) that
//! closes the side (at most three quarters of the side's rays, those nearest its axis,
//! get past it); a second pass also asks it to reach across the first pass's box (its
//! hits inside that box's cross-section span 80% of it along both other axes). Props
//! fail one of these (a pillar, a bench, a row of
//! pillars, a door leaf swung into the room); what lies beyond the wall (a recess, a
//! larger room seen through an opening, however much of it shows) is farther; rays that
//! escape count for nothing. Failing all planes, the largest. A side with no facing surface at all is open: it goes as far
//! as the farthest surface hit that way.
//!
//! **Error.** For a surface point P seen from C and a reflector S (a point on the room's
//! own surfaces, inside the probe's influence, that sees P), a reflection ray from S to P is looked up
//! with local correction at X − C, where X is where the ray leaves the proxy box; the
//! true direction is P − C. The angle between them, averaged over the reflectors that see
//! P, is P's error; the figures are its mean and 95th percentile over the directions
//! from C, with the share of directions that escape (openings to the outside) and the
//! share of back faces seen (over half: C is inside geometry). A box that is the room has
//! error 0 (X = P); for scale, a texel of the bake spans `texel_deg`.

use crate::components::{OrientedBox, ReflectionProbe};
use crate::static_geometry::{StaticGeometry, SurfaceHit};
use glam::{Quat, Vec2, Vec3};

/// Directions cast from the bake point for a fit.
pub const FIT_DIRECTIONS: usize = 4096;
/// Directions from the bake point the error figures are taken over.
pub const ERROR_DIRECTIONS: usize = 2048;
/// Directions from the bake point whose surfaces are the error's reflectors.
pub const REFLECTOR_DIRECTIONS: usize = 64;
/// Reflectors sit this far off their surface, so their rays do not start inside it.
pub const REFLECTOR_LIFT: f32 = 0.01;
/// Hits farther apart than this along a side's axis are different planes.
const PLANE_TOLERANCE: f32 = 0.02;
/// A surface counts as facing a side when its normal is within this of the side's axis.
const FACING_COS: f32 = 0.966; // 15°
/// Wall-like surfaces for the yaw: normals within 30° of horizontal.
const WALL_MAX_NORMAL_Y: f32 = 0.5;
/// A plane of this much area (m²) seen is a wall, not a prop (a pillar's or a bench's
/// face is smaller); in a small room, half the side's largest plane is.
pub const MIN_WALL_AREA: f32 = 4.0;
/// A plane that most of its side's rays get past stands in the room (a door leaf swung
/// open, a screen) rather than closing it. Frost Hall's alcove, its door open, shows
/// that a wall with a wide arch still stops more than a quarter of them.
pub const MAX_PASSED_SHARE: f32 = 0.75;
/// A wall reaches across the room: its hits inside a first fit's cross-section span
/// this share of it along both other axes (a row of pillars or a bench does not).
pub const MIN_WALL_SPAN: f32 = 0.8;
/// Grazing hits stand for a large area; this caps the weight of one.
const MIN_WEIGHT_COS: f32 = 0.2;

/// `n` unit directions spread evenly over the sphere (a Fibonacci lattice), the same on
/// every call.
pub fn sphere_directions(n: usize) -> Vec<Vec3> {
    let golden_angle = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    (0..n)
        .map(|i| {
            let y = 1.0 - (2.0 * i as f32 + 1.0) / n as f32;
            let r = (1.0 - y * y).max(0.0).sqrt();
            let phi = golden_angle * i as f32;
            Vec3::new(r * phi.cos(), y, r * phi.sin())
        })
        .collect()
}

/// What the bake point sees along each of a set of directions.
pub struct RoomSample {
    pub bake_point: Vec3,
    pub directions: Vec<Vec3>,
    pub hits: Vec<Option<SurfaceHit>>,
}

impl RoomSample {
    pub fn cast(geometry: &StaticGeometry, bake_point: Vec3, directions: usize) -> RoomSample {
        let directions = sphere_directions(directions);
        let hits = directions
            .iter()
            .map(|&d| geometry.cast(bake_point, d, f32::INFINITY))
            .collect();
        RoomSample {
            bake_point,
            directions,
            hits,
        }
    }

    /// Hits with the area (m²) each stands for: its ray's solid angle, t² / cos.
    fn weighted_hits(&self) -> impl Iterator<Item = (Vec3, &SurfaceHit, f32)> + '_ {
        let solid_angle = 4.0 * std::f32::consts::PI / self.directions.len() as f32;
        self.directions.iter().zip(&self.hits).filter_map(move |(&d, h)| {
            let h = h.as_ref()?;
            let cos = h.normal.dot(d).abs().max(MIN_WEIGHT_COS);
            Some((d, h, solid_angle * h.t * h.t / cos))
        })
    }
}

/// A proxy box fitted to the room around a bake point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProxyFit {
    pub proxy: OrientedBox,
    /// The box's turn about +Y in degrees (a scene's `rotation_deg: (0, yaw, 0)`).
    pub yaw_deg: f32,
    /// Sides, in the box's frame as −X, +X, −Y, +Y, −Z, +Z, where no surface faced the
    /// bake point (open to the outside).
    pub open_sides: [bool; 6],
}

/// Fits a yaw-only box to the walls `sample` saw; None when it saw no surface.
pub fn fit_proxy(sample: &RoomSample) -> Option<ProxyFit> {
    let hits: Vec<(Vec3, &SurfaceHit, f32)> = sample.weighted_hits().collect();
    if hits.is_empty() {
        return None;
    }
    let phi = room_yaw(&hits);
    // The box's local +X is the world direction (cos φ, 0, sin φ).
    let rotation = Quat::from_rotation_y(-phi);
    let to_local = rotation.inverse();
    // Every hit in the box's frame, about the bake point.
    let local: Vec<(Vec3, Vec3, f32)> = hits
        .iter()
        .map(|(_, h, w)| (to_local * (h.position - sample.bake_point), to_local * h.normal, *w))
        .collect();
    // Twice: the second time a wall must also reach across the first box.
    let (first, _) = fit_sides(sample, &to_local, &local, None);
    let (extent, open_sides) = fit_sides(sample, &to_local, &local, Some(&first));
    let min = Vec3::new(-extent[0], -extent[2], -extent[4]);
    let max = Vec3::new(extent[1], extent[3], extent[5]);
    let yaw_deg = -phi.to_degrees();
    Some(ProxyFit {
        proxy: OrientedBox {
            center: sample.bake_point + rotation * ((min + max) * 0.5),
            rotation,
            size: max - min,
        },
        yaw_deg: if yaw_deg == 0.0 { 0.0 } else { yaw_deg },
        open_sides,
    })
}

/// Each side's distance from the bake point and whether it is open, for hits `local` in
/// the box's frame; with `first`, the sides of a first fit, whose cross-section a wall
/// must reach across.
fn fit_sides(
    sample: &RoomSample,
    to_local: &Quat,
    local: &[(Vec3, Vec3, f32)],
    first: Option<&[f32; 6]>,
) -> ([f32; 6], [bool; 6]) {
    let mut extent = [0.0f32; 6];
    let mut open_sides = [false; 6];
    for side in 0..6 {
        let (axis, sign) = (side / 2, if side % 2 == 0 { -1.0 } else { 1.0 });
        let tangents = [(axis + 1) % 3, (axis + 2) % 3];
        // The first box's range along the two other axes.
        let cross_section = first.map(|f| tangents.map(|t| [-f[2 * t], f[2 * t + 1]]));
        let inside = |p: &Vec3| {
            cross_section.is_none_or(|c| {
                (0..2)
                    .all(|k| p[tangents[k]] >= c[k][0] - PLANE_TOLERANCE && p[tangents[k]] <= c[k][1] + PLANE_TOLERANCE)
            })
        };
        let facing: Vec<Facing> = local
            .iter()
            .filter(|(p, n, _)| n[axis] * sign <= -FACING_COS && p[axis] * sign > 0.0 && inside(p))
            .map(|(p, _, w)| Facing {
                distance: p[axis] * sign,
                area: *w,
                across: tangents.map(|t| p[t]),
            })
            .collect();
        // How far each ray of the side's pyramid (the directions nearest its axis) got
        // along the axis; an escaped ray got past every plane.
        let pyramid: Vec<f32> = sample
            .directions
            .iter()
            .zip(&sample.hits)
            .filter(|(d, _)| {
                let d = *to_local * **d;
                d[axis] * sign > 0.0 && d[axis].abs() >= d.abs().max_element()
            })
            .map(|(_, h)| {
                h.map_or(f32::INFINITY, |h| {
                    (*to_local * (h.position - sample.bake_point))[axis] * sign
                })
            })
            .collect();
        let room = SideView {
            passed_share: &|distance: f32| {
                let past = pyramid
                    .iter()
                    .filter(|&&reach| reach > distance + PLANE_TOLERANCE)
                    .count();
                past as f32 / pyramid.len().max(1) as f32
            },
            cross_section,
        };
        extent[side] = match wall_distance(facing, &room) {
            Some(d) => d,
            None => {
                open_sides[side] = true;
                local
                    .iter()
                    .map(|(p, _, _)| p[axis] * sign)
                    .fold(0.0f32, f32::max)
                    .max(PLANE_TOLERANCE)
            }
        };
    }
    (extent, open_sides)
}

/// A surface hit facing back to the bake point along a side's axis.
struct Facing {
    distance: f32,
    area: f32,
    /// Its coordinates along the side's two other axes.
    across: [f32; 2],
}

/// What a side's rays saw, for telling its wall from props.
struct SideView<'a> {
    /// The share of the side's rays that get past a plane at this distance.
    passed_share: &'a dyn Fn(f32) -> f32,
    /// The first fit's range along the side's two other axes, if there was one.
    cross_section: Option<[[f32; 2]; 2]>,
}

/// A plane of facing hits: merged within the tolerance.
struct Plane {
    distance: f32,
    area: f32,
    across: [[f32; 2]; 2],
}

/// The distance of a side's wall: the nearest plane of wall size ([`MIN_WALL_AREA`], or
/// half the largest's area) that at most [`MAX_PASSED_SHARE`] of the side's rays get
/// past and, given a first fit, that spans [`MIN_WALL_SPAN`] of its cross-section (its
/// hits inside it); the largest plane when none is all three.
fn wall_distance(mut facing: Vec<Facing>, room: &SideView) -> Option<f32> {
    facing.sort_by(|a, b| a.distance.total_cmp(&b.distance));
    let mut planes: Vec<Plane> = Vec::new();
    let mut last = f32::NEG_INFINITY;
    for hit in &facing {
        match planes.last_mut() {
            Some(plane) if hit.distance - last <= PLANE_TOLERANCE => {
                // The distance as the area-weighted mean.
                plane.distance = (plane.distance * plane.area + hit.distance * hit.area) / (plane.area + hit.area);
                plane.area += hit.area;
                for k in 0..2 {
                    plane.across[k] = [
                        plane.across[k][0].min(hit.across[k]),
                        plane.across[k][1].max(hit.across[k]),
                    ];
                }
            }
            _ => planes.push(Plane {
                distance: hit.distance,
                area: hit.area,
                across: hit.across.map(|a| [a, a]),
            }),
        }
        last = hit.distance;
    }
    planes.retain(|p| p.area > 0.0);
    let largest = planes.iter().max_by(|a, b| a.area.total_cmp(&b.area))?;
    let enough = MIN_WALL_AREA.min(0.5 * largest.area);
    let spans = |plane: &Plane| {
        room.cross_section.is_none_or(|c| {
            (0..2).all(|k| plane.across[k][1] - plane.across[k][0] >= MIN_WALL_SPAN * (c[k][1] - c[k][0]))
        })
    };
    let wall = planes
        .iter()
        .find(|p| p.area >= enough && (room.passed_share)(p.distance) <= MAX_PASSED_SHARE && spans(p))
        .unwrap_or(largest);
    Some(wall.distance)
}

/// The walls' orientation about +Y in radians, in [−45°, 45°): the area-weighted mean of
/// their normals' angles taken four times over (so the four walls of a room agree),
/// refined twice on the walls within 5° of the estimate. Exactly 0 when within 0.01°.
fn room_yaw(hits: &[(Vec3, &SurfaceHit, f32)]) -> f32 {
    let walls: Vec<(f32, f32)> = hits
        .iter()
        .filter(|(_, h, _)| h.normal.y.abs() < WALL_MAX_NORMAL_Y)
        .map(|(_, h, w)| (h.normal.z.atan2(h.normal.x), *w))
        .collect();
    let quarter = std::f32::consts::FRAC_PI_2;
    let mean = |keep: &dyn Fn(f32) -> bool| {
        let sum: Vec2 = walls
            .iter()
            .filter(|(angle, _)| keep(*angle))
            .map(|(angle, w)| Vec2::new((4.0 * angle).cos(), (4.0 * angle).sin()) * *w)
            .sum();
        (sum != Vec2::ZERO).then(|| sum.y.atan2(sum.x) / 4.0)
    };
    let Some(mut phi) = mean(&|_| true) else { return 0.0 };
    for _ in 0..2 {
        let near = |angle: f32| (angle - phi + quarter * 0.5).rem_euclid(quarter) - quarter * 0.5;
        let estimate = phi;
        phi = mean(&|angle| near(angle).abs() < 5f32.to_radians()).unwrap_or(estimate);
    }
    if phi.abs() < 0.01f32.to_radians() {
        0.0
    } else {
        phi
    }
}

/// How far a probe's proxy box is from its room (the module's "Error").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProxyError {
    pub mean_deg: f32,
    pub p95_deg: f32,
    /// Share of directions from the bake point that reach no surface.
    pub escaped: f32,
    /// Share of the surfaces seen from the bake point that turn their back to it.
    pub back_faces: f32,
    /// Directions whose surface some reflector sees (what the figures are over).
    pub measured: usize,
    /// Angle one texel of the bake spans at a face's centre.
    pub texel_deg: f32,
}

impl ProxyError {
    /// Whether the bake point is inside geometry (it sees mostly back faces).
    pub fn inside_geometry(&self) -> bool {
        self.back_faces > 0.5
    }
}

/// The angle between two directions in degrees (atan2, exact near 0).
pub fn angle_deg(a: Vec3, b: Vec3) -> f32 {
    a.cross(b).length().atan2(a.dot(b)).to_degrees()
}

/// Reflectors for `probe`'s error: the surfaces its bake point sees in
/// [`REFLECTOR_DIRECTIONS`] directions, facing it, lifted off them, where the probe
/// applies (inside its influence box).
pub fn reflectors(geometry: &StaticGeometry, probe: &ReflectionProbe) -> Vec<(Vec3, Vec3)> {
    let sample = RoomSample::cast(geometry, probe.bake_position, REFLECTOR_DIRECTIONS);
    sample
        .directions
        .iter()
        .zip(&sample.hits)
        .filter_map(|(d, h)| h.filter(|h| h.normal.dot(*d) < 0.0))
        .map(|h| (h.position + h.normal * REFLECTOR_LIFT, h.normal))
        .filter(|(p, _)| probe.influence.contains(*p))
        .collect()
}

/// The error of the corrected lookup of surface point `p` from reflector `s`.
pub fn lookup_error_deg(probe: &ReflectionProbe, world_to_box: &glam::Mat4, s: Vec3, p: Vec3) -> f32 {
    let corrected = crate::lc::local_correct(s, p - s, world_to_box, probe.bake_position);
    angle_deg(corrected, p - probe.bake_position)
}

/// The error figures of `probe` against `geometry`.
pub fn proxy_error(geometry: &StaticGeometry, probe: &ReflectionProbe) -> ProxyError {
    let sample = RoomSample::cast(geometry, probe.bake_position, ERROR_DIRECTIONS);
    let reflectors = reflectors(geometry, probe);
    let world_to_box = probe.proxy.world_to_unit();
    let mut per_direction = Vec::new();
    let (mut surfaces, mut back) = (0usize, 0usize);
    for (d, hit) in sample.directions.iter().zip(&sample.hits) {
        let Some(hit) = hit else { continue };
        surfaces += 1;
        if hit.normal.dot(*d) > 0.0 {
            back += 1;
        }
        let p = hit.position;
        let (sum, count) = reflectors
            .iter()
            .filter(|(s, n)| (p - *s).dot(*n) > 0.0)
            .filter(|(s, _)| {
                // Stop short of P's own surface.
                let to_p = p - *s;
                !geometry.blocked(*s, p - to_p.normalize() * (2.0 * REFLECTOR_LIFT))
            })
            .map(|(s, _)| lookup_error_deg(probe, &world_to_box, *s, p))
            .fold((0.0f32, 0usize), |(sum, n), e| (sum + e, n + 1));
        if count > 0 {
            per_direction.push(sum / count as f32);
        }
    }
    let (mean_deg, p95_deg) = mean_and_p95(&mut per_direction);
    ProxyError {
        mean_deg,
        p95_deg,
        escaped: 1.0 - surfaces as f32 / sample.directions.len() as f32,
        back_faces: if surfaces == 0 {
            0.0
        } else {
            back as f32 / surfaces as f32
        },
        measured: per_direction.len(),
        texel_deg: (2.0 / probe.resolution as f32).atan().to_degrees(),
    }
}

/// Mean and 95th percentile (nearest rank); zeros for no values.
pub fn mean_and_p95(values: &mut [f32]) -> (f32, f32) {
    if values.is_empty() {
        return (0.0, 0.0);
    }
    values.sort_by(f32::total_cmp);
    let mean = values.iter().sum::<f32>() / values.len() as f32;
    let rank = ((0.95 * values.len() as f32).ceil() as usize).clamp(1, values.len());
    (mean, values[rank - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The inward-facing walls of a box from `min` to `max` (turned by `yaw_deg` about its
    /// centre), with the squares of `openings` (on the +Z wall, in its XY) left out.
    pub(crate) fn box_room(min: Vec3, max: Vec3, yaw_deg: f32, door: Option<(Vec2, Vec2)>) -> Vec<[Vec3; 3]> {
        let centre = (min + max) * 0.5;
        let turn = Quat::from_rotation_y(yaw_deg.to_radians());
        let place = |p: Vec3| centre + turn * (p - centre);
        let mut out = Vec::new();
        // Each wall as a grid of 0.5 m cells (so an opening is whole cells), facing in.
        let cells = 0.5f32;
        for axis in 0..3 {
            for (face, sign) in [(min[axis], 1.0f32), (max[axis], -1.0)] {
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                let (nu, nv) = (
                    ((max[u] - min[u]) / cells).round() as usize,
                    ((max[v] - min[v]) / cells).round() as usize,
                );
                for i in 0..nu {
                    for j in 0..nv {
                        let (u0, v0) = (min[u] + i as f32 * cells, min[v] + j as f32 * cells);
                        let at = |du: f32, dv: f32| {
                            let mut p = Vec3::ZERO;
                            p[axis] = face;
                            p[u] = u0 + du;
                            p[v] = v0 + dv;
                            p
                        };
                        let middle = at(cells * 0.5, cells * 0.5);
                        if let Some((lo, hi)) = door {
                            if axis == 2
                                && sign < 0.0
                                && middle.x > lo.x
                                && middle.x < hi.x
                                && middle.y > lo.y
                                && middle.y < hi.y
                            {
                                continue;
                            }
                        }
                        let (a, b, c, d) = (at(0.0, 0.0), at(cells, 0.0), at(cells, cells), at(0.0, cells));
                        // Wind so the normal (b - a) x (c - a) points along `sign`.
                        let quads = if sign > 0.0 {
                            [[a, b, c], [a, c, d]]
                        } else {
                            [[a, c, b], [a, d, c]]
                        };
                        out.extend(quads.map(|t| t.map(place)));
                    }
                }
            }
        }
        out
    }

    /// A closed box's outward-facing triangles (a prop).
    pub(crate) fn prop(min: Vec3, max: Vec3) -> Vec<[Vec3; 3]> {
        let room = box_room(min, max, 0.0, None);
        room.into_iter().map(|[a, b, c]| [a, c, b]).collect()
    }

    fn close(a: Vec3, b: Vec3, tolerance: f32) -> bool {
        (a - b).abs().max_element() <= tolerance
    }

    #[test]
    fn a_box_room_with_a_door_fits_its_inner_surfaces_from_any_bake_point() {
        let (min, max) = (Vec3::new(-4.0, 0.0, -3.0), Vec3::new(4.0, 3.0, 3.0));
        let door = Some((Vec2::new(-0.5, 0.0), Vec2::new(1.0, 2.0)));
        let geometry = StaticGeometry::from_triangles(box_room(min, max, 0.0, door));
        for bake_point in [
            Vec3::new(0.0, 1.5, 0.0),
            Vec3::new(3.2, 0.4, 2.5),
            Vec3::new(-3.5, 2.7, -2.6),
        ] {
            let fit = fit_proxy(&RoomSample::cast(&geometry, bake_point, FIT_DIRECTIONS)).expect("sees the room");
            let b = fit.proxy;
            assert_eq!(fit.yaw_deg, 0.0, "from {bake_point}: {fit:?}");
            assert!(close(b.center, (min + max) * 0.5, 0.01), "from {bake_point}: {fit:?}");
            assert!(close(b.size, max - min, 0.01), "from {bake_point}: {fit:?}");
            assert_eq!(fit.open_sides, [false; 6]);
        }
    }

    #[test]
    fn a_turned_room_fits_a_turned_box() {
        let (min, max) = (Vec3::new(-4.0, 0.0, -2.5), Vec3::new(4.0, 3.0, 2.5));
        for yaw in [12.0f32, -33.0, 40.0] {
            let geometry = StaticGeometry::from_triangles(box_room(min, max, yaw, None));
            let bake_point = Vec3::new(0.7, 1.4, -0.3);
            let fit = fit_proxy(&RoomSample::cast(&geometry, bake_point, FIT_DIRECTIONS)).expect("sees the room");
            // A box turned by yaw, or by yaw ± 90° with X and Z swapped: the same box.
            let turn = (fit.yaw_deg - yaw + 45.0).rem_euclid(90.0) - 45.0;
            assert!(turn.abs() < 1.0, "yaw {yaw}: {fit:?}");
            assert!(close(fit.proxy.center, (min + max) * 0.5, 0.01), "yaw {yaw}: {fit:?}");
            let mut size = fit.proxy.size.to_array();
            if (fit.yaw_deg - yaw).abs() > 45.0 {
                size.swap(0, 2);
            }
            assert!(close(Vec3::from(size), max - min, 0.02), "yaw {yaw}: {fit:?}");
        }
    }

    #[test]
    fn props_in_the_room_do_not_move_the_walls() {
        let (min, max) = (Vec3::new(-5.0, 0.0, -4.0), Vec3::new(5.0, 3.5, 4.0));
        let mut triangles = box_room(min, max, 0.0, Some((Vec2::new(-1.0, 0.0), Vec2::new(1.0, 2.5))));
        // A pillar and a bench between the bake point and the walls.
        triangles.extend(prop(Vec3::new(2.0, 0.0, -0.5), Vec3::new(2.5, 3.5, 0.0)));
        triangles.extend(prop(Vec3::new(-3.0, 0.0, 1.5), Vec3::new(-1.0, 0.5, 2.0)));
        let geometry = StaticGeometry::from_triangles(triangles);
        let fit =
            fit_proxy(&RoomSample::cast(&geometry, Vec3::new(0.0, 1.6, 0.0), FIT_DIRECTIONS)).expect("sees the room");
        assert!(close(fit.proxy.center, (min + max) * 0.5, 0.01), "{fit:?}");
        assert!(close(fit.proxy.size, max - min, 0.01), "{fit:?}");
        // Without the walls' area test (the nearest facing plane), the pillar would win.
        let sample = RoomSample::cast(&geometry, Vec3::new(0.0, 1.6, 0.0), FIT_DIRECTIONS);
        let nearest_x = sample
            .hits
            .iter()
            .flatten()
            .filter(|h| h.normal.x < -FACING_COS)
            .map(|h| h.position.x)
            .fold(f32::INFINITY, f32::min);
        assert!((nearest_x - 2.0).abs() < 1e-3, "the pillar's face is hit: {nearest_x}");
    }

    #[test]
    fn a_room_without_a_ceiling_is_open_upwards() {
        let (min, max) = (Vec3::new(-3.0, 0.0, -3.0), Vec3::new(3.0, 2.0, 3.0));
        let triangles: Vec<_> = box_room(min, max, 0.0, None)
            .into_iter()
            .filter(|t| t.iter().any(|p| p.y < 1.999))
            .collect();
        let geometry = StaticGeometry::from_triangles(triangles);
        let fit =
            fit_proxy(&RoomSample::cast(&geometry, Vec3::new(0.0, 1.0, 0.0), FIT_DIRECTIONS)).expect("sees walls");
        assert_eq!(fit.open_sides, [false, false, false, true, false, false], "{fit:?}");
        // Up to the walls' top edge, the farthest surface seen that way.
        assert!(
            (fit.proxy.center.y + fit.proxy.size.y * 0.5 - 2.0).abs() < 0.05,
            "{fit:?}"
        );
        assert!(fit_proxy(&RoomSample::cast(&StaticGeometry::from_triangles([]), Vec3::ZERO, 64)).is_none());
    }

    /// A probe applying to the room from `min` to `max` (grown by half a metre, as a
    /// default influence is) with `proxy` as its box.
    fn probe_with(proxy: OrientedBox, bake_position: Vec3, min: Vec3, max: Vec3) -> ReflectionProbe {
        ReflectionProbe {
            name: "probe".into(),
            bake_position,
            proxy,
            influence: OrientedBox {
                center: (min + max) * 0.5,
                rotation: Quat::IDENTITY,
                size: max - min + Vec3::ONE,
            },
            blend_margin: 0.5,
            resolution: 128,
            mips: 6,
            hidden: Vec::new(),
        }
    }

    #[test]
    fn the_error_is_zero_for_the_room_itself_and_grows_as_the_box_shrinks() {
        let (min, max) = (Vec3::new(-4.0, 0.0, -3.0), Vec3::new(4.0, 3.0, 3.0));
        let geometry = StaticGeometry::from_triangles(box_room(min, max, 0.0, None));
        let exact = OrientedBox {
            center: (min + max) * 0.5,
            rotation: Quat::IDENTITY,
            size: max - min,
        };
        let bake_point = Vec3::new(0.5, 1.2, 0.4);
        let own = proxy_error(&geometry, &probe_with(exact, bake_point, min, max));
        assert!(own.measured > ERROR_DIRECTIONS / 2, "{own:?}");
        assert!(own.p95_deg < own.texel_deg * 0.1, "{own:?}");
        assert_eq!((own.escaped, own.back_faces), (0.0, 0.0));
        let shrunk_by = |metres: f32| OrientedBox {
            size: exact.size - Vec3::splat(metres),
            ..exact
        };
        let small = proxy_error(&geometry, &probe_with(shrunk_by(1.0), bake_point, min, max));
        let smaller = proxy_error(&geometry, &probe_with(shrunk_by(2.0), bake_point, min, max));
        assert!(
            small.mean_deg > 1.0 && smaller.mean_deg > small.mean_deg,
            "{small:?} {smaller:?}"
        );
        assert!(small.p95_deg > small.mean_deg, "{small:?}");
    }

    #[test]
    fn a_bake_point_inside_a_prop_sees_back_faces_and_openings_escape() {
        let (min, max) = (Vec3::new(-4.0, 0.0, -3.0), Vec3::new(4.0, 3.0, 3.0));
        let door = Some((Vec2::new(-1.0, 0.0), Vec2::new(1.0, 2.0)));
        let mut triangles = box_room(min, max, 0.0, door);
        triangles.extend(prop(Vec3::new(1.0, 0.0, 1.0), Vec3::new(2.0, 1.0, 2.0)));
        let geometry = StaticGeometry::from_triangles(triangles);
        let proxy = OrientedBox {
            center: (min + max) * 0.5,
            rotation: Quat::IDENTITY,
            size: max - min,
        };
        let outside = proxy_error(&geometry, &probe_with(proxy, Vec3::new(0.0, 1.5, 0.0), min, max));
        assert!(!outside.inside_geometry() && outside.escaped > 0.01, "{outside:?}");
        let inside = proxy_error(&geometry, &probe_with(proxy, Vec3::new(1.5, 0.5, 1.5), min, max));
        assert!(inside.inside_geometry() && inside.escaped == 0.0, "{inside:?}");
    }
}
